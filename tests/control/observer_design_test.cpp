#include "armctl/control/observer_design.hpp"

#include <gtest/gtest.h>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXd;

// Section 3.5: L' = lqr(A', C', 1e6 I4, I2), printed with 2 decimals.
TEST(ObserverDesignTest, ThesisL) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  const ObserverDesign d =
      LqrObserver(sys.A, sys.C, 1e6 * MatrixXd::Identity(4, 4), MatrixXd::Identity(2, 2));
  ASSERT_TRUE(d.ok()) << d.message;
  MatrixXd printed(4, 2);
  printed << 1000.25, 0.01, 0.01, 1000.02, 253.99, 16.86, 5.27, 27.78;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(d.L(i, j), printed(i, j), 0.011) << i << "," << j;
  }
  EXPECT_LT(d.poles.real().maxCoeff(), 0.0);
  const Eigen::VectorXcd direct = (sys.A - d.L * sys.C).eigenvalues();
  EXPECT_NEAR(direct.real().maxCoeff(), d.poles.real().maxCoeff(), 1e-9);
}

TEST(ObserverDesignTest, PlacementPutsErrorPolesWhereAsked) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  Eigen::VectorXcd poles(4);
  poles << std::complex<double>(-30, 10), std::complex<double>(-30, -10), -60, -80;
  const ObserverDesign d = PlaceObserver(sys.A, sys.C, poles);
  ASSERT_TRUE(d.ok()) << d.message;
  const Eigen::VectorXcd achieved = MatchPoles(poles, (sys.A - d.L * sys.C).eigenvalues());
  EXPECT_LT((achieved - poles).cwiseAbs().maxCoeff(), 1e-8 * 80);
}

TEST(ObserverDesignTest, RefusesUndetectablePairsInObserverWords) {
  // The unstable mode at +1 is invisible in y.
  MatrixXd A = Eigen::Vector2d(1.0, -1.0).asDiagonal(), C(1, 2);
  C << 0, 1;
  const ObserverDesign lqr = LqrObserver(A, C, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  EXPECT_FALSE(lqr.ok());
  EXPECT_NE(lqr.message.find("(A, C) is not detectable"), std::string::npos) << lqr.message;
  Eigen::VectorXcd poles(2);
  poles << -2, -3;
  const ObserverDesign place = PlaceObserver(A, C, poles);
  EXPECT_FALSE(place.ok());
  EXPECT_NE(place.message.find("(A, C) is not observable"), std::string::npos) << place.message;
}

}  // namespace
}  // namespace armctl::control
