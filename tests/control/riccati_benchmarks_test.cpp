// The Riccati solvers on the CAREX and DAREX benchmark collections, as SciPy's own test suite
// encodes them (tests/data/riccati/benchmarks.py writes benchmarks.json). What is checked:
//   - a success is never wrong: SciPy's accuracy bar on the residual (recomputed here in long
//     double), the relative residual bar of lqr.hpp, a stable closed loop, a symmetric P;
//   - the forward error of P against a Newton refinement in long double (an implementation
//     independent of the Schur/QZ solver under test) on the cases small enough for it;
//   - the equation's invariances: weights scaled by 1e-6 .. 1e6 (P scales, K does not), and a
//     similarity transform of the state (P -> T'PT, K -> KT);
//   - which cases succeed: all of them but CAREX 11 and 14, refused as marginal with the
//     distance and the margin said (CAREX 11 has no stabilising solution: its Hamiltonian's
//     eigenvalues are on the axis; CAREX 14's closed loop is 5e-13 from it).

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "armctl/control/lqr.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "support/test_support.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using MatrixXld = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
using VectorXld = Eigen::Matrix<long double, Eigen::Dynamic, 1>;

enum class Time { kContinuous, kDiscrete };

struct Case {
  std::string name;
  MatrixXcd A, B, Q, R;
  double bar = 0.0;  // SciPy's bar on the residual's largest entry; 0: SciPy marks it failing
  bool complex = false;
};

MatrixXcd ReadMatrix(const nlohmann::json& j) {
  const auto rows = j.at("rows").get<Eigen::Index>(), cols = j.at("cols").get<Eigen::Index>();
  const std::vector<double> re = j.at("re").get<std::vector<double>>();
  std::vector<double> im(re.size(), 0.0);
  if (j.contains("im")) im = j.at("im").get<std::vector<double>>();
  MatrixXcd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index k = 0; k < cols; ++k) {
      const auto at = static_cast<size_t>(i * cols + k);  // row-major, as numpy flattens
      M(i, k) = {re[at], im[at]};
    }
  }
  return M;
}

std::vector<Case> LoadCases(const char* collection) {
  std::ifstream in(armctl::testing::SourceDir() + "/tests/data/riccati/benchmarks.json");
  EXPECT_TRUE(in.good()) << "tests/data/riccati/benchmarks.json not readable";
  const nlohmann::json all = nlohmann::json::parse(in);
  std::vector<Case> cases;
  for (const nlohmann::json& j : all.at(collection)) {
    Case c;
    c.name = j.at("name").get<std::string>();
    c.A = ReadMatrix(j.at("A"));
    c.B = ReadMatrix(j.at("B"));
    c.Q = ReadMatrix(j.at("Q"));
    c.R = ReadMatrix(j.at("R"));
    c.bar = j.at("bar").is_null() ? 0.0 : j.at("bar").get<double>();
    c.complex = j.at("A").contains("im") || j.at("B").contains("im") || j.at("Q").contains("im") ||
                j.at("R").contains("im");
    cases.push_back(std::move(c));
  }
  return cases;
}

// The Riccati residual of P, in long double, as SciPy's test forms it (no cross term):
//   continuous  PA + A'P + Q - PB R^-1 B'P
//   discrete    A'PA - P + Q - A'PB (R + B'PB)^-1 B'PA
template <typename Matrix>
Matrix Residual(const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R, const Matrix& P,
                Time time) {
  if (time == Time::kContinuous) {
    const Matrix PB = P * B;
    return P * A + A.adjoint() * P + Q - PB * R.fullPivLu().solve(Matrix(PB.adjoint()));
  }
  const Matrix PB = P * B;
  const Matrix S = R + B.adjoint() * PB;
  return A.adjoint() * P * A - P + Q -
         A.adjoint() * PB * S.fullPivLu().solve(Matrix(PB.adjoint() * A));
}

double LargestEntry(const MatrixXcd& M) { return M.cwiseAbs().maxCoeff(); }

