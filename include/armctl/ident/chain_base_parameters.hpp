#pragma once

// The base parameters of any serial chain, found numerically (issue 37; Gautier, "Numerical
// calculation of the base inertial parameters of robots", 1991): the regressor Y(q, qd, qdd) of
// model/chain_dynamics.hpp stacked over random motions is factorised by a QR with column
// pivoting; its rank r is the number of base parameters, its first r pivoted columns the
// independent parameters theta_1, and the rest, theta_2, act only through the combinations
//   theta_b = theta_1 + beta theta_2,   beta = R11^-1 R12,
// so that tau = Y_1 theta_b for every motion. The thesis arm's seven base parameters
// (model/base_parameters.hpp, derived by hand) are one such set.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "armctl/ident/excitation.hpp"
#include "armctl/ident/identification.hpp"
#include "armctl/model/chain_dynamics.hpp"

namespace armctl::ident {

struct ChainBaseParameters {
  int rank = 0;                    ///< the number of base parameters
  std::vector<int> independent;    ///< indices into theta of theta_1, in the base set's order
  std::vector<int> dependent;      ///< indices of theta_2
  Eigen::MatrixXd beta;            ///< rank x (dependent count)
  std::vector<std::string> names;  ///< e.g. "link3.m", "link2.hx", "joint4.damping"

  /// theta_b of a full parameter vector (model::ChainDynamicParameters).
  Eigen::VectorXd Of(const Eigen::VectorXd& theta) const;
  /// The base regressor: the independent columns of a full regressor.
  Eigen::MatrixXd Columns(const Eigen::MatrixXd& Y) const;
};

struct BaseParameterOptions {
  int samples = 200;          ///< random states stacked (n rows each)
  double rate = 2.0;          ///< rad/s (m/s): |qd_i| drawn up to this
  double acceleration = 5.0;  ///< rad/s^2: |qdd_i| drawn up to this
  std::uint64_t seed = 1;
  /// Pivots below this times the largest are taken as zero (the rank decision).
  double rank_tolerance = 1e-9;
};

/// The base parameters of `dynamics`' chain, from random states: each joint anywhere in its
/// travel (or [-pi, pi] without one).
ChainBaseParameters FindBaseParameters(model::ChainDynamics& dynamics,
                                       const BaseParameterOptions& options = {});

/// What identification fits on the chain (ident::IdentifyBase): the base regressor
/// base.Columns(Y) of `dynamics`' regressor, named by base.names. It refers to `dynamics`,
/// which must outlive it (one thread at a time).
RegressorModel ChainRegressorModel(model::ChainDynamics& dynamics, const ChainBaseParameters& base);

/// What an excitation of the chain is designed for (ident::DesignExcitation): its base
/// regressor (ChainRegressorModel) and its inverse dynamics, damping included. It refers to
/// `dynamics`, which must outlive it (one thread at a time).
ExcitationModel ChainExcitationModel(model::ChainDynamics& dynamics,
                                     const ChainBaseParameters& base);

/// The excitation limits of the chain's file: each joint's travel (within [-pi, pi] rad; a
/// joint without travel limits moves within -1 .. 1 rad), its velocity limit (3 rad/s without
/// one) and its effort (`efforts`: the scenario's motors).
ExcitationLimits ChainExcitationLimits(const model::SerialChain& chain,
                                       const Eigen::VectorXd& efforts);

}  // namespace armctl::ident
