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