// Newton's iteration in long double: each step solves the Lyapunov (continuous) or Stein
// (discrete) equation of the closed loop by its Kronecker form, and is kept only while it
// lowers the long-double residual. It starts from P0 * (1 + 1e-6), away from the solution under
// test (Newton converges to the stabilising solution from any stabilising start), so the
// reference is the iteration's, not P0's digits; `steps_taken` says how many steps it kept.
MatrixXld NewtonReference(const MatrixXd& A_in, const MatrixXd& B_in, const MatrixXd& Q_in,
                          const MatrixXd& R_in, const MatrixXd& P0, Time time,
                          int* steps_taken = nullptr, int steps = 10) {
  const MatrixXld A = A_in.cast<long double>(), B = B_in.cast<long double>();
  const MatrixXld Q = Q_in.cast<long double>(), R = R_in.cast<long double>();
  const auto n = A.rows();
  MatrixXld P = P0.cast<long double>() * (1.0L + 1e-6L);
  if (steps_taken) *steps_taken = 0;
  for (int s = 0; s < steps; ++s) {
    const MatrixXld K =
        time == Time::kContinuous
            ? MatrixXld(R.fullPivLu().solve(B.transpose() * P))
            : MatrixXld((R + B.transpose() * P * B).fullPivLu().solve(B.transpose() * P * A));
    const MatrixXld Ac = A - B * K;
    const MatrixXld rhs = -(Q + K.transpose() * R * K);
    // vec(X) in column-major order; L vec(X) = vec(Ac'X + X Ac) or vec(Ac'X Ac - X).
    MatrixXld L = MatrixXld::Zero(n * n, n * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const Eigen::Index row = j * n + i;
        for (Eigen::Index k = 0; k < n; ++k) {
          if (time == Time::kContinuous) {
            L(row, j * n + k) += Ac(k, i);  // (Ac'X)_ij = sum_k Ac_ki X_kj
            L(row, k * n + i) += Ac(k, j);  // (X Ac)_ij = sum_k X_ik Ac_kj
          } else {
            for (Eigen::Index l = 0; l < n; ++l) L(row, l * n + k) += Ac(k, i) * Ac(l, j);
          }
        }
        if (time == Time::kDiscrete) L(row, row) -= 1.0L;
      }
    }
    const VectorXld x = L.fullPivLu().solve(Eigen::Map<const VectorXld>(rhs.data(), n * n));
    const MatrixXld X = Eigen::Map<const MatrixXld>(x.data(), n, n);
    const MatrixXld next = 0.5L * (X + X.transpose());
    const auto size = [&](const MatrixXld& M) {
      return Residual<MatrixXld>(A, B, Q, R, M, time).norm();
    };
    if (!next.allFinite() || !(size(next) < size(P))) break;
    P = next;
    if (steps_taken) ++*steps_taken;
  }
  return P;
}

bool Stable(const Eigen::VectorXcd& poles, Time time) {
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    if (time == Time::kContinuous ? poles(i).real() >= 0.0 : std::abs(poles(i)) >= 1.0) {
      return false;
    }
  }
  return true;
}

LqrOptions AsRiccatiSolver() {
  LqrOptions o;
  o.allow_indefinite_weights = true;  // CAREX 3, 4, 11 and DAREX 4 have an indefinite Q
  return o;
}

// The checks a success must pass, whoever computed it.
void ExpectHonestSuccess(const Case& c, const LqrResult& r, Time time) {
  const MatrixXd A = c.A.real(), B = c.B.real(), Q = c.Q.real(), R = c.R.real();
  const MatrixXld res =
      Residual<MatrixXld>(A.cast<long double>(), B.cast<long double>(), Q.cast<long double>(),
                          R.cast<long double>(), r.P.cast<long double>(), time);
  const double largest = static_cast<double>(res.cwiseAbs().maxCoeff());
  if (c.bar > 0.0) {
    EXPECT_LE(largest, c.bar) << c.name << ": SciPy's bar";
  }
  EXPECT_LE(r.relative_residual, LqrOptions{}.max_relative_residual) << c.name;
  EXPECT_TRUE(Stable((A - B * r.K).eigenvalues(), time)) << c.name;
  EXPECT_LE((r.P - r.P.transpose()).norm(), 1e-14 * r.P.norm()) << c.name;
}

struct CollectionTest : ::testing::TestWithParam<Time> {
  std::vector<Case> cases = LoadCases(GetParam() == Time::kContinuous ? "carex" : "darex");
  LqrResult Solve(const Case& c, const LqrOptions& o = AsRiccatiSolver()) const {
    return GetParam() == Time::kContinuous
               ? Lqr(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), o)
               : DiscreteLqr(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), o);
  }
};

TEST_P(CollectionTest, EverySuccessMeetsTheBarsAndOnlyTheMarginalCaseIsRefused) {
  int successes = 0, real_cases = 0;
  for (const Case& c : cases) {
    if (c.complex) continue;
    ++real_cases;
    const LqrResult r = Solve(c);
    if (r.ok()) {
      ++successes;
      ExpectHonestSuccess(c, r, GetParam());
    } else {
      EXPECT_TRUE(c.name == "carex11" || c.name == "carex14") << c.name << ": " << r.message;
      EXPECT_EQ(r.status, LqrStatus::kMarginal) << r.message;
      // The message names the pole's distance to the axis and the margin used.
      EXPECT_NE(r.message.find("from the imaginary axis"), std::string::npos) << r.message;
      EXPECT_NE(r.message.find("margin"), std::string::npos) << r.message;
    }
  }
  EXPECT_EQ(successes, real_cases - (GetParam() == Time::kContinuous ? 2 : 0));
}

