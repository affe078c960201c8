#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/lmi/problem.hpp"

namespace armctl::lmi {
namespace {

using Eigen::MatrixXd;

class LmiBackendTest : public ::testing::TestWithParam<SdpBackend> {
 protected:
  LmiOptions Options() const {
    LmiOptions o;
    o.backend = GetParam();
    return o;
  }
};

// A'P + PA < 0, P > 0.
LmiProblem Lyapunov(const MatrixXd& A, double alpha = 0.0) {
  LmiProblem p;
  const auto P = p.NewSymmetric(static_cast<int>(A.rows()), "P");
  p.Add(P > 0, "P > 0");
  p.Add(A.transpose() * AffineExpr(P) + AffineExpr(P) * A + 2.0 * alpha * AffineExpr(P) < 0,
        "A'P + PA + 2 alpha P < 0");
  return p;
}

MatrixXd StableA() {
  MatrixXd A(3, 3);
  A << -1.0, 2.0, 0.0, -3.0, -1.5, 1.0, 0.5, 0.0, -0.7;
  return A;
}

TEST_P(LmiBackendTest, LyapunovFeasibleForStableMatrix) {
  const MatrixXd A = StableA();
  ASSERT_LT(A.eigenvalues().real().maxCoeff(), 0.0);
  const LmiResult r = Solve(Lyapunov(A), Options());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.certified);
  EXPECT_LT(r.objective, 0.0);  // t* < 0
  // Independent re-check of the returned P.
  const MatrixXd P = r.Value(SymmetricVariable{0, 3});
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues()(0), 0.0);
  EXPECT_LT(Eigen::SelfAdjointEigenSolver<MatrixXd>(A.transpose() * P + P * A).eigenvalues()(2),
            0.0);
  ASSERT_EQ(r.checks.size(), 2u);
  EXPECT_NEAR(r.checks[0].min_eigenvalue,
              Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues()(0), 1e-12);
}

TEST_P(LmiBackendTest, LyapunovInfeasibleForUnstableMatrix) {
  MatrixXd A = StableA();
  A(2, 2) = 0.4;  // now unstable
  ASSERT_GT(A.eigenvalues().real().maxCoeff(), 0.0);
  const LmiResult r = Solve(Lyapunov(A), Options());
  EXPECT_EQ(r.status, LmiStatus::kInfeasible) << r.message;
  EXPECT_FALSE(r.certified);
  EXPECT_EQ(r.values.size(), 0);
}

// The largest alpha with P > 0, A'P + PA + 2 alpha P < 0 is -max Re eig(A).
TEST_P(LmiBackendTest, DecayRateBisectionFindsTheSpectralAbscissa) {
  const MatrixXd A = StableA();
  const double abscissa = -A.eigenvalues().real().maxCoeff();
  const double tol = 1e-3;
  const BisectionResult b = MaximizeByBisection([&](double alpha) { return Lyapunov(A, alpha); },
                                                0.0, 5.0, tol, Options());
  ASSERT_TRUE(b.best.has_value());
  EXPECT_NEAR(*b.best, abscissa, 2 * tol);
  EXPECT_LE(*b.best, abscissa);  // never claims more than the truth
  EXPECT_TRUE(b.at_best.certified);
  EXPECT_GT(b.solves, 5);
}

// State feedback on the arm's linearisation: X A' + A X - B W - W'B' + 2 alpha X < 0, X > 0,
// K = W X^-1 places every closed-loop pole left of -alpha.
TEST_P(LmiBackendTest, StateFeedbackOnTheArm) {
  const linear::StateSpace sys = linear::LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  for (double alpha : {0.0, 2.0}) {
    LmiProblem p;
    const auto X = p.NewSymmetric(4, "X");
    const auto W = p.NewMatrix(2, 4, "W");
    const AffineExpr BW = sys.B * AffineExpr(W);
    p.Add(X > 0, "X > 0");
    p.Add(AffineExpr(X) * sys.A.transpose() + sys.A * AffineExpr(X) - BW - Transpose(BW) +
                  2.0 * alpha * AffineExpr(X) <
              0,
          "decay");
    const LmiResult r = Solve(p, Options());
    ASSERT_TRUE(r.ok()) << "alpha " << alpha << ": " << r.message;
    const MatrixXd K = r.Value(W) * r.Value(X).inverse();
    const double worst = (sys.A + sys.B * K * -1.0).eigenvalues().real().maxCoeff();
    EXPECT_LT(worst, -alpha) << "alpha " << alpha;
  }
}

