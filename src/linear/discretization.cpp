#include "armctl/linear/discretization.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace armctl::linear {

DiscreteModel ZeroOrderHold(const Eigen::Ref<const Eigen::MatrixXd>& A,
                            const Eigen::Ref<const Eigen::MatrixXd>& B, double T) {
  if (A.rows() != A.cols() || B.rows() != A.rows()) {
    throw std::invalid_argument(fmt::format("ZeroOrderHold: A {}x{} and B {}x{} do not fit",
                                            A.rows(), A.cols(), B.rows(), B.cols()));
  }
  if (!(T > 0.0) || !std::isfinite(T)) {
    throw std::invalid_argument(fmt::format("sample time must be > 0 (got {})", T));
  }
  if (!A.allFinite() || !B.allFinite()) {
    throw std::invalid_argument("ZeroOrderHold: A and B must be finite");
  }
  const auto n = A.rows(), m = B.cols();
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = A * T;
  aug.topRightCorner(n, m) = B * T;
  const Eigen::MatrixXd e = aug.exp();
  if (!e.allFinite()) {
    throw std::invalid_argument(fmt::format(
        "ZeroOrderHold: exp([[A, B], [0, 0]] T) overflows at T = {:g} s (||A T||_1 = {:.3g}): "
        "the model grows beyond double precision within one sample",
        T, (A * T).cwiseAbs().colwise().sum().maxCoeff()));
  }
  return {e.topLeftCorner(n, n), e.topRightCorner(n, m), T};
}

const char* ToString(DiscreteObserverForm form) {
  return form == DiscreteObserverForm::kPredictor ? "predictor" : "current";
}

}  // namespace armctl::linear
