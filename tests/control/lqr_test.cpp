#include "armctl/control/lqr.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <limits>
#include <random>
#include <thread>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/linear/linearization.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXd;
using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

// Newton-Kleinman refinement of a stabilising gain in long double: each step solves the
// Lyapunov equation (A - BK)'P + P(A - BK) + Q + K'RK = 0 by its Kronecker form. An
// implementation independent of the Schur/QZ solver under test.
MatrixXd RefinedGain(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                     MatrixXd K0, int steps = 6) {
  const auto n = A.rows();
  const MatrixXld Al = A.cast<long double>(), Bl = B.cast<long double>();
  const MatrixXld Ql = Q.cast<long double>(), Rl = R.cast<long double>();
  MatrixXld K = K0.cast<long double>();
  const MatrixXld I = MatrixXld::Identity(n, n);
  for (int s = 0; s < steps; ++s) {
    const MatrixXld Ac = Al - Bl * K;
    MatrixXld L(n * n, n * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        // vec(Ac' P + P Ac) = (I kron Ac' + Ac' kron I) vec(P)
        L.block(i * n, j * n, n, n) =
            Ac(j, i) * I + (i == j ? MatrixXld(Ac.transpose()) : MatrixXld::Zero(n, n));
      }
    }
    const MatrixXld rhs = -(Ql + K.transpose() * Rl * K);
    const Eigen::Matrix<long double, Eigen::Dynamic, 1> vecP = L.fullPivLu().solve(
        Eigen::Map<const Eigen::Matrix<long double, Eigen::Dynamic, 1>>(rhs.data(), n * n));
    const MatrixXld P = Eigen::Map<const MatrixXld>(vecP.data(), n, n);
    K = Rl.fullPivLu().solve(Bl.transpose() * (0.5L * (P + P.transpose())));
  }
  return K.cast<double>();
}

double MaxRelativeEntryError(const MatrixXd& K, const MatrixXd& ref) {
  return ((K - ref).cwiseAbs().array() / ref.cwiseAbs().array().max(1e-300)).maxCoeff();
}

// Checks K against a thesis matrix printed with 2 decimals (truncated or rounded: one unit of
// the last printed digit either way).
void ExpectMatchesPrinted(const MatrixXd& K, const MatrixXd& printed, double unit) {
  for (Eigen::Index i = 0; i < K.rows(); ++i) {
    for (Eigen::Index j = 0; j < K.cols(); ++j) {
      EXPECT_NEAR(K(i, j), printed(i, j), unit) << "entry (" << i << "," << j << ")";
    }
  }
}

struct LqrThesisTest : ::testing::Test {
  linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  MatrixXd R = MatrixXd::Identity(2, 2);
};

// (3.19): Q1 = 1e9 diag(1, 1, 1e-6, 1e-6); Klqr1 as printed in section 3.5.
TEST_F(LqrThesisTest, Klqr1) {
  const MatrixXd Q = (1e9 * Eigen::Vector4d(1, 1, 1e-6, 1e-6)).asDiagonal();
  const LqrResult r = Lqr(sys.A, sys.B, Q, R);
  ASSERT_TRUE(r.ok()) << r.message;
  MatrixXd printed(2, 4);
  printed << 31663.09, 2.56, 394.95, 24.35, 1.08, 31624.6, 24.34, 77.94;
  ExpectMatchesPrinted(r.K, printed, 0.011);
  // Every entry to at least 5 significant digits against the long-double reference (the
  // entries span 4 orders of magnitude inside one matrix).
  EXPECT_LT(MaxRelativeEntryError(r.K, RefinedGain(sys.A, sys.B, Q, R, r.K)), 1e-5);
  EXPECT_LT(r.relative_residual, 1e-10);
}

