#pragma once

// A serial chain (model/chain_dynamics.hpp) linearised about a configuration held at rest
// (issue 37: the n-joint form of linear/linearization.hpp's LinearizeAtConfiguration).

#include <Eigen/Core>

#include "armctl/linear/linearization.hpp"
#include "armctl/linear/state_space.hpp"
#include "armctl/model/chain_dynamics.hpp"

namespace armctl::linear {

/// The chain about (q0, qd = 0) held by u0 = G(q0): with x = [q - q0; qd] and u the torque's
/// deviation from u0, A = [0 I; dqdd/dq dqdd/dqd], B = [0; M(q0)^-1], C = [I 0] (the measured
/// joint positions), D = 0, from the exact derivatives of forward dynamics.
struct ChainLinearization {
  StateSpace sys;      ///< 2n states (q then qd), n inputs, n outputs
  Eigen::VectorXd q0;  ///< rad (m)
  Eigen::VectorXd u0;  ///< N m (N): the holding torques G(q0)
};

/// @throws std::invalid_argument when q0 has not dof() entries.
ChainLinearization LinearizeChain(model::ChainDynamics& dynamics, const Eigen::VectorXd& q0);

/// The same model as the designs and simulators of every arm take it: x0 = [q0; 0], u0, and
/// the residual 0 (G(q0) holds q0: an equilibrium by construction).
ArmLinearization AsArmLinearization(const ChainLinearization& lin);

}  // namespace armctl::linear
