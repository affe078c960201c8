#pragma once

// PD control with gravity compensation (Takegaki & Arimoto 1981):
//   u = G(q) - Kp (q - q*) - Kd dq,   Kp, Kd diagonal and positive.
// On the exact model (M(q) ddq + C(q, dq) dq + D dq + G(q) = u) the loop is globally
// asymptotically stable at (q*, 0) for any target q*: V = 1/2 dq' M(q) dq + 1/2 e' Kp e
// (e = q - q*) has dV/dt = -dq' (Kd + D) dq <= 0 (M' - 2 C skew), and LaSalle's principle leaves
// only e = 0 (the only rest state with Kp e = 0). roa/certified_region.hpp certifies it so.

#include <Eigen/Core>
#include <string>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_parameters.hpp"

namespace armctl::control {

enum class PdGravityStatus {
  kSuccess,
  kInvalidGains,  ///< a gain not finite and > 0, or a non-finite target
};

const char* ToString(PdGravityStatus status);

/// Diagonal PD gains.
struct PdGains {
  Eigen::Vector2d kp;  ///< N m/rad
  Eigen::Vector2d kd;  ///< N m s/rad
};

/// The gains that make each joint, on its own inertia M_ii(q*) and with its own viscous
/// friction d_i, a second-order loop of natural frequency `bandwidth` (rad/s) and damping ratio
/// `damping`: Kp_i = w^2 M_ii, Kd_i = 2 zeta w M_ii - d_i. The coupling of M moves the actual
/// poles; the design reports them (PdGravityResult::closed_loop_poles). A joint whose friction
/// alone damps it more than asked gets Kd_i <= 0, which DesignPdGravity refuses (naming it).
PdGains PdGainsFromBandwidth(const model::ArmParameters& arm, const Eigen::Vector2d& target,
                             double bandwidth, double damping);

struct PdGravityResult {
  PdGravityStatus status = PdGravityStatus::kInvalidGains;
  std::string message;  ///< empty on success
  PdGains gains;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  ///< q*, rad
  /// [diag(kp) diag(kd)]: u = G(q) - K (x - x*), x* = (q*, 0).
  Eigen::Matrix<double, 2, 4> K = Eigen::Matrix<double, 2, 4>::Zero();
  /// The law's linearisation about x*: u = G(q*) - K_lin (x - x*) + O(|x - x*|^2), with
  /// K_lin = K - [dG/dq(q*) 0]; what a study that needs a linear gain (the sampled loop's
  /// spectral radius) analyses. 2 x 4.
  Eigen::MatrixXd linearised_K;
  /// eig(A - B K_lin) of the linearisation at x*: [0 I; -M^-1 Kp, -M^-1 (Kd + D)].
  Eigen::VectorXcd closed_loop_poles;

  bool ok() const { return status == PdGravityStatus::kSuccess; }
};

/// The PD-plus-gravity law on the arm linearised at its target,
/// `lin` = linear::LinearizeAtConfiguration(arm, q*).
PdGravityResult DesignPdGravity(const linear::ArmLinearization& lin, const PdGains& gains);

}  // namespace armctl::control
