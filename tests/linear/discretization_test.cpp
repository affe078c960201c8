#include "armctl/linear/discretization.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::linear {
namespace {

using Eigen::MatrixXd;

TEST(ZeroOrderHoldTest, DoubleIntegratorIsExact) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const DiscreteModel d = ZeroOrderHold(A, B, 0.3);
  MatrixXd Ad(2, 2), Bd(2, 1);
  Ad << 1, 0.3, 0, 1;
  Bd << 0.045, 0.3;
  EXPECT_LT((d.Ad - Ad).norm(), 1e-14);
  EXPECT_LT((d.Bd - Bd).norm(), 1e-14);
  EXPECT_THROW(ZeroOrderHold(A, B, 0.0), std::invalid_argument);
  EXPECT_THROW(ZeroOrderHold(A, B, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace armctl::linear
