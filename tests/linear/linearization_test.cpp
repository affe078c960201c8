#include "armctl/linear/linearization.hpp"

#include <gtest/gtest.h>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/analysis.hpp"
#include "support/test_support.hpp"

namespace armctl::linear {
namespace {

// Thesis (3.5)-(3.6), as recomputed in docs/thesis-notes.md, to 4 decimals.
TEST(LinearizationTest, UprightMatchesThesisNotes) {
  const ArmLinearization lin = LinearizeAtConfiguration(model::ArmParameters{}, {0.0, 0.0});
  const Eigen::MatrixXd A = testing::ThesisA();
  const Eigen::MatrixXd B = testing::ThesisB();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(lin.sys.A(i, j), A(i, j), 5e-5) << i << "," << j;
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(lin.sys.B(i, j), B(i, j), 5e-5) << i << "," << j;
  }
  EXPECT_EQ(lin.u0, Eigen::Vector2d::Zero());
  EXPECT_EQ(lin.residual.norm(), 0.0);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(2, 4);
  C(0, 0) = C(1, 1) = 1.0;
  EXPECT_EQ(lin.sys.C, C);
  EXPECT_EQ(lin.sys.D, Eigen::MatrixXd::Zero(2, 2));
}

// docs/thesis-notes.md: eig(A) = {-57.3328, -5.0954, 3.1282, 0.3459}.
TEST(LinearizationTest, UprightEigenvalues) {
  const ArmLinearization lin = LinearizeAtConfiguration(model::ArmParameters{}, {0.0, 0.0});
  Eigen::VectorXd re = lin.sys.A.eigenvalues().real();
  std::sort(re.data(), re.data() + re.size());
  EXPECT_NEAR(re(0), -57.3328, 5e-5);
  EXPECT_NEAR(re(1), -5.0954, 5e-5);
  EXPECT_NEAR(re(2), 0.3459, 5e-5);
  EXPECT_NEAR(re(3), 3.1282, 5e-5);
  EXPECT_NEAR(lin.sys.A.eigenvalues().imag().norm(), 0.0, 1e-12);
}

// The printed Pc and Oo of sections 3.2 and 3.4 (2 decimals, truncated rather than rounded in
// places, hence the 0.011 tolerance).
TEST(LinearizationTest, KalmanMatricesMatchThesis) {
  const ArmLinearization lin = LinearizeAtConfiguration(model::ArmParameters{}, {0.0, 0.0});
  Eigen::MatrixXd Pc(4, 8);
  Pc << 0, 0, 0.45, -0.83, -4.54, 49.25, 224.56, -2832.05,                //
      0, 0, -0.83, 11.33, 49.25, -645.58, -2832.05, 37013.84,             //
      0.45, -0.83, -4.54, 49.25, 224.56, -2832.05, -12457.59, 162409.67,  //
      -0.83, 11.33, 49.25, -645.58, -2832.05, 37013.84, 162409.67, -2122100.47;
  Eigen::MatrixXd Oo(8, 4);
  Oo << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,  //
      16.95, -0.68, -2.29, 4.17,                         //
      -12.96, 19.17, 4.17, -56.66,                       //
      -93.02, 81.69, 39.66, -246.98,                     //
      805.31, -1089.50, -259.26, 3247.12;
  const Eigen::MatrixXd P = ControllabilityMatrix(lin.sys.A, lin.sys.B);
  const Eigen::MatrixXd O = ObservabilityMatrix(lin.sys.A, lin.sys.C);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 8; ++j) {
      EXPECT_NEAR(P(i, j), Pc(i, j), 0.011 + 1e-7 * std::abs(Pc(i, j))) << "Pc " << i << "," << j;
      EXPECT_NEAR(O(j, i), Oo(j, i), 0.011) << "Oo " << j << "," << i;
    }
  }
  EXPECT_EQ(AnalyzeControllability(lin.sys.A, lin.sys.B).rank.rank, 4);
  EXPECT_EQ(AnalyzeObservability(lin.sys.A, lin.sys.C).rank.rank, 4);
}

// Away from an equilibrium, the gravity-holding torque makes (x0, u0) one.
TEST(LinearizationTest, ConfigurationIsHeldByGravityTorque) {
  for (const auto& p : {model::ArmParameters{}, testing::OtherArm()}) {
    const ArmLinearization lin = LinearizeAtConfiguration(p, {0.4, -0.9});
    EXPECT_NEAR(lin.residual.norm(), 0.0, 1e-12);
    EXPECT_GT(lin.u0.norm(), 0.1);
    const model::DynamicsJacobian J = model::ForwardDynamicsJacobian(p, lin.x0, lin.u0);
    EXPECT_EQ(lin.sys.A, Eigen::MatrixXd(J.A));
    EXPECT_EQ(lin.sys.B, Eigen::MatrixXd(J.B));
  }
}

}  // namespace
}  // namespace armctl::linear
