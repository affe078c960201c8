#include "armctl/control/pole_placement.hpp"

#include <gtest/gtest.h>

#include <random>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXcd;
using cplx = std::complex<double>;

VectorXcd Poles(std::initializer_list<cplx> p) {
  VectorXcd v(static_cast<Eigen::Index>(p.size()));
  Eigen::Index i = 0;
  for (const cplx& z : p) v(i++) = z;
  return v;
}

struct PlacementThesisTest : ::testing::Test {
  linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
};

// Section 3.5 with the corrected pairing (docs/thesis-notes.md, item 1): a pole repeated rank(B)
// times fixes its eigenvectors' span, so Kpp is unique and any correct method reproduces it.
TEST_F(PlacementThesisTest, Kpp1AndKpp2) {
  const PlacementResult pp1 = PlacePoles(sys.A, sys.B, Poles({-50, -50, -5, -5}));
  ASSERT_TRUE(pp1.ok()) << pp1.message;
  MatrixXd printed1(2, 4);
  printed1 << 670.08, 48.26, 133.55, 10.21, 48.26, 27.31, 10.21, 0.6067;
  const PlacementResult pp2 = PlacePoles(sys.A, sys.B, Poles({-200, -200, -20, -20}));
  ASSERT_TRUE(pp2.ok()) << pp2.message;
  MatrixXd printed2(2, 4);
  printed2 << 10117.04, 744.81, 549.22, 40.86, 744.81, 409.58, 40.86, 17.42;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double unit1 = j == 3 && i == 1 ? 1e-4 : 0.011;
      EXPECT_NEAR(pp1.K(i, j), printed1(i, j), unit1) << "Kpp1 " << i << j;
      EXPECT_NEAR(pp2.K(i, j), printed2(i, j), 0.011) << "Kpp2 " << i << j;
    }
  }
  EXPECT_LT(pp1.max_relative_error, 1e-9);
  EXPECT_LT(pp2.max_relative_error, 1e-9);
  EXPECT_TRUE(pp1.warnings.empty());
}

// For a single input the gain is unique: the robust method and Ackermann must agree.
TEST(PlacePolesTest, SingleInputAgreesWithAckermann) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  for (int n : {2, 3, 4, 5}) {
    MatrixXd A(n, n), B(n, 1);
    for (auto* M : {&A, &B}) {
      for (Eigen::Index k = 0; k < M->size(); ++k) M->data()[k] = normal(rng);
    }
    VectorXcd poles(n);
    for (int i = 0; i < n; ++i) poles(i) = -1.0 - i;
    if (n >= 3) {
      poles(0) = cplx(-1.5, 2.0);
      poles(1) = cplx(-1.5, -2.0);
    }
    const PlacementResult knv = PlacePoles(A, B, poles);
    const PlacementResult ack = Ackermann(A, B, poles);
    ASSERT_TRUE(knv.ok()) << knv.message;
    ASSERT_TRUE(ack.ok()) << ack.message;
    EXPECT_LT((knv.K - ack.K).norm(), 1e-7 * ack.K.norm()) << "n = " << n;
  }
}

// Seeded random systems up to n = 10, m = 3: the achieved poles within 1e-6 (relative) of the
// request, real and complex-conjugate poles mixed, some repeated up to rank(B) times.
TEST(PlacePolesTest, RandomSystemsHitTheirPoles) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(0.5, 6.0);
  const std::pair<int, int> sizes[] = {{2, 1}, {3, 1}, {4, 1}, {4, 2},  {5, 2}, {6, 2},
                                       {6, 3}, {8, 2}, {8, 3}, {10, 2}, {10, 3}};
  for (const auto& [n, m] : sizes) {
    for (int trial = 0; trial < 10; ++trial) {
      MatrixXd A(n, n), B(n, m);
      for (auto* M : {&A, &B}) {
        for (Eigen::Index k = 0; k < M->size(); ++k) M->data()[k] = normal(rng);
      }
      VectorXcd poles(n);
      int i = 0;
      if (m >= 2 && n >= 4 && trial % 3 == 0) {  // a pole repeated twice
        poles(0) = poles(1) = -2.5;
        i = 2;
      }
      while (i < n) {
        if (i + 1 < n && trial % 2 == 0) {
          const cplx z(-uniform(rng), uniform(rng));
          poles(i++) = z;
          poles(i++) = std::conj(z);
        } else {
          poles(i++) = -uniform(rng);
        }
      }
      const PlacementResult r = PlacePoles(A, B, poles);
      ASSERT_TRUE(r.ok()) << n << "x" << m << " trial " << trial << ": " << r.message;
      EXPECT_LT(r.max_relative_error, 1e-6)
          << n << "x" << m << " trial " << trial << " cond " << r.eigenvector_condition;
      const VectorXcd achieved = MatchPoles(poles, (A - B * r.K).eigenvalues());
      for (Eigen::Index k = 0; k < n; ++k) {
        EXPECT_LT(std::abs(achieved(k) - poles(k)) / std::max(1.0, std::abs(poles(k))), 1e-6);
      }
    }
  }
}

// The sweeps make the eigenvectors better conditioned than the starting guess would.
TEST(PlacePolesTest, RobustChoiceIsWellConditioned) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  PlacementOptions one_sweep;
  one_sweep.max_iterations = 1;
  const VectorXcd poles = Poles({cplx(-6, 3), cplx(-6, -3), -10, -14});
  const PlacementResult quick = PlacePoles(sys.A, sys.B, poles, one_sweep);
  const PlacementResult full = PlacePoles(sys.A, sys.B, poles);
  ASSERT_TRUE(quick.ok() && full.ok());
  EXPECT_LE(full.eigenvector_condition, quick.eigenvector_condition * (1 + 1e-9));
  EXPECT_LT(full.max_relative_error, 1e-9);
}

