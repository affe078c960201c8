#include "armctl/control/lqr.hpp"

#include <fmt/format.h>

#include <cmath>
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

bool IsUnstable(const std::complex<double>& z, Time time) {
  const double margin = 1e-10;
  return time == Time::kContinuous ? z.real() >= -margin * std::max(1.0, std::abs(z))
                                   : std::abs(z) >= 1.0 - margin;
}

// The weights; nullopt when they are acceptable.
std::optional<LqrResult> CheckWeights(const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N) {
  if (!IsSymmetric(R)) return Refuse(LqrStatus::kRNotPositiveDefinite, "R is not symmetric");
  if (Eigen::LLT<MatrixXd>(R).info() != Eigen::Success || MinEigenvalue(R) <= 0.0) {
    return Refuse(
        LqrStatus::kRNotPositiveDefinite,
        fmt::format("R is not positive definite (smallest eigenvalue {:.3g})", MinEigenvalue(R)));
  }
  if (!IsSymmetric(Q)) return Refuse(LqrStatus::kQNotPositiveSemidefinite, "Q is not symmetric");
  if (const double q_min = MinEigenvalue(Q); q_min < -PsdTolerance(Q)) {
    return Refuse(
        LqrStatus::kQNotPositiveSemidefinite,
        fmt::format("Q is not positive semidefinite (smallest eigenvalue {:.3g})", q_min));
  }
  if (N.norm() > 0.0) {
    const auto n = Q.rows(), m = R.rows();
    MatrixXd W(n + m, n + m);
    W << Q, N, N.transpose(), R;
    if (const double w_min = MinEigenvalue(W); w_min < -PsdTolerance(W)) {
      return Refuse(LqrStatus::kQNotPositiveSemidefinite,
                    fmt::format("[Q N; N' R] is not positive semidefinite (smallest eigenvalue "
                                "{:.3g})",
                                w_min));
    }
  }
  return std::nullopt;
}

// Explains a failed solve: an unstable mode that B cannot reach (PBH) makes (A, B) not
// stabilisable; otherwise the given refusal stands. Run only on failure, so the success path
// pays nothing for it (the closed-loop check already guarantees a stabilising result).
LqrResult Diagnose(const MatrixXd& A, const MatrixXd& B, Time time, LqrResult refusal) {
  for (const linear::PbhEigenvalueTest& t : linear::PbhControllabilityTests(A, B)) {
    if (!t.passes && IsUnstable(t.eigenvalue, time)) {
      return Refuse(
          LqrStatus::kNotStabilizable,
          fmt::format("(A, B) is not stabilisable: the mode at {} is uncontrollable "
                      "(PBH sigma_min/||[A B]||_F = {:.2g})",
                      linear::FormatComplex(t.eigenvalue), t.relative_min_singular_value));
    }
  }
  return refusal;
}