// An LQR refuses an indefinite Q unless told to solve the bare equation.
TEST_P(CollectionTest, IndefiniteWeightsAreRefusedByDefault) {
  for (const Case& c : cases) {
    if (c.complex) continue;
    const Eigen::VectorXd q_eig =
        Eigen::SelfAdjointEigenSolver<MatrixXd>(MatrixXd(c.Q.real())).eigenvalues();
    const bool indefinite = q_eig(0) < -1e-12 * c.Q.norm();
    const LqrResult r = Solve(c, LqrOptions{});
    EXPECT_EQ(r.status == LqrStatus::kQNotPositiveSemidefinite, indefinite)
        << c.name << ": " << r.message;
  }
}

// Forward error of P against the long-double Newton reference, for n <= 9; DAREX 12 against its
// closed form instead (with A = [0 a; 0 0], B = e2, Q = I, R = 1 the equation gives p12 = 0,
// p11 = 1, p22 = 1 + a^2; Newton's Stein operator there, with a = 1e6, is too ill conditioned
// even in long double to improve on a start 1e-6 away).
TEST_P(CollectionTest, ForwardErrorAgainstLongDoubleNewton) {
  for (const Case& c : cases) {
    if (c.complex || c.A.rows() > 9) continue;
    const LqrResult r = Solve(c);
    if (!r.ok()) continue;
    MatrixXld ref;
    if (c.name == "darex12") {
      const long double a = c.A(0, 1).real();
      ref = MatrixXld::Zero(2, 2);
      ref(0, 0) = 1.0L;
      ref(1, 1) = 1.0L + a * a;
    } else {
      int steps = 0;
      ref =
          NewtonReference(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), r.P, GetParam(), &steps);
      EXPECT_GE(steps, 1) << c.name << ": the reference did not move from its start";
    }
    const double err = static_cast<double>((r.P.cast<long double>() - ref).norm() / ref.norm());
    // DAREX 14 (B = 1e-8 e1, P ~ 3e7) is ill conditioned: SciPy's error there is 1.8e-8 too.
    const double bound = c.name == "darex14" ? 1e-7 : 1e-11;
    EXPECT_LE(err, bound) << c.name;
  }
}

// Q, R -> s Q, s R leaves K and scales P by s, for s from 1e-6 to 1e6 (and to the bit for
// powers of 2) on the cases whose solution is accurate to 1e-11 against the long-double
// reference; on every case, each scaled problem's success passes the checks (SciPy's bar
// scaled by s).
TEST_P(CollectionTest, WeightScalingInvariance) {
  int compared = 0;
  for (const Case& c : cases) {
    if (c.complex) continue;
    const LqrResult base = Solve(c);
    if (!base.ok()) continue;
    bool well_conditioned = false;
    if (c.A.rows() <= 9) {
      const MatrixXld ref =
          NewtonReference(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), base.P, GetParam());
      well_conditioned =
          static_cast<double>((base.P.cast<long double>() - ref).norm() / ref.norm()) <= 1e-11;
    }
    compared += well_conditioned;
    for (double s : {1e-6, 1e-3, 0.1, 7.0, 1e3, 1e6, 1024.0}) {
      Case scaled = c;
      scaled.Q *= s;
      scaled.R *= s;
      scaled.bar *= s;
      const LqrResult r = Solve(scaled);
      if (!well_conditioned) {
        if (r.ok()) ExpectHonestSuccess(scaled, r, GetParam());
        continue;
      }
      ASSERT_TRUE(r.ok()) << c.name << " s = " << s << ": " << r.message;
      if (s == 1024.0) {
        EXPECT_EQ(r.K, base.K) << c.name;
        continue;
      }
      EXPECT_LE((r.K - base.K).norm(), 1e-9 * std::max(1.0, base.K.norm())) << c.name << " s " << s;
      EXPECT_LE((r.P - s * base.P).norm(), 1e-9 * s * base.P.norm()) << c.name << " s " << s;
    }
  }
  EXPECT_GE(compared, 8);
}

// x -> T x with T well conditioned: A -> T^-1 A T, B -> T^-1 B, Q -> T'QT, then P -> T'PT and
// K -> K T.
TEST_P(CollectionTest, SimilarityInvarianceOnAWellConditionedCase) {
  const Case& c = GetParam() == Time::kContinuous ? cases[2] : cases[9];  // carex3, darex6
  ASSERT_EQ(c.A.rows(), 4);
  MatrixXd T(4, 4);
  T << 2, 1, 0, 0.5, 0, 1, -1, 0, 0.3, 0, 1.5, 0.2, 0, 0.4, 0, 1;
  const MatrixXd Ti = T.inverse();
  Case moved = c;
  moved.A = (Ti * c.A.real() * T).cast<std::complex<double>>();
  moved.B = (Ti * c.B.real()).cast<std::complex<double>>();
  moved.Q = (T.transpose() * c.Q.real() * T).cast<std::complex<double>>();
  const LqrResult base = Solve(c), r = Solve(moved);
  ASSERT_TRUE(base.ok() && r.ok()) << base.message << r.message;
  EXPECT_LE((r.P - T.transpose() * base.P * T).norm(), 1e-12 * r.P.norm()) << c.name;
  EXPECT_LE((r.K - base.K * T).norm(), 1e-12 * r.K.norm()) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Riccati, CollectionTest,
                         ::testing::Values(Time::kContinuous, Time::kDiscrete),
                         [](const ::testing::TestParamInfo<Time>& info) {
                           return info.param == Time::kContinuous ? "Carex" : "Darex";
                         });