// (3.20): Q2 = 1e-12 diag(1, 1, 1e-6, 1e-6), entries down to 1e-18.
TEST_F(LqrThesisTest, Klqr2) {
  const MatrixXd Q = (1e-12 * Eigen::Vector4d(1, 1, 1e-6, 1e-6)).asDiagonal();
  const LqrResult r = Lqr(sys.A, sys.B, Q, R);
  ASSERT_TRUE(r.ok()) << r.message;
  MatrixXd printed(2, 4);
  printed << 80.6, 3.78, 15.76, 1.16, 0.64, 3.51, 0.2, 0.07;
  ExpectMatchesPrinted(r.K, printed, 0.011);
  EXPECT_LT(MaxRelativeEntryError(r.K, RefinedGain(sys.A, sys.B, Q, R, r.K)), 1e-5);
  // With Q ~ 0 the optimal loop mirrors the unstable poles and keeps the stable ones.
  std::vector<double> re(4);
  for (int i = 0; i < 4; ++i) re[static_cast<size_t>(i)] = r.closed_loop_poles(i).real();
  std::sort(re.begin(), re.end());
  EXPECT_NEAR(re[0], -57.3328, 1e-3);
  EXPECT_NEAR(re[1], -5.0954, 1e-3);
  EXPECT_NEAR(re[2], -3.1282, 1e-3);
  EXPECT_NEAR(re[3], -0.3459, 1e-3);
}

// Klqr1's Q spans 1e9 .. 1e3: balanced, the Schur solution alone is accurate; unbalanced, it
// is not, and the Newton steps that a residual above 10 n eps triggers repair it. Either way
// the gain returned is accurate.
TEST_F(LqrThesisTest, Klqr1IsAccurateBalancedOrNot) {
  const MatrixXd Q = (1e9 * Eigen::Vector4d(1, 1, 1e-6, 1e-6)).asDiagonal();
  LqrOptions plain;
  plain.balance = false;
  const LqrResult unbalanced = Lqr(sys.A, sys.B, Q, R, plain);
  const LqrResult balanced = Lqr(sys.A, sys.B, Q, R);
  ASSERT_TRUE(unbalanced.ok() && balanced.ok());
  const MatrixXd ref = RefinedGain(sys.A, sys.B, Q, R, balanced.K);
  EXPECT_LT(MaxRelativeEntryError(balanced.K, ref), 1e-9);
  EXPECT_LT(MaxRelativeEntryError(unbalanced.K, ref), 1e-9);
  EXPECT_LT(balanced.relative_residual, 10.0 * 4 * std::numeric_limits<double>::epsilon());
}

TEST(LqrTest, DoubleIntegratorClosedForm) {
  MatrixXd A(2, 2), B(2, 1), Q(2, 2), R(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  for (double q1 : {1e-4, 1.0, 1e6}) {
    for (double r : {1e-3, 1.0, 50.0}) {
      Q << q1, 0, 0, 2.0;
      R << r;
      const LqrResult res = Lqr(A, B, Q, R);
      ASSERT_TRUE(res.ok()) << res.message;
      const double k1 = std::sqrt(q1 / r);
      const double k2 = std::sqrt(2.0 / r + 2.0 * k1);
      EXPECT_NEAR(res.K(0, 0), k1, 1e-9 * k1) << "q1 " << q1 << " r " << r;
      EXPECT_NEAR(res.K(0, 1), k2, 1e-9 * k2) << "q1 " << q1 << " r " << r;
    }
  }
}

// Random stabilisable systems of several sizes: residual, stability, symmetry.
TEST(LqrTest, RandomSystems) {
  std::mt19937 rng(2024);
  std::normal_distribution<double> normal;
  const std::pair<int, int> sizes[] = {{1, 1}, {2, 1}, {3, 2},  {4, 2}, {6, 2},
                                       {7, 3}, {8, 3}, {10, 2}, {10, 3}};
  for (const auto& [n, m] : sizes) {
    for (int trial = 0; trial < 10; ++trial) {
      MatrixXd A(n, n), B(n, m), G(n + m, n + m);
      for (auto* M : {&A, &B, &G}) {
        for (Eigen::Index k = 0; k < M->size(); ++k) M->data()[k] = normal(rng);
      }
      // [Q N; N' R] = G G' + diag(1e-3 I, 0.1 I): jointly PSD, R positive definite.
      MatrixXd W = G * G.transpose();
      W.diagonal().head(n).array() += 1e-3;
      W.diagonal().tail(m).array() += 0.1;
      const MatrixXd Q = W.topLeftCorner(n, n), R = W.bottomRightCorner(m, m);
      for (bool with_n : {false, true}) {
        LqrOptions options;
        if (with_n) options.N = W.topRightCorner(n, m);
        const LqrResult r = Lqr(A, B, Q, R, options);
        ASSERT_TRUE(r.ok()) << n << "x" << m << " trial " << trial << ": " << r.message;
        EXPECT_LT(r.relative_residual, 1e-10) << n << "x" << m << " trial " << trial;
        EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
        EXPECT_EQ(r.P, r.P.transpose());
        EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(r.P).eigenvalues()(0),
                  -1e-9 * r.P.norm());
      }
    }
  }
}

