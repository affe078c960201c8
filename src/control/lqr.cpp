#include "armctl/control/lqr.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/analysis.hpp"
#include "ordered_qz.hpp"

namespace armctl::control {

namespace {

using Eigen::MatrixXd;
using internal::EigenvalueRegion;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Solutions whose relative residual is above 10 n eps get Newton steps: the Schur method's own
// is about that on well-conditioned problems (the thesis designs never pay for the steps).
double RefineAbove(Eigen::Index n) { return 10.0 * static_cast<double>(n) * kEps; }

enum class Time { kContinuous, kDiscrete };

void RequireFinite(const Eigen::Ref<const MatrixXd>& M, const char* name) {
  if (!M.allFinite()) throw std::invalid_argument(fmt::format("{} has non-finite entries", name));
}

void CheckShapes(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                 const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
                 const std::optional<MatrixXd>& N) {
  const auto n = A.rows();
  const auto m = B.cols();
  if (n == 0 || A.cols() != n) {
    throw std::invalid_argument(fmt::format("A must be square (got {}x{})", A.rows(), A.cols()));
  }
  if (B.rows() != n || m == 0) {
    throw std::invalid_argument(fmt::format("B must be {}xm (got {}x{})", n, B.rows(), B.cols()));
  }
  if (Q.rows() != n || Q.cols() != n) {
    throw std::invalid_argument(
        fmt::format("Q must be {}x{} (got {}x{})", n, n, Q.rows(), Q.cols()));
  }
  if (R.rows() != m || R.cols() != m) {
    throw std::invalid_argument(
        fmt::format("R must be {}x{} (got {}x{})", m, m, R.rows(), R.cols()));
  }
  if (N && (N->rows() != n || N->cols() != m)) {
    throw std::invalid_argument(
        fmt::format("N must be {}x{} (got {}x{})", n, m, N->rows(), N->cols()));
  }
  RequireFinite(A, "A");
  RequireFinite(B, "B");
  RequireFinite(Q, "Q");
  RequireFinite(R, "R");
  if (N) RequireFinite(*N, "N");
}

bool IsSymmetric(const MatrixXd& M) {
  return (M - M.transpose()).norm() <= 1e-12 * std::max(1.0, M.norm());
}

// Smallest eigenvalue of a symmetric matrix, and the tolerance below which it counts as
// negative.
double MinEigenvalue(const MatrixXd& S) {
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
}

double PsdTolerance(const MatrixXd& S) {
  return 100.0 * static_cast<double>(S.rows()) * kEps * S.cwiseAbs().maxCoeff();
}

LqrResult Refuse(LqrStatus status, std::string message) {
  LqrResult r;
  r.status = status;
  r.message = std::move(message);
  return r;
}

// Where a closed-loop pole lies against the acceptance margin (see the header).
enum class PoleRegion { kStable, kMarginal, kUnstable };

// The pole's distance to the stability boundary: -Re(z) in continuous time, 1 - |z| in
// discrete time (positive inside), and the margin it must clear.
struct BoundaryDistance {
  double distance;
  double margin;
};

BoundaryDistance DistanceToBoundary(const std::complex<double>& z, Time time) {
  return time == Time::kContinuous
             ? BoundaryDistance{-z.real(), kStabilityMargin * std::max(1.0, std::abs(z))}
             : BoundaryDistance{1.0 - std::abs(z), kStabilityMargin};
}

PoleRegion Classify(const std::complex<double>& z, Time time) {
  const BoundaryDistance d = DistanceToBoundary(z, time);
  if (d.distance > d.margin) return PoleRegion::kStable;
  return d.distance > -d.margin ? PoleRegion::kMarginal : PoleRegion::kUnstable;
}

double SmallestEigenvalue(const MatrixXd& S) { return MinEigenvalue(0.5 * (S + S.transpose())); }

// Whether the symmetric S has no eigenvalue below -PsdTolerance(S): a Cholesky factorisation of
// S + tol I first (O(n^3 / 3), enough for every acceptable matrix), the eigenvalues only when it
// fails. `smallest` is set to the smallest eigenvalue when S is refused.
bool IsPositiveSemidefinite(const MatrixXd& S, double* smallest) {
  const double tol = PsdTolerance(S);
  MatrixXd shifted = 0.5 * (S + S.transpose());
  shifted.diagonal().array() += tol;
  if (Eigen::LLT<MatrixXd>(shifted).info() == Eigen::Success) return true;
  *smallest = SmallestEigenvalue(S);
  return *smallest >= -tol;
}

// The weights; nullopt when they are acceptable. R must be positive definite in continuous time
// and positive semidefinite in discrete time (R + B'PB is checked once P is known).
std::optional<LqrResult> CheckWeights(const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N,
                                      Time time, bool allow_indefinite) {
  if (!IsSymmetric(R)) return Refuse(LqrStatus::kRNotPositiveDefinite, "R is not symmetric");
  if (time == Time::kContinuous && Eigen::LLT<MatrixXd>(R).info() != Eigen::Success) {
    return Refuse(LqrStatus::kRNotPositiveDefinite,
                  fmt::format("R is not positive definite (smallest eigenvalue {:.3g})",
                              SmallestEigenvalue(R)));
  }
  double smallest = 0.0;
  if (time == Time::kDiscrete && !IsPositiveSemidefinite(R, &smallest)) {
    return Refuse(
        LqrStatus::kRNotPositiveDefinite,
        fmt::format("R is not positive semidefinite (smallest eigenvalue {:.3g})", smallest));
  }
  if (!IsSymmetric(Q)) return Refuse(LqrStatus::kQNotPositiveSemidefinite, "Q is not symmetric");
  if (allow_indefinite) return std::nullopt;
  if (!IsPositiveSemidefinite(Q, &smallest)) {
    return Refuse(
        LqrStatus::kQNotPositiveSemidefinite,
        fmt::format("Q is not positive semidefinite (smallest eigenvalue {:.3g})", smallest));
  }
  if (N.norm() > 0.0) {
    const auto n = Q.rows(), m = R.rows();
    MatrixXd W(n + m, n + m);
    W << Q, N, N.transpose(), R;
    if (!IsPositiveSemidefinite(W, &smallest)) {
      return Refuse(LqrStatus::kQNotPositiveSemidefinite,
                    fmt::format("[Q N; N' R] is not positive semidefinite (smallest eigenvalue "
                                "{:.3g})",
                                smallest));
    }
  }
  return std::nullopt;
}

// Explains a failed solve: a mode that is not strictly stable and that B cannot reach (PBH)
// makes (A, B) not stabilisable; otherwise the given refusal stands. Run only on failure, so
// the success path pays nothing for it (the closed-loop check already guarantees a stabilising
// result), and only at the modes that are not stable (a PBH test is an SVD of n x (n + m)).
LqrResult Diagnose(const MatrixXd& A, const MatrixXd& B, Time time, LqrResult refusal) {
  const Eigen::VectorXcd eig = A.eigenvalues();
  for (Eigen::Index i = 0; i < eig.size(); ++i) {
    if (Classify(eig(i), time) == PoleRegion::kStable) continue;
    if (const linear::PbhEigenvalueTest t = linear::PbhTestAt(A, B, eig(i)); !t.passes) {
      LqrResult r =
          Refuse(LqrStatus::kNotStabilizable,
                 fmt::format("(A, B) is not stabilisable: the mode at {} is uncontrollable "
                             "(PBH sigma_min/||[A B]||_F = {:.2g})",
                             linear::FormatComplex(t.eigenvalue), t.relative_min_singular_value));
      r.relative_residual = refusal.relative_residual;
      return r;
    }
  }
  return refusal;
}

// The weights as the solver sees them: Q, R, N divided by s = 2^k ~ sqrt(||Q||_F ||R||_F), so
// that their sizes straddle 1. The scaled equation's solution is P / s and the gain is the same,
// so weights multiplied by any power of 2 give the same bits, and by any factor the same gain to
// rounding (Q = R = 1e6 I is DAREX 13). Balancing ||Q|| against ||B R^-1 B'|| instead (Gudmundsson,
// Kenney & Laub 1992) moved DAREX 14's B = 1e-8 e1 into the weights and lost 7 digits there.
struct Weights {
  MatrixXd Q, R, N;
  double s = 1.0;
};

Weights ScaleWeights(const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N, bool enabled) {
  const double q = Q.stableNorm(), r = R.stableNorm();
  double s = 1.0;
  // log2 of each (q * r could overflow or underflow).
  if (enabled && q > 0.0 && r > 0.0) {
    s = std::exp2(std::round(0.5 * (std::log2(q) + std::log2(r))));
  }
  return {Q / s, R / s, N / s, s};
}

// The extended pencil (H, J) of size 2n+m whose stable deflating subspace [U1; U2; U3] gives
// P = U2 U1^-1 (Arnold & Laub 1984):
//   continuous:  H = [A 0 B; -Q -A' -N; N' B' R],  J = [I 0 0; 0 I 0; 0 0 0]
//   discrete:    H = [A 0 B; -Q I -N; N' 0 R],     J = [I 0 0; 0 A' 0; 0 -B' 0]
void ExtendedPencil(const MatrixXd& A, const MatrixXd& B, const Weights& w, Time time, MatrixXd* H,
                    MatrixXd* J) {
  const auto n = A.rows(), m = B.cols();
  H->setZero(2 * n + m, 2 * n + m);
  J->setZero(2 * n + m, 2 * n + m);
  H->block(0, 0, n, n) = A;
  H->block(0, 2 * n, n, m) = B;
  H->block(n, 0, n, n) = -w.Q;
  H->block(n, 2 * n, n, m) = -w.N;
  H->block(2 * n, 0, m, n) = w.N.transpose();
  H->block(2 * n, 2 * n, m, m) = w.R;
  J->block(0, 0, n, n).setIdentity();
  if (time == Time::kContinuous) {
    H->block(n, n, n, n) = -A.transpose();
    H->block(2 * n, n, m, n) = B.transpose();
    J->block(n, n, n, n).setIdentity();
  } else {
    H->block(n, n, n, n).setIdentity();
    J->block(n, n, n, n) = A.transpose();
    J->block(2 * n, n, m, n) = -B.transpose();
  }
}

// The 2n x 2n matrices whose stable (right) deflating subspace is span [I; E^-1 P E^-1]:
// the Hamiltonian H (J = I) when R is well conditioned in continuous time (Laub's Schur
// method, one real Schur form), else the extended pencil compressed by a QR of its input
// columns (Arnold & Laub): with [B; -N; R] = W0 T, the rows W1' leave a 2n x 2n pencil.
// E is the balancing's diagonal (ones when balancing is off).
struct ReducedPencil {
  MatrixXd H;
  MatrixXd J;  // empty: the identity
  Eigen::VectorXd E;
};

// Symplectic balancing (Benner 1997): of the diagonal similarity D that LAPACK's dgebal finds
// for |H| + |J| (diagonal removed), keep T = diag(E, E^-1, D3) with E = 2^round((log2 D2 -
// log2 D1) / 2), which keeps the pencil's structure, and apply T H T^-1 (and to J). The first
// 2n entries (and any input block D3) are powers of 2, so the scaling is exact. Returns E.
Eigen::VectorXd Balance(Eigen::Index n, MatrixXd* H, MatrixXd* J) {
  MatrixXd M = H->cwiseAbs();
  if (J->size() > 0) M += J->cwiseAbs();
  M.diagonal().setZero();
  const Eigen::VectorXd d = internal::BalancingScales(M);
  Eigen::VectorXd E(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    E(i) = std::exp2(std::round(0.5 * (std::log2(d(n + i)) - std::log2(d(i)))));
  }
  Eigen::VectorXd T(H->rows());
  T << E, E.cwiseInverse(), d.tail(H->rows() - 2 * n).cwiseInverse();
  const MatrixXd scale = T * T.cwiseInverse().transpose();  // T_i / T_j
  *H = H->cwiseProduct(scale);
  if (J->size() > 0) *J = J->cwiseProduct(scale);
  return E;
}

bool RIsWellConditioned(const MatrixXd& R) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> r_eig(R, Eigen::EigenvaluesOnly);
  return r_eig.eigenvalues()(0) > 0.0 &&
         r_eig.eigenvalues()(R.rows() - 1) <= 1e8 * r_eig.eigenvalues()(0);
}

ReducedPencil Reduce(const MatrixXd& A, const MatrixXd& B, const Weights& w, Time time,
                     bool hamiltonian, bool balance) {
  const auto n = A.rows(), m = B.cols();
  ReducedPencil p;
  if (hamiltonian) {
    // H = [A - B R^-1 N', -B R^-1 B'; -(Q - N R^-1 N'), -(A - B R^-1 N')'].
    const Eigen::LLT<MatrixXd> llt(w.R);
    const MatrixXd RinvBt = llt.solve(B.transpose());
    const MatrixXd RinvNt = llt.solve(w.N.transpose());
    const MatrixXd F = A - B * RinvNt;
    p.H.resize(2 * n, 2 * n);
    p.H << F, -B * RinvBt, -(w.Q - w.N * RinvNt), -F.transpose();
    p.E = balance ? Balance(n, &p.H, &p.J) : Eigen::VectorXd::Ones(n);
    return p;
  }
  // The extended pencil, balanced whole (its input rows and columns too), then compressed.
  MatrixXd H, J;
  ExtendedPencil(A, B, w, time, &H, &J);
  p.E = balance ? Balance(n, &H, &J) : Eigen::VectorXd::Ones(n);
  // [B; -N; R] = W T with W = [W0 W1] orthogonal; W1' [H J] (the last 2n rows of W' [H J],
  // applied as m Householder reflections, not formed) is the 2n x 2n pencil.
  const Eigen::HouseholderQR<MatrixXd> qr(H.rightCols(m));
  MatrixXd HJ(2 * n + m, 4 * n);
  HJ << H.leftCols(2 * n), J.leftCols(2 * n);
  HJ.applyOnTheLeft(qr.householderQ().adjoint());
  p.H = HJ.bottomLeftCorner(2 * n, 2 * n);
  p.J = HJ.bottomRightCorner(2 * n, 2 * n);
  return p;
}

// eig(A - BK): Eigen's EigenSolver on small matrices (the thesis's 4 x 4: a LAPACK call's
// workspace queries cost more than the solve), LAPACK from 32 states (several times faster).
// NaN entries when the eigenvalue iteration fails (CheckSolution refuses them).
Eigen::VectorXcd ClosedLoopPoles(const MatrixXd& Ac) {
  if (Ac.rows() >= 32) return internal::Eigenvalues(Ac);
  const Eigen::EigenSolver<MatrixXd> eig(Ac, false);
  if (eig.info() != Eigen::Success) {
    return Eigen::VectorXcd::Constant(Ac.rows(), std::numeric_limits<double>::quiet_NaN());
  }
  return eig.eigenvalues();
}

// The gain of a solution P and the Riccati residual's relative size.
struct GainAndResidual {
  MatrixXd K;
  double relative_residual = 0.0;
  bool gain_defined = true;  // false: R + B'PB is not positive definite (discrete)
};

GainAndResidual GainOf(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                       const MatrixXd& N, const MatrixXd& P, Time time) {
  GainAndResidual g;
  MatrixXd residual;
  double scale = 0.0;
  if (time == Time::kContinuous) {
    // K = R^-1 (B'P + N'); residual A'P + PA - (PB + N) K + Q.
    const MatrixXd BPN = B.transpose() * P + N.transpose();
    g.K = R.llt().solve(BPN);
    const MatrixXd AtP = A.transpose() * P;
    const MatrixXd quad = BPN.transpose() * g.K;
    residual = AtP + AtP.transpose() - quad + Q;
    scale = 2.0 * AtP.norm() + quad.norm() + Q.norm();
  } else {
    // K = (R + B'PB)^-1 (B'PA + N'); residual A'PA - P - (A'PB + N) K + Q.
    const MatrixXd S = R + B.transpose() * P * B;
    const Eigen::LLT<MatrixXd> s_llt(0.5 * (S + S.transpose()));
    if (s_llt.info() != Eigen::Success) {
      g.gain_defined = false;
      return g;
    }
    const MatrixXd BPAN = B.transpose() * P * A + N.transpose();
    g.K = s_llt.solve(BPAN);
    const MatrixXd AtPA = A.transpose() * P * A;
    const MatrixXd quad = BPAN.transpose() * g.K;
    residual = AtPA - P - quad + Q;
    scale = AtPA.norm() + P.norm() + quad.norm() + Q.norm();
  }
  g.relative_residual = scale > 0.0 ? residual.norm() / scale : residual.norm();
  return g;
}

// Newton steps from a computed solution (defect correction, as Benner recommends after a Schur
// method): with the closed loop Ac = A - BK and the residual E(P), the correction D solves
//   continuous  Ac'D + D Ac = -E            (Kleinman)
//   discrete    Ac'D Ac - D = -E            (Hewer), as the Lyapunov equation
//               F'D + D F = -(I - F)' E (I - F) / 2 of the Cayley transform
//               F = (Ac - I)(Ac + I)^-1 (Ac Schur stable: Ac + I invertible).
// A step is kept only while it lowers the relative residual; at most `steps` of them.
void Refine(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
            const MatrixXd& N, Time time, int steps, MatrixXd* P, GainAndResidual* g) {
  const auto n = A.rows();
  const MatrixXd I = MatrixXd::Identity(n, n);
  for (int step = 0; step < steps; ++step) {
    const MatrixXd Ac = A - B * g->K;
    MatrixXd E =
        time == Time::kContinuous
            ? MatrixXd(A.transpose() * *P + *P * A - (*P * B + N) * g->K + Q)
            : MatrixXd(A.transpose() * *P * A - *P - (A.transpose() * *P * B + N) * g->K + Q);
    E = (0.5 * (E + E.transpose())).eval();
    MatrixXd D;
    bool solved = false;
    if (time == Time::kContinuous) {
      solved = internal::SolveLyapunov(Ac, -E, &D);
    } else {
      const Eigen::PartialPivLU<MatrixXd> lu((Ac + I).transpose());
      const MatrixXd F = lu.solve((Ac - I).transpose()).transpose();
      solved =
          F.allFinite() && internal::SolveLyapunov(F, -0.5 * (I - F).transpose() * E * (I - F), &D);
    }
    if (!solved) return;
    MatrixXd next = *P + 0.5 * (D + D.transpose());
    GainAndResidual h = GainOf(A, B, Q, R, N, next, time);
    if (!h.gain_defined || !h.K.allFinite() || !(h.relative_residual < g->relative_residual)) {
      return;
    }
    *P = std::move(next);
    *g = std::move(h);
  }
}

// Poles nearer the boundary than this (relative to max(1, |z|)) have their error bound as an
// eigenvalue of the solved pencil computed before they count as stable (the header's check).
constexpr double kNearBoundary = 1e-6;

// The acceptance check of the header on a computed gain: the residual bar, then every
// closed-loop pole strictly inside the stability region by its margin. `pencil` gives the
// balanced pencil that was solved (built again only when a pole is near the boundary).
// nullopt: it passes.
std::optional<LqrResult> CheckSolution(const LqrResult& r, Time time, double max_residual,
                                       const std::function<ReducedPencil()>& pencil) {
  if (!(r.relative_residual <= max_residual)) {
    const std::string residual =
        std::isfinite(r.relative_residual)
            ? fmt::format("relative Riccati residual {:.2g} is above the bar {:.2g}",
                          r.relative_residual, max_residual)
            : std::string("Riccati residual is not a finite number (the solution overflowed)");
    return Refuse(LqrStatus::kInaccurate,
                  fmt::format("the solution's {}: the equation is too ill conditioned for this "
                              "solver",
                              residual));
  }
  std::optional<internal::EigenvalueBounds> bounds;
  for (Eigen::Index i = 0; i < r.closed_loop_poles.size(); ++i) {
    const std::complex<double> z = r.closed_loop_poles(i);
    const BoundaryDistance d = DistanceToBoundary(z, time);
    const char* boundary = time == Time::kContinuous ? "imaginary axis" : "unit circle";
    if (!std::isfinite(d.distance)) {
      return Refuse(LqrStatus::kNoStabilizingSolution,
                    "the closed-loop eigenvalues could not be computed (non-finite)");
    }
    if (!(d.distance > -d.margin)) {
      return Refuse(LqrStatus::kNoStabilizingSolution,
                    fmt::format("the computed gain leaves the closed-loop pole {} unstable "
                                "({:.2g} outside the {})",
                                linear::FormatComplex(z), -d.distance, boundary));
    }
    if (d.distance > kNearBoundary * std::max(1.0, std::abs(z))) continue;
    // Near the boundary: the margin grows to the pole's own error bound.
    if (!bounds) {
      const ReducedPencil p = pencil();
      bounds = internal::PencilEigenvalueBounds(p.H, p.J);
    }
    double margin = d.margin, bound = std::numeric_limits<double>::infinity();
    for (Eigen::Index k = 0; k < bounds->eigenvalues.size(); ++k) {
      if (std::abs(bounds->eigenvalues(k) - z) < std::abs(z) * kNearBoundary + kNearBoundary) {
        bound = std::min(bound, bounds->error_bounds(k));
      }
    }
    margin = std::max(margin, bound);
    if (!(d.distance > margin)) {
      return Refuse(LqrStatus::kMarginal,
                    fmt::format("the closed loop is marginal: pole {} lies {:.2g} from the {} "
                                "(inside by less than the margin {:.2g})",
                                linear::FormatComplex(z), std::abs(d.distance), boundary, margin));
    }
  }
  return std::nullopt;
}

LqrResult Solve(const Eigen::Ref<const MatrixXd>& A_in, const Eigen::Ref<const MatrixXd>& B_in,
                const Eigen::Ref<const MatrixXd>& Q_in, const Eigen::Ref<const MatrixXd>& R_in,
                const LqrOptions& options, Time time) {
  CheckShapes(A_in, B_in, Q_in, R_in, options.N);
  if (!(options.max_relative_residual > 0.0)) {
    throw std::invalid_argument(fmt::format("max_relative_residual must be positive (got {})",
                                            options.max_relative_residual));
  }
  const MatrixXd A = A_in, B = B_in;
  const MatrixXd Q = 0.5 * (Q_in + Q_in.transpose());
  const MatrixXd R = 0.5 * (R_in + R_in.transpose());
  const auto n = A.rows();
  const MatrixXd N = options.N.value_or(MatrixXd::Zero(n, B.cols()));
  if (auto refusal = CheckWeights(Q_in, R_in, N, time, options.allow_indefinite_weights)) {
    return *refusal;
  }
  const auto fail = [&](std::string message) {
    return Diagnose(A, B, time, Refuse(LqrStatus::kNoStabilizingSolution, std::move(message)));
  };

  // The stable subspace of the scaled, balanced pencil, from an ordered (generalized) real
  // Schur form.
  // When LAPACK cannot order the balanced pencil (dgges's info n + 2 or n + 3: roundoff moved an
  // eigenvalue across the boundary while reordering, which was seen once in many runs on an
  // ill-conditioned discrete design), the unscaled, unbalanced pencil is ordered instead; the
  // residual and stability checks below accept or refuse whichever was used.
  const bool hamiltonian = time == Time::kContinuous && RIsWellConditioned(R);
  const EigenvalueRegion region = time == Time::kContinuous ? EigenvalueRegion::kOpenLeftHalfPlane
                                                            : EigenvalueRegion::kOpenUnitDisk;
  const auto order = [&region](ReducedPencil* p) {
    return p->J.size() == 0 ? internal::OrderedSchur(std::move(p->H), region)
                            : internal::OrderedQz(std::move(p->H), std::move(p->J), region);
  };
  bool balance = options.balance;
  Weights w = ScaleWeights(Q, R, N, balance);
  ReducedPencil pencil = Reduce(A, B, w, time, hamiltonian, balance);
  internal::OrderedQzResult schur = order(&pencil);
  if (schur.info != 0 && balance) {
    balance = false;
    w = ScaleWeights(Q, R, N, balance);
    pencil = Reduce(A, B, w, time, hamiltonian, balance);
    schur = order(&pencil);
  }
  if (schur.info != 0) {
    return fail(fmt::format("ordered Schur/QZ failed (LAPACK info {})", schur.info));
  }
  if (schur.selected != n) {
    return fail(fmt::format(
        "the Hamiltonian has {} stable eigenvalues instead of {}: eigenvalues on the stability "
        "boundary ((Q, A) not detectable there)",
        schur.selected, n));
  }

  // P = U2 U1^-1 from the stable subspace, then undo the balancing and the weights' scale.
  const MatrixXd U1 = schur.Z.topLeftCorner(n, n);
  const MatrixXd U2 = schur.Z.block(n, 0, n, n);
  const Eigen::PartialPivLU<MatrixXd> lu(U1.transpose());
  if (!(lu.rcond() > kEps)) {
    return fail(fmt::format("the stable subspace is not a graph (rcond(U1) = {:.2g})", lu.rcond()));
  }
  MatrixXd P = lu.solve(U2.transpose()).transpose();
  P = (w.s * pencil.E).asDiagonal() * P * pencil.E.asDiagonal();
  P = (0.5 * (P + P.transpose())).eval();  // eval: the transpose would alias
  if (!P.allFinite()) return fail("the solution has non-finite entries");

  // The gain, the residual and the closed loop, then the acceptance check.
  GainAndResidual g = GainOf(A, B, Q, R, N, P, time);
  if (!g.gain_defined) {
    // With R positive definite and P >= 0, R + B'PB is too: then P is not the solution (a failed
    // solve), not a property of the weights.
    if (Eigen::LLT<Eigen::MatrixXd>(R).info() == Eigen::Success) {
      return fail("R + B'PB is not positive definite: the computed P is not the Riccati solution");
    }
    return Diagnose(A, B, time,
                    Refuse(LqrStatus::kRNotPositiveDefinite, "R + B'PB is not positive definite"));
  }
  if (!g.K.allFinite()) return fail("the gain has non-finite entries");
  if (g.relative_residual > RefineAbove(n)) Refine(A, B, Q, R, N, time, 3, &P, &g);
  LqrResult r;
  r.K = std::move(g.K);
  r.P = std::move(P);
  r.relative_residual = g.relative_residual;
  r.closed_loop_poles = ClosedLoopPoles(A - B * r.K);
  const auto solved_pencil = [&] { return Reduce(A, B, w, time, hamiltonian, balance); };
  if (auto refusal = CheckSolution(r, time, options.max_relative_residual, solved_pencil)) {
    refusal->relative_residual = r.relative_residual;
    return Diagnose(A, B, time, *refusal);
  }
  r.status = LqrStatus::kSuccess;
  return r;
}

// M = Mr + i Mi as the real [Mr -Mi; Mi Mr], which acts on [Re x; Im x] as M acts on x.
MatrixXd Realify(const Eigen::Ref<const Eigen::MatrixXcd>& M) {
  MatrixXd out(2 * M.rows(), 2 * M.cols());
  out << M.real(), -M.imag(), M.imag(), M.real();
  return out;
}

// The complex matrix of a structured real one (its left column of blocks).
Eigen::MatrixXcd Complexify(const MatrixXd& M) {
  const auto r = M.rows() / 2, c = M.cols() / 2;
  Eigen::MatrixXcd out(r, c);
  out.real() = M.topLeftCorner(r, c);
  out.imag() = M.bottomLeftCorner(r, c);
  return out;
}

ComplexLqrResult SolveComplex(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                              const Eigen::Ref<const Eigen::MatrixXcd>& B,
                              const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                              const Eigen::Ref<const Eigen::MatrixXcd>& R,
                              const LqrOptions& options, Time time) {
  LqrOptions real_options = options;
  if (options.N) real_options.N = Realify(options.N->cast<std::complex<double>>());
  const LqrResult real = Solve(Realify(A), Realify(B), Realify(Q), Realify(R), real_options, time);
  ComplexLqrResult r;
  r.status = real.status;
  r.message = real.message;
  r.relative_residual = real.relative_residual;
  if (!real.ok()) return r;
  r.K = Complexify(real.K);
  r.P = Complexify(real.P);
  r.P = (0.5 * (r.P + r.P.adjoint())).eval();
  r.closed_loop_poles =
      Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(A - B * r.K, false).eigenvalues();
  return r;
}

}  // namespace

