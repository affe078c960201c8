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

/// Where a discrete observer (a direct discrete design on x_{k+1} = Ad x_k + Bd u_k, y = C x)
/// takes its last measurement from.
enum class DiscreteObserverForm {
  /// xhat_{k+1} = Ad xhat_k + Bd u_k + L (y_k - C xhat_k): the estimate used at sample k is
  /// made before y_k arrives (a full period to compute); error e_{k+1} = (Ad - L C) e_k.
  kPredictor,
  /// xbar_k = Ad xhat_{k-1} + Bd u_{k-1}, xhat_k = xbar_k + L (y_k - C xbar_k): the estimate
  /// uses y_k itself; error e_{k+1} = (Ad - Ad L C) e_k. L = Ad^-1 L_p from the predictor
  /// gain L_p of the same design, so both forms have the same error poles.
  kCurrent,
};

/// "predictor" or "current" (the scenario's spelling).
const char* ToString(DiscreteObserverForm form);

}  // namespace armctl::linear