// Bounded real lemma: ||G||_inf < gamma iff some P > 0 makes
// [[A'P + PA, PB, C'], [B'P, -gamma I, D'], [C, D, -gamma I]] < 0. Minimise gamma.
double HInfinityNorm(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, const MatrixXd& D,
                     const LmiOptions& options) {
  LmiProblem p;
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()),
            q = static_cast<int>(C.rows());
  const auto P = p.NewSymmetric(n, "P");
  const auto gamma = p.NewScalar("gamma");
  const AffineExpr PB = AffineExpr(P) * B;
  p.Add(P > 0, "P > 0");
  p.Add(Block({{A.transpose() * AffineExpr(P) + AffineExpr(P) * A, PB, Constant(C.transpose())},
               {Transpose(PB), -(gamma * MatrixXd::Identity(m, m)), Constant(D.transpose())},
               {Constant(C), Constant(D), -(gamma * MatrixXd::Identity(q, q))}}) < 0,
        "bounded real lemma");
  p.Minimize(AffineExpr(gamma));
  const LmiResult r = Solve(p, options);
  EXPECT_TRUE(r.ok()) << r.message;
  return r.Value(gamma);
}

TEST_P(LmiBackendTest, BoundedRealLemma) {
  MatrixXd A(1, 1), B(1, 1), C(1, 1), D = MatrixXd::Zero(1, 1);
  A << -1;
  B << 1;
  C << 1;
  EXPECT_NEAR(HInfinityNorm(A, B, C, D, Options()), 1.0, 1e-4);  // 1/(s+1)
  // 2/(s^2 + 0.2 s + 1): resonance peak 2 / (2 zeta sqrt(1 - zeta^2)), zeta = 0.1.
  MatrixXd A2(2, 2), B2(2, 1), C2(1, 2), D2 = MatrixXd::Zero(1, 1);
  A2 << 0, 1, -1, -0.2;
  B2 << 0, 1;
  C2 << 2, 0;
  const double peak = 2.0 / (2.0 * 0.1 * std::sqrt(1.0 - 0.01));
  EXPECT_NEAR(HInfinityNorm(A2, B2, C2, D2, Options()), peak, 1e-3 * peak);
}

TEST_P(LmiBackendTest, ClearlyInfeasibleWithAnObjective) {
  LmiProblem p;
  const auto X = p.NewSymmetric(2, "X");
  p.Add(X > 0);
  p.Add(AffineExpr(X) + Constant(MatrixXd::Identity(2, 2)) < 0);  // X < -I
  p.Minimize(Trace(AffineExpr(X)));
  const LmiResult r = Solve(p, Options());
  EXPECT_EQ(r.status, LmiStatus::kInfeasible) << r.message;
  LmiProblem q;
  const auto Y = q.NewSymmetric(2, "Y");
  q.Add(Y > 0);
  q.Add(AffineExpr(Y) + Constant(MatrixXd::Identity(2, 2)) < 0);
  EXPECT_EQ(Solve(q, Options()).status, LmiStatus::kInfeasible);
}

// Feasibility is solved first with every LMI shifted, from the centred start: the Lyapunov
// problem is decided there, in one pass.
TEST_P(LmiBackendTest, FeasibilityStartsCentred) {
  const LmiResult r = Solve(Lyapunov(StableA()), Options());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NE(r.solver_message.find("centred start"), std::string::npos) << r.solver_message;
  EXPECT_EQ(r.solver_message.find("first, every LMI shifted"), std::string::npos);
}

