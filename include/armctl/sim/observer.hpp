#pragma once

// State observers of the closed-loop simulations. An observer has its own state xhat (4
// numbers here) and is integrated with the plant.

#include <Eigen/Core>

#include "armctl/linear/discretization.hpp"
#include "armctl/linear/linearization.hpp"

namespace armctl::sim {

class Observer {
 public:
  virtual ~Observer() = default;
  /// d(xhat)/dt from the input u, the measurement y = [q1, q2] and (for observers whose
  /// premises come from the plant, as in the thesis's fuzzy simulation) the true state x.
  virtual model::Vector4d Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                                     const Eigen::Vector2d& y,
                                     const model::Vector4d& x_true) const = 0;
};

/// The Luenberger observer on the linear model about (x0, u0):
///   xhat' = A (xhat - x0) + B (u - u0) + L (y - C xhat)     (section 3.4; x0 = 0 there)
class LuenbergerObserver final : public Observer {
 public:
  LuenbergerObserver(const linear::ArmLinearization& lin, const Eigen::Matrix<double, 4, 2>& L);
  model::Vector4d Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                             const Eigen::Vector2d& y,
                             const model::Vector4d& x_true) const override;

 private:
  Eigen::Matrix4d A_;
  Eigen::Matrix<double, 4, 2> B_;
  Eigen::Matrix<double, 4, 2> L_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
};

/// An observer that runs only at the samples of a digital controller (a direct discrete
/// design): its estimate is held between samples, so its derivative is zero. A reading is the
/// sensor's four numbers (y is its first two; observers whose premises come from the plant
/// take them from the reading).
class DiscreteObserver : public Observer {
 public:
  explicit DiscreteObserver(double sample_time) : sample_time_(sample_time) {}
  /// The period the observer was designed for, s: it runs at no other (Simulate refuses).
  double sample_time() const { return sample_time_; }
  /// The estimate the controller uses at the first sample, from the initial guess: by
  /// default the guess itself (forms that correct it with the first reading override this).
  virtual model::Vector4d Start(const model::Vector4d& xhat0,
                                const model::Vector4d& /*reading*/) const {
    return xhat0;
  }
  /// The estimate at sample k from the one at k - 1, the torque commanded then (u_{k-1}) and
  /// the readings at k - 1 and k.
  virtual model::Vector4d Update(const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                                 const model::Vector4d& reading_prev,
                                 const model::Vector4d& reading) const = 0;
  model::Vector4d Derivative(const model::Vector4d& /*xhat*/, const Eigen::Vector2d& /*u*/,
                             const Eigen::Vector2d& /*y*/,
                             const model::Vector4d& /*x_true*/) const final {
    return model::Vector4d::Zero();
  }

 private:
  double sample_time_;
};

/// The discrete Luenberger observer on the ZOH model (Ad, Bd) about (x0, u0), in either form
/// of linear::DiscreteObserverForm (deviations from x0, u0 throughout).
class DiscreteLuenbergerObserver final : public DiscreteObserver {
 public:
  DiscreteLuenbergerObserver(const linear::ArmLinearization& lin, double sample_time,
                             const Eigen::Matrix<double, 4, 2>& L,
                             linear::DiscreteObserverForm form);
  model::Vector4d Start(const model::Vector4d& xhat0,
                        const model::Vector4d& reading) const override;
  model::Vector4d Update(const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                         const model::Vector4d& reading_prev,
                         const model::Vector4d& reading) const override;

 private:
  Eigen::Matrix4d Ad_;
  Eigen::Matrix<double, 4, 2> Bd_;
  Eigen::Matrix<double, 4, 2> L_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
  bool current_;
};

/// A continuous Luenberger observer as a digital controller runs it at period T: its equation
/// with u and y held over each period (what a zero-order hold gives it) solved exactly,
///   xhat_k = x0 + Phi (xhat_{k-1} - x0) + Gu (u_{k-1} - u0) + Gy (y_{k-1} - C x0),
/// [Phi, Gu, Gy] = ZeroOrderHold(A - L C, [B L], T): the continuous estimate at the samples
/// when the torque applies for the whole period (no delay).
class ZohLuenbergerObserver final : public DiscreteObserver {
 public:
  /// Precondition: sample_time > 0.
  ZohLuenbergerObserver(const linear::ArmLinearization& lin, const Eigen::Matrix<double, 4, 2>& L,
                        double sample_time);
  model::Vector4d Update(const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                         const model::Vector4d& reading_prev,
                         const model::Vector4d& reading) const override;

 private:
  Eigen::Matrix4d Phi_;
  Eigen::Matrix<double, 4, 2> Gu_;
  Eigen::Matrix<double, 4, 2> Gy_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
  Eigen::Vector2d y0_;  // C x0
};

}  // namespace armctl::sim
