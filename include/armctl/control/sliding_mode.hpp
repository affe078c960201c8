#pragma once

// Sliding-mode control of a manipulator with a boundary layer (Slotine and Li, "Applied
// nonlinear control", 1991, sections 7.3-7.4): on the surface s = e' + Lambda e (e = q - q_d),
//   u = ID(q, qd, qdd_d - Lambda e' - eta sat(s / phi)),
// the equivalent control of the model plus a switching term, its sign smoothed within the
// boundary layer |s_i| <= phi_i (sat: the identity inside, the sign outside). On the exact model
// each joint's s obeys s_i' = -eta_i sat(s_i / phi_i): outside the layer |s_i| falls at the rate
// eta_i, so it reaches the layer by t_i = (|s_i(0)| - phi_i) / eta_i and stays inside, where
// e converges as a first-order filter of s with time constant 1 / lambda_i. Against a model
// error the switching gain eta must exceed what the error adds to s'. The chattering a thin
// layer costs is measured (the runs' torque_variation), not hidden.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "armctl/control/tracking_law.hpp"

namespace armctl::control {

struct SlidingModeGains {
  Eigen::VectorXd lambda;          ///< 1/s, > 0: the surface's slope
  Eigen::VectorXd eta;             ///< rad/s^2, > 0: the switching gain (the reaching rate of s)
  Eigen::VectorXd boundary_layer;  ///< rad/s, > 0: phi, the layer's half-width in s
};

/// The thinnest boundary layer, rad/s: thinner, the law is a sign function to working precision
/// (a continuous loop chatters at the integrator's steps, and the linearised gain's differences
/// of 1e-6 cross the layer).
inline constexpr double kMinBoundaryLayer = 1e-4;

/// kSuccess when every gain has n entries, finite and in (0, kMaxTrackingGain], the boundary
/// layer at least kMinBoundaryLayer; else kInvalidGains, *why naming it.
TrackingLawStatus CheckSlidingModeGains(const SlidingModeGains& gains, Eigen::Index n,
                                        std::string* why);

/// s = (qd - qd_d) + Lambda (q - q_d), n entries.
Eigen::VectorXd SlidingSurface(const Eigen::VectorXd& lambda, const DesiredMotion& d,
                               const Eigen::VectorXd& x);

/// The region a switching gain derived from the model error covers: joint angles within
/// [q_min, q_max], speeds within +-speed, and the law's acceleration before its switching term,
/// |qdd_d - Lambda e'|, within +-acceleration (n entries each).
struct SwitchingRegion {
  Eigen::VectorXd q_min, q_max;  ///< rad (m)
  Eigen::VectorXd speed;         ///< rad/s (m/s), >= 0
  Eigen::VectorXd acceleration;  ///< rad/s^2 (m/s^2), >= 0
};

/// The switching gain a model error asks for. With the law on the model (M^, h^) and the arm
/// (M, h), outside the layer s' = Delta - eta sign(s) with Delta = M^-1 ((M^ - M) a + h^ - h)
/// and a = qdd_d - Lambda e' - eta sat(s / phi): so |Delta_i| <= beta_i + sum_j A_ij (acc_j +
/// eta_j), A = |M^-1 (M^ - M)|, beta = |M^-1 (h^ - h)|. eta is the least fixed point of
/// eta = margin max (beta + A (acc + eta)) over the sampled states and arms, found by iterating
/// from 0. It needs the inertia error rho, the largest spectral radius of margin A, below 1; the
/// iteration then increases to it, or grows past kMaxTrackingGain where the samples' maximum
/// has none.
/// Sampled, not certified: between the samples the error may be larger (the robustness study
/// measures what the arms do).
struct SwitchingGainDesign {
  TrackingLawStatus status = TrackingLawStatus::kInvalidGains;
  Eigen::VectorXd eta;         ///< rad/s^2: the gain (margin times the bound)
  Eigen::VectorXd bound;       ///< rad/s^2: the largest |Delta_i| at that gain, over the samples
  double inertia_error = 0.0;  ///< rho
  int arms = 0, states = 0;    ///< what was sampled
  std::string message;         ///< why not, when status is not kSuccess
};

/// The margin of a derived switching gain over the model error's bound.
inline constexpr double kSwitchingMargin = 1.25;
/// The states (uniform in the region, a fixed seed) a derived switching gain is sampled at.
inline constexpr int kSwitchingStates = 200;
/// The fixed-point iterations a derived switching gain may take.
inline constexpr int kSwitchingIterations = 5000;

/// eta for the law on `model` against every arm of `arms` (the model itself may be one) over
/// the region. kNoSwitchingGain when rho >= 1, the iteration does not converge below
/// kMaxTrackingGain, or a joint's bound is 0 (nothing to switch against: give eta);
/// kInvalidGains for a region of the wrong size or not finite.
SwitchingGainDesign DeriveSwitchingGain(const model::SerialChain& model,
                                        const std::vector<model::SerialChain>& arms,
                                        const SwitchingRegion& region);

class SlidingModeLaw final : public TrackingLaw {
 public:
  /// The law on the model `arm` (precondition: CheckSlidingModeGains succeeded).
  SlidingModeLaw(const model::SerialChain& arm, SlidingModeGains gains);

  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  std::unique_ptr<TrackingLaw> Clone() const override;

 private:
  ModelTorques model_;
  SlidingModeGains gains_;
  Eigen::VectorXd q_, qd_, a_, s_;
};

}  // namespace armctl::control