// The extended pencil (H, J) of size 2n+m whose stable deflating subspace [U1; U2; U3] gives
// P = U2 U1^-1 (Arnold & Laub 1984):
//   continuous:  H = [A 0 B; -Q -A' -N; N' B' R],  J = [I 0 0; 0 I 0; 0 0 0]
//   discrete:    H = [A 0 B; -Q I -N; N' 0 R],     J = [I 0 0; 0 A' 0; 0 -B' 0]
void ExtendedPencil(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                    const MatrixXd& N, Time time, MatrixXd* H, MatrixXd* J) {
  const auto n = A.rows(), m = B.cols();
  H->setZero(2 * n + m, 2 * n + m);
  J->setZero(2 * n + m, 2 * n + m);
  H->block(0, 0, n, n) = A;
  H->block(0, 2 * n, n, m) = B;
  H->block(n, 0, n, n) = -Q;
  H->block(n, 2 * n, n, m) = -N;
  H->block(2 * n, 0, m, n) = N.transpose();
  H->block(2 * n, 2 * n, m, m) = R;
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

// The 2n x 2n matrices whose stable (right) deflating subspace is span [I; P]:
// the Hamiltonian H (J = I) when R is well conditioned in continuous time (Laub's Schur
// method, one real Schur form), else the extended pencil compressed by a QR of its input
// columns (Arnold & Laub): with [B; -N; R] = W0 T, the rows W1' leave a 2n x 2n pencil.
struct ReducedPencil {
  MatrixXd H;
  MatrixXd J;  // empty: the identity
};

ReducedPencil Reduce(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                     const MatrixXd& N, Time time) {
  const auto n = A.rows(), m = B.cols();
  if (time == Time::kContinuous) {
    const Eigen::SelfAdjointEigenSolver<MatrixXd> r_eig(R, Eigen::EigenvaluesOnly);
    if (r_eig.eigenvalues()(m - 1) <= 1e8 * r_eig.eigenvalues()(0)) {
      // H = [A - B R^-1 N', -B R^-1 B'; -(Q - N R^-1 N'), -(A - B R^-1 N')'].
      const Eigen::LLT<MatrixXd> llt(R);
      const MatrixXd RinvBt = llt.solve(B.transpose());
      const MatrixXd RinvNt = llt.solve(N.transpose());
      const MatrixXd F = A - B * RinvNt;
      ReducedPencil p;
      p.H.resize(2 * n, 2 * n);
      p.H << F, -B * RinvBt, -(Q - N * RinvNt), -F.transpose();
      return p;
    }
  }
  MatrixXd H, J;
  ExtendedPencil(A, B, Q, R, N, time, &H, &J);
  const Eigen::HouseholderQR<MatrixXd> qr(H.rightCols(m));
  const MatrixXd W = MatrixXd(qr.householderQ()).rightCols(2 * n);
  return {W.transpose() * H.leftCols(2 * n), W.transpose() * J.leftCols(2 * n)};
}

// Symplectic balancing: T = diag(E, E^-1), E = diag(2^e), applied as T H T^-1 (and to J),
// keeps the Hamiltonian structure; the balanced problem's solution is E^-1 P E^-1.
// Returns E.
Eigen::VectorXd Balance(ReducedPencil* p) {
  const auto n = p->H.rows() / 2;
  MatrixXd M = p->H.cwiseAbs();
  if (p->J.size() > 0) M += p->J.cwiseAbs();
  M.diagonal().setZero();
  const Eigen::VectorXd t = internal::BalancingScales(M).array().log2();
  Eigen::VectorXd E(n);
  for (Eigen::Index i = 0; i < n; ++i) E(i) = std::exp2(std::round(0.5 * (t(n + i) - t(i))));
  Eigen::VectorXd T(2 * n);
  T << E, E.cwiseInverse();
  const MatrixXd scale = T * T.cwiseInverse().transpose();  // T_i / T_j
  p->H = p->H.cwiseProduct(scale);
  if (p->J.size() > 0) p->J = p->J.cwiseProduct(scale);
  return E;
}

LqrResult Solve(const Eigen::Ref<const MatrixXd>& A_in, const Eigen::Ref<const MatrixXd>& B_in,
                const Eigen::Ref<const MatrixXd>& Q_in, const Eigen::Ref<const MatrixXd>& R_in,
                const LqrOptions& options, Time time) {
  CheckShapes(A_in, B_in, Q_in, R_in, options.N);
  const MatrixXd A = A_in, B = B_in;
  const MatrixXd Q = 0.5 * (Q_in + Q_in.transpose());
  const MatrixXd R = 0.5 * (R_in + R_in.transpose());
  const auto n = A.rows();
  const MatrixXd N = options.N.value_or(MatrixXd::Zero(n, B.cols()));
  if (auto refusal = CheckWeights(Q_in, R_in, N)) return *refusal;
  const auto fail = [&](std::string message) {
    return Diagnose(A, B, time, Refuse(LqrStatus::kNoStabilizingSolution, std::move(message)));
  };

  // The stable subspace, from an ordered (generalized) real Schur form.
  ReducedPencil pencil = Reduce(A, B, Q, R, N, time);
  const Eigen::VectorXd E = options.balance ? Balance(&pencil) : Eigen::VectorXd::Ones(n);
  const EigenvalueRegion region = time == Time::kContinuous ? EigenvalueRegion::kOpenLeftHalfPlane
                                                            : EigenvalueRegion::kOpenUnitDisk;
  const internal::OrderedQzResult schur =
      pencil.J.size() == 0 ? internal::OrderedSchur(std::move(pencil.H), region)
                           : internal::OrderedQz(std::move(pencil.H), std::move(pencil.J), region);
  if (schur.info != 0) {
    return fail(fmt::format("ordered Schur/QZ failed (LAPACK info {})", schur.info));
  }
  if (schur.selected != n) {
    return fail(fmt::format(
        "the Hamiltonian has {} stable eigenvalues instead of {}: eigenvalues on the stability "
        "boundary ((Q, A) not detectable there)",
        schur.selected, n));
  }

  // P = U2 U1^-1 from the stable subspace, then undo the balancing and symmetrise.
  const MatrixXd U1 = schur.Z.topLeftCorner(n, n);
  const MatrixXd U2 = schur.Z.block(n, 0, n, n);
  const Eigen::PartialPivLU<MatrixXd> lu(U1.transpose());
  if (!(lu.rcond() > kEps)) {
    return fail(fmt::format("the stable subspace is not a graph (rcond(U1) = {:.2g})", lu.rcond()));
  }
  MatrixXd P = lu.solve(U2.transpose()).transpose();
  P = E.asDiagonal() * P * E.asDiagonal();
  P = (0.5 * (P + P.transpose())).eval();  // eval: the transpose would alias

  LqrResult r;
  MatrixXd residual;
  double scale = 0.0;
  if (time == Time::kContinuous) {
    // K = R^-1 (B'P + N'); residual A'P + PA - (PB + N) K + Q.
    const MatrixXd BPN = B.transpose() * P + N.transpose();
    r.K = R.llt().solve(BPN);
    const MatrixXd AtP = A.transpose() * P;
    const MatrixXd quad = BPN.transpose() * r.K;
    residual = AtP + AtP.transpose() - quad + Q;
    scale = 2.0 * AtP.norm() + quad.norm() + Q.norm();
  } else {
    // K = (R + B'PB)^-1 (B'PA + N'); residual A'PA - P - (A'PB + N) K + Q.
    const MatrixXd S = R + B.transpose() * P * B;
    const Eigen::LLT<MatrixXd> s_llt(0.5 * (S + S.transpose()));
    if (s_llt.info() != Eigen::Success) {
      return Refuse(LqrStatus::kRNotPositiveDefinite, "R + B'PB is not positive definite");
    }
    const MatrixXd BPAN = B.transpose() * P * A + N.transpose();
    r.K = s_llt.solve(BPAN);
    const MatrixXd AtPA = A.transpose() * P * A;
    const MatrixXd quad = BPAN.transpose() * r.K;
    residual = AtPA - P - quad + Q;
    scale = AtPA.norm() + P.norm() + quad.norm() + Q.norm();
  }
  if (!r.K.allFinite() || !P.allFinite()) return fail("the solution has non-finite entries");
  r.P = std::move(P);
  r.relative_residual = scale > 0.0 ? residual.norm() / scale : residual.norm();

  // The guarantee: a result is returned only when it stabilises.
  r.closed_loop_poles = (A - B * r.K).eigenvalues();
  for (Eigen::Index i = 0; i < r.closed_loop_poles.size(); ++i) {
    if (IsUnstable(r.closed_loop_poles(i), time)) {
      return fail(fmt::format("the computed gain leaves the closed-loop pole {} unstable",
                              linear::FormatComplex(r.closed_loop_poles(i))));
    }
  }
  r.status = LqrStatus::kSuccess;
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

}  // namespace armctl::control
