#pragma once

// The fuzzy controller and observer as simulation blocks (thesis 4.6), behind the interfaces
// of the simulation module.

#include <memory>
#include <vector>

#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/observer.hpp"

namespace armctl::fuzzy {

/// u = G(q) - sum h_i(z(x)) F_i x, with z from the state it is given (true or estimated).
class PdcController final : public sim::Controller {
 public:
  /// Precondition: one gain per rule of `model` (as a design on that model returns them).
  PdcController(std::shared_ptr<const TsModel> model, std::vector<Eigen::Matrix<double, 2, 4>> F);
  Eigen::Vector2d Control(const model::Vector4d& x) const override;

 private:
  std::shared_ptr<const TsModel> model_;
  std::vector<Eigen::Matrix<double, 2, 4>> F_;
};

/// Where the observer's premises come from.
enum class PremiseSource {
  kEstimate,  ///< z(xhat): implementable (velocities are not measured), but the separation
              ///< argument of the LMI design no longer holds
  kPlant,     ///< z(x): what the thesis's simulation does; the design's guarantee holds
};

/// "estimate" or "plant" (the scenario's spelling).
const char* ToString(PremiseSource source);

/// xhat' = sum h_i (A_i xhat + B_i (u - G(y)) + K_i (y - C xhat)): the TS model is the
/// gravity-compensated arm, and G(y) is exact because q is measured.
class TsObserver final : public sim::Observer {
 public:
  /// Precondition: one gain per rule of `model`.
  TsObserver(std::shared_ptr<const TsModel> model, std::vector<Eigen::Matrix<double, 4, 2>> K,
             PremiseSource source);
  model::Vector4d Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                             const Eigen::Vector2d& y,
                             const model::Vector4d& x_true) const override;

 private:
  std::shared_ptr<const TsModel> model_;
  std::vector<Eigen::Matrix<double, 4, 2>> K_;
  PremiseSource source_;
};

/// One rule of a fuzzy observer run at samples: xhat_k += h_i (A xhat_{k-1} + B (u_{k-1} -
/// G(y_{k-1})) + K v), v the injected measurement of the observer's form.
struct SampledRule {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
  Eigen::Matrix<double, 4, 2> K;
};

/// The discrete fuzzy observer of a direct discrete design (predictor form) on the vertices
/// discretised at its period: xhat_k = sum h_i (Ad_i xhat_{k-1} + Bd_i (u_{k-1} - G(y_{k-1}))
/// + K_i (y_{k-1} - C xhat_{k-1})), the premises from xhat_{k-1} or the reading at k - 1.
class DiscreteTsObserver final : public sim::DiscreteObserver {
 public:
  /// Precondition: one gain per rule of `model`, sample_time > 0.
  DiscreteTsObserver(std::shared_ptr<const TsModel> model, double sample_time,
                     std::vector<Eigen::Matrix<double, 4, 2>> K, PremiseSource source);
  model::Vector4d Update(const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                         const model::Vector4d& reading_prev,
                         const model::Vector4d& reading) const override;

 private:
  std::shared_ptr<const TsModel> model_;
  std::vector<SampledRule> rules_;  // (Ad_i, Bd_i, K_i); v = y - C xhat
  PremiseSource source_;
};

/// A continuous fuzzy observer (TsObserver) as a digital controller runs it at period T: the
/// memberships held over each period at the values of sample k - 1 (from xhat_{k-1} or the
/// reading), and each rule's observer with u and y held solved exactly,
///   xhat_k = sum h_i (Phi_i xhat_{k-1} + Gu_i (u_{k-1} - G(y_{k-1})) + Gy_i y_{k-1}),
/// [Phi_i, Gu_i, Gy_i] = ZeroOrderHold(A_i - K_i C, [B_i K_i], T). Exact for one rule; with
/// several, sum h_i exp(M_i T) stands for exp(sum h_i M_i T), which differs by O(T^2) per period.
class ZohTsObserver final : public sim::DiscreteObserver {
 public:
  /// Precondition: one gain per rule of `model`, sample_time > 0.
  ZohTsObserver(std::shared_ptr<const TsModel> model, std::vector<Eigen::Matrix<double, 4, 2>> K,
                PremiseSource source, double sample_time);
  model::Vector4d Update(const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                         const model::Vector4d& reading_prev,
                         const model::Vector4d& reading) const override;

 private:
  std::shared_ptr<const TsModel> model_;
  std::vector<SampledRule> rules_;  // (Phi_i, Gu_i, Gy_i); v = y
  PremiseSource source_;
};

}  // namespace armctl::fuzzy