// The cross term, checked against the equivalent problem without it:
// u = v - R^-1 N' x turns (A, Q, N) into (A - B R^-1 N', Q - N R^-1 N', 0).
TEST(LqrTest, CrossTermMatchesEliminatedProblem) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  const int n = 4, m = 2;
  MatrixXd A(n, n), B(n, m);
  for (auto* M : {&A, &B}) {
    for (Eigen::Index k = 0; k < M->size(); ++k) M->data()[k] = normal(rng);
  }
  const MatrixXd Q = 4.0 * MatrixXd::Identity(n, n);
  const MatrixXd R = MatrixXd::Identity(m, m);
  MatrixXd N(n, m);
  N << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.0, 0.1;
  LqrOptions with_n;
  with_n.N = N;
  const LqrResult direct = Lqr(A, B, Q, R, with_n);
  const LqrResult eliminated = Lqr(A - B * N.transpose(), B, Q - N * N.transpose(), R);
  ASSERT_TRUE(direct.ok() && eliminated.ok());
  EXPECT_LT((direct.K - (eliminated.K + N.transpose())).norm(), 1e-10 * direct.K.norm());
  EXPECT_LT((direct.P - eliminated.P).norm(), 1e-10 * direct.P.norm());
}

// An R with condition number 1e10 goes through the extended pencil (QZ); the result must
// still be the Riccati solution.
TEST(LqrTest, IllConditionedRUsesTheExtendedPencil) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  const MatrixXd Q = MatrixXd::Identity(4, 4);
  const MatrixXd R = Eigen::Vector2d(1.0, 1e-10).asDiagonal();
  const LqrResult r = Lqr(sys.A, sys.B, Q, R);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.relative_residual, 1e-10);
  EXPECT_LT(MaxRelativeEntryError(r.K, RefinedGain(sys.A, sys.B, Q, R, r.K)), 1e-6);
}

TEST(LqrTest, RefusesWithAStatus) {
  MatrixXd A(2, 2), B(2, 1), Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  EXPECT_EQ(Lqr(A, B, Q, -R).status, LqrStatus::kRNotPositiveDefinite);
  EXPECT_EQ(Lqr(A, B, Q, MatrixXd::Zero(1, 1)).status, LqrStatus::kRNotPositiveDefinite);
  MatrixXd Qbad(2, 2);
  Qbad << 1, 0, 0, -1;
  EXPECT_EQ(Lqr(A, B, Qbad, R).status, LqrStatus::kQNotPositiveSemidefinite);
  MatrixXd Qasym(2, 2);
  Qasym << 1, 1, 0, 1;
  EXPECT_EQ(Lqr(A, B, Qasym, R).status, LqrStatus::kQNotPositiveSemidefinite);
  // An unstable mode (at +1) that the input cannot reach.
  MatrixXd Au(2, 2), Bu(2, 1);
  Au << 1, 0, 0, -1;
  Bu << 0, 1;
  const LqrResult u = Lqr(Au, Bu, Q, R);
  EXPECT_EQ(u.status, LqrStatus::kNotStabilizable);
  EXPECT_NE(u.message.find("not stabilisable"), std::string::npos) << u.message;
  // Undamped oscillator with Q = 0: eigenvalues +-i stay on the axis, no stabilising solution.
  MatrixXd Ao(2, 2);
  Ao << 0, 1, -1, 0;
  const LqrResult o = Lqr(Ao, B, MatrixXd::Zero(2, 2), R);
  EXPECT_EQ(o.status, LqrStatus::kNoStabilizingSolution) << o.message;
  EXPECT_FALSE(o.message.empty());
  EXPECT_THROW(Lqr(A, B, MatrixXd::Identity(3, 3), R), std::invalid_argument);
  EXPECT_THROW(Lqr(A, MatrixXd::Zero(3, 1), Q, R), std::invalid_argument);
  MatrixXd Anan = A;
  Anan(0, 0) = std::nan("");
  EXPECT_THROW(Lqr(Anan, B, Q, R), std::invalid_argument);
}

