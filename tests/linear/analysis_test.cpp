#include "armctl/linear/analysis.hpp"

#include <gtest/gtest.h>

namespace armctl::linear {
namespace {

TEST(AnalysisTest, DoubleIntegratorIsControllableAndObservable) {
  Eigen::MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, 0, 0;
  B << 0, 1;
  C << 1, 0;
  const StructuralTest c = AnalyzeControllability(A, B);
  EXPECT_TRUE(c.full_rank);
  EXPECT_TRUE(c.pbh_passes);
  Eigen::MatrixXd expected(2, 2);
  expected << 0, 1, 1, 0;
  EXPECT_EQ(c.matrix, expected);
  EXPECT_TRUE(AnalyzeObservability(A, C).full_rank);
  // Measuring velocity only loses the position: unobservable.
  C << 0, 1;
  const StructuralTest o = AnalyzeObservability(A, C);
  EXPECT_FALSE(o.full_rank);
  EXPECT_FALSE(o.pbh_passes);
}

TEST(AnalysisTest, DecoupledModeIsFoundByPbh) {
  // Mode at -3 has no input: uncontrollable, and PBH names that eigenvalue.
  Eigen::MatrixXd A = Eigen::Vector3d(-1.0, -3.0, 2.0).asDiagonal();
  Eigen::MatrixXd B(3, 1);
  B << 1, 0, 1;
  const StructuralTest t = AnalyzeControllability(A, B);
  EXPECT_EQ(t.rank.rank, 2);
  EXPECT_FALSE(t.full_rank);
  ASSERT_EQ(t.pbh.size(), 3u);
  for (const auto& e : t.pbh) {
    EXPECT_EQ(e.passes, std::abs(e.eigenvalue.real() + 3.0) > 1e-9) << e.eigenvalue;
  }
}

TEST(AnalysisTest, NumericalRankUsesMatlabTolerance) {
  Eigen::MatrixXd M = Eigen::Vector3d(1.0, 1e-3, 1e-17).asDiagonal();
  const RankInfo r = NumericalRank(M);
  EXPECT_EQ(r.rank, 2);
  EXPECT_DOUBLE_EQ(r.tolerance, 3.0 * std::numeric_limits<double>::epsilon());
  EXPECT_EQ(NumericalRank(M, 1e-2).rank, 1);
}

TEST(AnalysisTest, NearlyUncontrollableDrawsAWarning) {
  Eigen::MatrixXd A = Eigen::Vector2d(-1.0, -2.0).asDiagonal();
  Eigen::MatrixXd B(2, 1);
  B << 1, 1e-11;
  const StructuralTest t = AnalyzeControllability(A, B);
  EXPECT_TRUE(t.full_rank);
  EXPECT_FALSE(t.warnings.empty());
}

TEST(AnalysisTest, ShapeErrorsThrow) {
  EXPECT_THROW(ControllabilityMatrix(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1)),
               std::invalid_argument);
  EXPECT_THROW(ControllabilityMatrix(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(3, 1)),
               std::invalid_argument);
  EXPECT_THROW(ObservabilityMatrix(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(1, 3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace armctl::linear
