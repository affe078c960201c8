#pragma once

// Computed-torque control (inverse dynamics with an outer PD or PID loop; Spong, Hutchinson and
// Vidyasagar, "Robot modeling and control", 2006, section 8.3):
//   a = qdd_d - Kd (qd - qd_d) - Kp (q - q_d) - Ki z,   z' = q - q_d,   u = ID(q, qd, a),
// ID the model's inverse dynamics (control/tracking_law.hpp: ModelTorques). On the exact model,
// unsaturated, each joint's error e = q - q_d obeys the chosen linear dynamics
//   e''' + Kd e'' + Kp e' + Ki e = 0   (PID),   e'' + Kd e' + Kp e = 0   (PD),
// whatever the motion: the model's nonlinearity is cancelled, not approximated.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "armctl/control/tracking_law.hpp"

namespace armctl::control {

/// The outer loop's gains, per joint: of the error's dynamics, not torques (the inverse dynamics
/// scales them by M(q)).
struct ComputedTorqueGains {
  Eigen::VectorXd Kp;  ///< 1/s^2, > 0
  Eigen::VectorXd Kd;  ///< 1/s, > 0
  Eigen::VectorXd Ki;  ///< 1/s^3, >= 0; empty: a PD outer loop (no integral state)
};

/// The PD gains that give each joint's error the natural frequency w_i (rad/s) and damping ratio
/// zeta_i: Kp = w^2, Kd = 2 zeta w (the error's poles -zeta w +- w sqrt(zeta^2 - 1)).
ComputedTorqueGains ComputedTorqueGainsFrom(const Eigen::VectorXd& natural_frequency,
                                            const Eigen::VectorXd& damping_ratio);

/// kSuccess when the gains have n entries, Kp and Kd in (0, kMaxTrackingGain], Ki in [0, kMax] and
/// each joint's PID error polynomial s^3 + Kd s^2 + Kp s + Ki Hurwitz (Kd Kp > Ki); else
/// kInvalidGains, *why naming the gain and the joint.
TrackingLawStatus CheckComputedTorqueGains(const ComputedTorqueGains& gains, Eigen::Index n,
                                           std::string* why);

/// The error's poles, each joint's (2 or 3 per joint, joint by joint): the roots of its
/// polynomial, the closed loop's on the exact model.
Eigen::VectorXcd ComputedTorqueErrorPoles(const ComputedTorqueGains& gains);

class ComputedTorqueLaw final : public TrackingLaw {
 public:
  /// The law on the model `arm` (precondition: CheckComputedTorqueGains succeeded).
  ComputedTorqueLaw(const model::SerialChain& arm, ComputedTorqueGains gains);

  Eigen::Index state_size() const override { return gains_.Ki.size(); }
  Eigen::VectorXd InitialState() const override { return Eigen::VectorXd::Zero(state_size()); }
  /// z = the integral of q - q_d (rad s): "ei1", "ei2", ...
  std::string state_name() const override { return state_size() > 0 ? "ei" : ""; }
  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  void Rate(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
            Eigen::VectorXd& wdot) override;
  std::unique_ptr<TrackingLaw> Clone() const override;

 private:
  ModelTorques model_;
  ComputedTorqueGains gains_;
  Eigen::VectorXd q_, qd_, a_;
};

}  // namespace armctl::control