TEST(DiscreteLqrTest, RandomSystemsSatisfyTheDare) {
  std::mt19937 rng(99);
  std::normal_distribution<double> normal;
  for (const auto& [n, m] : {std::pair{2, 1}, {4, 2}, {6, 3}, {10, 3}}) {
    for (int trial = 0; trial < 10; ++trial) {
      MatrixXd A(n, n), B(n, m);
      for (auto* M : {&A, &B}) {
        for (Eigen::Index k = 0; k < M->size(); ++k) M->data()[k] = normal(rng);
      }
      A *= 1.5 / std::sqrt(static_cast<double>(n));  // some eigenvalues outside the unit disk
      const LqrResult r = DiscreteLqr(A, B, MatrixXd::Identity(n, n), MatrixXd::Identity(m, m));
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_LT(r.relative_residual, 1e-10);
      EXPECT_LT(r.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0);
    }
  }
}

// Sampled LQR with weights Q T, R T tends to the continuous LQR as T -> 0 (error O(T)).
TEST(DiscreteLqrTest, ConvergesToContinuousAsSampleTimeShrinks) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  const MatrixXd Q = Eigen::Vector4d(100, 100, 1, 1).asDiagonal();
  const MatrixXd R = MatrixXd::Identity(2, 2);
  const LqrResult c = Lqr(sys.A, sys.B, Q, R);
  ASSERT_TRUE(c.ok());
  double previous = 1e300;
  for (double T : {1e-2, 1e-3, 1e-4}) {
    const linear::DiscreteModel d = linear::ZeroOrderHold(sys.A, sys.B, T);
    const LqrResult r = DiscreteLqr(d.Ad, d.Bd, Q * T, R * T);
    ASSERT_TRUE(r.ok()) << r.message;
    const double err = (r.K - c.K).norm() / c.K.norm();
    EXPECT_LT(err, previous / 5.0) << "T = " << T;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

}  // namespace
}  // namespace armctl::control

namespace armctl::control {
namespace {

// Solves on two threads at once are the solve alone, bit for bit: the LAPACK below the ordered
// QZ is a serial OpenBLAS that is not safe for two threads (platform/blas_lock.hpp), and an
// unguarded pair of Riccati solves once failed its own checks in a parallel sampling study.
TEST(LqrThreadsTest, ConcurrentDiscreteSolvesAreTheSolveAlone) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(6, 6), B(6, 2);
  for (Eigen::Index i = 0; i < A.size(); ++i) A(i) = 0.4 * normal(rng);
  for (Eigen::Index i = 0; i < B.size(); ++i) B(i) = normal(rng);
  const Eigen::MatrixXd Q = Eigen::VectorXd::LinSpaced(6, 1e3, 1.0).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(2, 2);
  const LqrResult alone = DiscreteLqr(A, B, Q, R);
  ASSERT_TRUE(alone.ok()) << alone.message;
  std::atomic<int> differ{0};
  const auto hammer = [&] {
    for (int k = 0; k < 400; ++k) {
      const LqrResult r = DiscreteLqr(A, B, Q, R);
      if (!r.ok() || r.P != alone.P || r.K != alone.K) ++differ;
    }
  };
  std::thread one(hammer), two(hammer);
  one.join();
  two.join();
  EXPECT_EQ(differ.load(), 0);
}

}  // namespace
}  // namespace armctl::control
