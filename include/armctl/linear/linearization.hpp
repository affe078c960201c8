#pragma once

#include <Eigen/Core>

#include "armctl/linear/state_space.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::linear {

/// The arm linearised about an operating point (x0, u0): the deviations dx = x - x0,
/// du = u - u0 obey dxdot = A dx + B du + f(x0, u0), and f(x0, u0) = 0 at an equilibrium.
/// The output is the joint angles, C = [I 0], D = 0 (thesis (3.7), (3.8)).
struct ArmLinearization {
  StateSpace sys;
  /// Sized by the arm: 2n states, n torques (the 2-link arm's 4 and 2; a [robot]'s n joints).
  Eigen::VectorXd x0;        ///< operating state [q; qdot], rad and rad/s
  Eigen::VectorXd u0;        ///< operating torque, N m
  Eigen::VectorXd residual;  ///< f(x0, u0); zero at an equilibrium
};

/// Linearises the full nonlinear model (gravity included, thesis section 3.1) about any state
/// and input, with the analytic Jacobians of model::ForwardDynamicsJacobian.
ArmLinearization Linearize(const model::ArmParameters& p, const model::Vector4d& x0,
                           const Eigen::Vector2d& u0);

/// Linearises about the configuration q0 at rest, held by the gravity torque u0 = G(q0). Then
/// (x0, u0) is an equilibrium of the actuated arm for any q0; at the four zero-input
/// equilibria u0 = 0, and at q0 = 0 this is the thesis's (3.5), (3.6).
ArmLinearization LinearizeAtConfiguration(const model::ArmParameters& p, const Eigen::Vector2d& q0);

}  // namespace armctl::linear