// x >= 0 and -x >= 0 leave only x = 0, on the boundary of both: no point satisfies them
// shifted, so the problem as stated (y > 0 the only strict LMI) needs the second pass, and with
// lmilab's semantics (shift_nonstrict) it is infeasible.
TEST_P(LmiBackendTest, BoundarySolutionsNeedTheSecondPass) {
  LmiProblem p;
  const auto x = p.NewScalar("x");
  const auto y = p.NewScalar("y");
  p.Add(AffineExpr(x) >= 0, "x >= 0");
  p.Add(-1.0 * AffineExpr(x) >= 0, "-x >= 0");
  p.Add(AffineExpr(y) > 0, "y > 0");
  LmiOptions o = Options();
  const LmiResult r = Solve(p, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NE(r.solver_message.find("first, every LMI shifted"), std::string::npos)
      << r.solver_message;
  EXPECT_NEAR(r.Value(x), 0.0, 1e-6);
  EXPECT_GT(r.Value(y), o.strict_margin);
  o.shift_nonstrict = true;
  EXPECT_EQ(Solve(p, o).status, LmiStatus::kInfeasible);
}

// x + y > 150 with |x|, |y| <= 100: the centred start (t0 > 150) lies outside the bound, so the
// solver's own start is used, and the problem is still found feasible.
TEST_P(LmiBackendTest, StartOutsideTheBoundIsNotUsed) {
  LmiProblem p;
  const auto x = p.NewScalar("x");
  const auto y = p.NewScalar("y");
  p.Add(AffineExpr(x) + AffineExpr(y) + Constant(MatrixXd::Constant(1, 1, -150.0)) > 0);
  LmiOptions o = Options();
  o.variable_bound = 100.0;
  const LmiResult r = Solve(p, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.solver_message.find("centred start"), std::string::npos) << r.solver_message;
  EXPECT_GT(r.Value(x) + r.Value(y), 150.0);
  EXPECT_LE(std::max(std::abs(r.Value(x)), std::abs(r.Value(y))), 100.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, LmiBackendTest,
                         ::testing::Values(SdpBackend::kCsdp, SdpBackend::kDsdp),
                         [](const auto& info) { return std::string(ToString(info.param)); });

TEST(LmiTest, BackendsAgreeOnTheDecayRateAndNorm) {
  const MatrixXd A = StableA();
  LmiOptions csdp, dsdp;
  csdp.backend = SdpBackend::kCsdp;
  dsdp.backend = SdpBackend::kDsdp;
  const auto make = [&](double alpha) { return Lyapunov(A, alpha); };
  const auto a = MaximizeByBisection(make, 0.0, 5.0, 1e-4, csdp);
  const auto b = MaximizeByBisection(make, 0.0, 5.0, 1e-4, dsdp);
  ASSERT_TRUE(a.best && b.best);
  EXPECT_NEAR(*a.best, *b.best, 3e-4);
}

// Each backend reports every iteration of a solve to the progress hook, with the solve's size.
TEST(LmiTest, EverySolveReportsItsIterations) {
  for (const SdpBackend backend : {SdpBackend::kCsdp, SdpBackend::kDsdp}) {
    std::vector<std::pair<int, int>> seen;
    SetSolveProgressHook(
        [&](int variables, int iteration) { seen.emplace_back(variables, iteration); });
    LmiOptions o;
    o.backend = backend;
    const LmiResult r = Solve(Lyapunov(StableA()), o);
    SetSolveProgressHook({});
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_FALSE(seen.empty()) << ToString(backend);
    EXPECT_GE(static_cast<int>(seen.size()), r.iterations - 2) << ToString(backend);
    for (size_t i = 1; i < seen.size(); ++i) {
      // Within a pass the count grows by one; a second pass starts again at 1.
      EXPECT_TRUE(seen[i].second == seen[i - 1].second + 1 || seen[i].second == 1);
      EXPECT_GT(seen[i].first, 0);
    }
  }
}

TEST(LmiExpressionTest, AlgebraMatchesMatrices) {
  LmiProblem p;
  const auto X = p.NewSymmetric(2, "X");
  const auto W = p.NewMatrix(1, 2, "W");
  const auto s = p.NewScalar("s");
  Eigen::VectorXd v(6);
  v << 1.0, 2.0, 3.0, -1.0, 0.5, 4.0;  // X = [[1, 2], [2, 3]], W = [-1, 0.5], s = 4
  MatrixXd Xv(2, 2), Wv(1, 2), A(2, 2);
  Xv << 1, 2, 2, 3;
  Wv << -1, 0.5;
  A << 0.3, -1, 2, 0.7;
  EXPECT_EQ(AffineExpr(X).Evaluate(v), Xv);
  EXPECT_EQ(AffineExpr(W).Evaluate(v), Wv);
  const AffineExpr e = AffineExpr(X) * A.transpose() + A * AffineExpr(X) - 2.0 * AffineExpr(X);
  EXPECT_TRUE(e.Evaluate(v).isApprox(Xv * A.transpose() + A * Xv - 2.0 * Xv));
  const AffineExpr blk = Block(
      {{AffineExpr(X), Transpose(AffineExpr(W))}, {AffineExpr(W), s * MatrixXd::Identity(1, 1)}});
  MatrixXd expected(3, 3);
  expected << Xv, Wv.transpose(), Wv, 4.0;
  EXPECT_EQ(blk.Evaluate(v), expected);
  EXPECT_DOUBLE_EQ(Trace(AffineExpr(X)).Evaluate(v)(0, 0), 4.0);
  EXPECT_THROW(p.Add(AffineExpr(W) > 0), std::invalid_argument);                 // not square
  EXPECT_THROW(p.Add(A * AffineExpr(X) > 0), std::invalid_argument);             // not symmetric
  EXPECT_THROW(Block({{AffineExpr(X), AffineExpr(W)}}), std::invalid_argument);  // rows differ
}

}  // namespace
}  // namespace armctl::lmi

namespace armctl::lmi {
namespace {

// Shifting the non-strict LMIs as feasp does: the same verdicts on these problems, and the
// non-strict constraint is then met strictly.
TEST(LmiTest, ShiftNonstrictKeepsVerdicts) {
  LmiOptions o;
  o.shift_nonstrict = true;
  LmiProblem p;
  const auto P = p.NewSymmetric(3, "P");
  const MatrixXd A = StableA();
  p.Add(P > 0);
  p.Add(A.transpose() * AffineExpr(P) + AffineExpr(P) * A <= 0);
  const LmiResult r = Solve(p, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.checks[1].min_eigenvalue, 0.0);
  MatrixXd U = A;
  U(2, 2) = 0.4;
  LmiProblem q;
  const auto Q = q.NewSymmetric(3, "Q");
  q.Add(Q > 0);
  q.Add(U.transpose() * AffineExpr(Q) + AffineExpr(Q) * U <= 0);
  EXPECT_EQ(Solve(q, o).status, LmiStatus::kInfeasible);
}

}  // namespace
}  // namespace armctl::lmi
