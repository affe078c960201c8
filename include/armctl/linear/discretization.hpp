#pragma once

#include <Eigen/Core>

namespace armctl::linear {

/// A discrete-time model x[k+1] = Ad x[k] + Bd u[k].
struct DiscreteModel {
  Eigen::MatrixXd Ad;
  Eigen::MatrixXd Bd;
  double sample_time = 0.0;  ///< s
};

/// Zero-order-hold discretisation with sample time T > 0: the matrix exponential of the
/// augmented matrix, exp([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]] (Pade scaling and squaring).
/// @throws std::invalid_argument on shapes, non-finite entries or T <= 0.
DiscreteModel ZeroOrderHold(const Eigen::Ref<const Eigen::MatrixXd>& A,
                            const Eigen::Ref<const Eigen::MatrixXd>& B, double T);

}  // namespace armctl::linear