// SciPy's three complex DARE cases, through the real embedding: SciPy's bar, a Hermitian P, a
// stable closed loop, and the realified problem's K (K's real and imaginary parts).
TEST(ComplexRiccatiTest, ScipysComplexCasesMeetItsBar) {
  int solved = 0;
  for (const Case& c : LoadCases("darex")) {
    if (!c.complex) continue;
    const ComplexLqrResult r = ComplexDiscreteLqr(c.A, c.B, c.Q, c.R);
    ASSERT_TRUE(r.ok()) << c.name << ": " << r.message;
    ++solved;
    EXPECT_LE(LargestEntry(Residual<MatrixXcd>(c.A, c.B, c.Q, c.R, r.P, Time::kDiscrete)), c.bar)
        << c.name;
    EXPECT_LE((r.P - r.P.adjoint()).norm(), 1e-14 * r.P.norm()) << c.name;
    EXPECT_LT(r.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0) << c.name;
    const MatrixXcd S = c.R + c.B.adjoint() * r.P * c.B;
    EXPECT_LE((r.K - S.fullPivLu().solve(c.B.adjoint() * r.P * c.A)).norm(), 1e-12 * r.K.norm())
        << c.name;
  }
  EXPECT_EQ(solved, 3);
}

// A real problem given as complex matrices gives the real answer.
TEST(ComplexRiccatiTest, RealDataGivesTheRealSolution) {
  for (const Case& c : LoadCases("carex")) {
    if (c.A.rows() > 9) continue;
    const LqrResult real = Lqr(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), AsRiccatiSolver());
    const ComplexLqrResult cx = ComplexLqr(c.A, c.B, c.Q, c.R, AsRiccatiSolver());
    if (!real.ok()) continue;
    ASSERT_TRUE(cx.ok()) << c.name << ": " << cx.message;
    EXPECT_LE(cx.P.imag().norm(), 1e-12 * real.P.norm()) << c.name;
    EXPECT_LE((cx.P.real() - real.P).norm(), 1e-10 * real.P.norm()) << c.name;
  }
}

// DAREX 3 (R = 0) and DAREX 4 (R singular): the extended pencil needs no R^-1.
TEST(DiscreteLqrTest, SingularRIsSolvedWhenRPlusBtPBIsDefinite) {
  MatrixXd A(2, 2), B(2, 1), Q(2, 2), R = MatrixXd::Zero(1, 1);
  A << 2, -1, 1, 0;
  B << 1, 0;
  Q << 0, 0, 0, 1;
  const LqrResult r = DiscreteLqr(A, B, Q, R);
  ASSERT_TRUE(r.ok()) << r.message;
  // Closed form (DAREX 3): with R = 0 the control u = -(2 x1 - x2) zeroes x1 in one step, so
  // from x the cost is x2^2 + x1^2 and P = I.
  EXPECT_LE((r.P - MatrixXd::Identity(2, 2)).norm(), 1e-14) << r.P;
  // A negative definite R is still refused.
  EXPECT_EQ(DiscreteLqr(A, B, Q, -MatrixXd::Identity(1, 1)).status,
            LqrStatus::kRNotPositiveDefinite);
}

// A residual above the bar is a refusal that names it, never a success.
TEST(LqrTest, AResidualAboveTheBarIsRefused) {
  const std::vector<Case> cases = LoadCases("carex");
  const Case& c = cases[1];  // carex2: relative residual ~1e-16
  LqrOptions strict = AsRiccatiSolver();
  strict.max_relative_residual = 1e-30;
  const LqrResult r = Lqr(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), strict);
  EXPECT_EQ(r.status, LqrStatus::kInaccurate);
  EXPECT_NE(r.message.find("relative Riccati residual"), std::string::npos) << r.message;
  EXPECT_GT(r.relative_residual, 0.0);
  LqrOptions bad;
  bad.max_relative_residual = 0.0;
  EXPECT_THROW(Lqr(c.A.real(), c.B.real(), c.Q.real(), c.R.real(), bad), std::invalid_argument);
}

}  // namespace
}  // namespace armctl::control