const char* ToString(LqrStatus status) {
  switch (status) {
    case LqrStatus::kSuccess:
      return "success";
    case LqrStatus::kRNotPositiveDefinite:
      return "R not positive definite";
    case LqrStatus::kQNotPositiveSemidefinite:
      return "Q not positive semidefinite";
    case LqrStatus::kNotStabilizable:
      return "not stabilisable";
    case LqrStatus::kNoStabilizingSolution:
      return "no stabilising solution";
    case LqrStatus::kMarginal:
      return "marginally stable";
    case LqrStatus::kInaccurate:
      return "inaccurate solution";
  }
  return "?";
}

LqrResult Lqr(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
              const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
              const LqrOptions& options) {
  return Solve(A, B, Q, R, options, Time::kContinuous);
}

LqrResult DiscreteLqr(const Eigen::Ref<const MatrixXd>& A, const Eigen::Ref<const MatrixXd>& B,
                      const Eigen::Ref<const MatrixXd>& Q, const Eigen::Ref<const MatrixXd>& R,
                      const LqrOptions& options) {
  return Solve(A, B, Q, R, options, Time::kDiscrete);
}

ComplexLqrResult ComplexLqr(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                            const Eigen::Ref<const Eigen::MatrixXcd>& B,
                            const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                            const Eigen::Ref<const Eigen::MatrixXcd>& R,
                            const LqrOptions& options) {
  return SolveComplex(A, B, Q, R, options, Time::kContinuous);
}

ComplexLqrResult ComplexDiscreteLqr(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& B,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& R,
                                    const LqrOptions& options) {
  return SolveComplex(A, B, Q, R, options, Time::kDiscrete);
}

}  // namespace armctl::control