TEST(PlacePolesTest, Refusals) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  EXPECT_EQ(PlacePoles(sys.A, sys.B, Poles({-1, -2, -3})).status, PlacementStatus::kWrongPoleCount);
  EXPECT_EQ(PlacePoles(sys.A, sys.B, Poles({cplx(-1, 1), -2, -3, -4})).status,
            PlacementStatus::kUnpairedComplexPole);
  const PlacementResult triple = PlacePoles(sys.A, sys.B, Poles({-1, -1, -1, -4}));
  EXPECT_EQ(triple.status, PlacementStatus::kMultiplicityTooHigh);
  EXPECT_NE(triple.message.find("rank(B) = 2"), std::string::npos) << triple.message;
  MatrixXd A = Eigen::Vector3d(-1.0, 2.0, -3.0).asDiagonal(), B(3, 1);
  B << 1, 0, 1;
  const PlacementResult unc = PlacePoles(A, B, Poles({-1, -2, -3}));
  EXPECT_EQ(unc.status, PlacementStatus::kNotControllable);
  EXPECT_NE(unc.message.find("mode at 2"), std::string::npos) << unc.message;
  MatrixXd B2(3, 2);
  B2 << 1, 2, 1, 2, 1, 2;
  EXPECT_EQ(PlacePoles(A, B2, Poles({-1, -2, -3})).status, PlacementStatus::kRankDeficientB);
  EXPECT_THROW(Ackermann(sys.A, sys.B, Poles({-1, -2, -3, -4})), std::invalid_argument);
  EXPECT_THROW(PlacePoles(MatrixXd::Zero(2, 3), B, Poles({-1, -2})), std::invalid_argument);
}

TEST(PlacePolesTest, WarnsWhenAPoleIsFarFromItsTarget) {
  // A nearly uncontrollable mode: placement succeeds formally, but ill-conditioning can move
  // the poles; the warning threshold is what MATLAB uses (10%). Exercise the reporting path
  // with a tiny threshold instead of relying on an accident of rounding.
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  PlacementOptions strict;
  strict.warn_relative_error = -1.0;  // every pole "too far"
  const PlacementResult r = PlacePoles(sys.A, sys.B, Poles({-50, -50, -5, -5}), strict);
  EXPECT_EQ(r.warnings.size(), 4u);
}

// The closed loop's eigenvalues in extended precision (an independent check of the double
// one), each matched to the nearest requested pole not yet taken.
Eigen::VectorXcd ExtendedPrecisionPoles(const MatrixXd& A, const MatrixXd& B, const MatrixXd& K,
                                        const VectorXcd& requested) {
  using MatrixXl = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const MatrixXl closed = A.cast<long double>() - B.cast<long double>() * K.cast<long double>();
  const Eigen::EigenSolver<MatrixXl> eig(closed);
  const auto found = eig.eigenvalues();
  VectorXcd out(requested.size());
  std::vector<bool> taken(static_cast<size_t>(found.size()), false);
  for (Eigen::Index i = 0; i < requested.size(); ++i) {
    Eigen::Index best = -1;
    for (Eigen::Index j = 0; j < found.size(); ++j) {
      const cplx f(static_cast<double>(found(j).real()), static_cast<double>(found(j).imag()));
      if (!taken[static_cast<size_t>(j)] &&
          (best < 0 ||
           std::abs(f - requested(i)) < std::abs(cplx(static_cast<double>(found(best).real()),
                                                      static_cast<double>(found(best).imag())) -
                                                 requested(i)))) {
        best = j;
      }
    }
    taken[static_cast<size_t>(best)] = true;
    out(i) = cplx(static_cast<double>(found(best).real()), static_cast<double>(found(best).imag()));
  }
  return out;
}

// A placement reported as a success places every pole, however small beside the others: a
// pole of 1e-9 among poles of order 1 is judged against the accuracy the eigenvalue check
// resolves (PlacementResult::check_floor), not against 1 (which let it land 100 times too far
// and still be a success). The reference is the closed loop's spectrum in extended precision.
TEST(PlacePolesTest, ASuccessPlacesEvenATinyPoleToTheBar) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  int successes = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 3 + trial % 4, m = 1 + trial % 2;
    MatrixXd A(n, n), B(n, m);
    for (double& v : A.reshaped()) v = normal(rng);
    for (double& v : B.reshaped()) v = normal(rng);
    VectorXcd poles(n);
    for (int i = 0; i < n; ++i) poles(i) = -1.0 - i - 0.5 * normal(rng) * normal(rng);
    poles(0) = -std::pow(10.0, -8.0 - (trial % 3));  // 1e-8, 1e-9 or 1e-10
    for (const bool ackermann : {false, true}) {
      if (ackermann && m != 1) continue;
      const PlacementResult r = ackermann ? Ackermann(A, B, poles) : PlacePoles(A, B, poles);
      if (!r.ok()) continue;
      ++successes;
      const VectorXcd exact = ExtendedPrecisionPoles(A, B, r.K, poles);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double allowed = 1e-6 * std::max(std::abs(poles(i)), r.check_floor(i));
        EXPECT_LE(std::abs(exact(i) - poles(i)), 2.0 * allowed)
            << "trial " << trial << (ackermann ? " (Ackermann)" : "") << ": pole " << poles(i)
            << " at " << exact(i) << ", floor " << r.check_floor(i);
      }
      // The tiny pole's floor is its check's resolution, far below the other poles.
      EXPECT_LT(r.check_floor(0), 0.1) << "trial " << trial;
    }
  }
  EXPECT_GT(successes, 150);
}

}  // namespace
}  // namespace armctl::control
