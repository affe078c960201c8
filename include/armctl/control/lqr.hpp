#pragma once

// Linear-quadratic regulators (thesis section 3.3): the continuous and discrete algebraic
// Riccati equations, solved through the stable deflating subspace of the Hamiltonian matrix
// (continuous time, R well conditioned: Laub's Schur method) or of the extended
// Hamiltonian/symplectic pencil (Arnold & Laub 1984), which tolerates a singular or
// ill-conditioned R and a cross term N. Before the ordered Schur/QZ (LAPACK dgees/dgges): the
// weights are divided by a power of 2 near sqrt(||Q|| ||R||) (the solution scales with them,
// the gain does not), and the pencil is balanced by a diagonal similarity that keeps its
// structure, before its input columns are compressed by Householder reflections. Newton steps
// follow when the residual is above 10 n eps. docs/numerical-core.md has the benchmarks.
//
// The check every result passes (documented once here, enforced in lqr.cpp):
//   - relative residual ||Riccati(P)||_F / (sum of the Frobenius norms of its terms)
//     <= LqrOptions::max_relative_residual (default 1e-10), else kInaccurate naming it;
//   - every closed-loop pole z of A - B K strictly stable, by a margin:
//       continuous  -Re(z) > margin,   discrete  1 - |z| > margin,
//     margin = max(kStabilityMargin * max(1, |z|) (continuous) or kStabilityMargin (discrete),
//                  the first-order error bound of z as an eigenvalue of the balanced pencil
//                  that was solved: eps (||H|| + |z| ||J||) ||x|| ||y|| / |y^H J x|),
//     the bound computed only for poles within 1e-6 of the boundary. Else kMarginal (the
//     distance and the margin said) or kNoStabilizingSolution (a pole outside).
//     Why the bound: when the equation has no stabilising solution, the pencil has an
//     eigenvalue of even multiplicity on the boundary, which rounding splits into a "stable"
//     and an "unstable" one about sqrt(eps) apart: CAREX 11's computed closed loop has poles
//     -1.4e-8 +- 1j (the exact ones are on the axis), inside their own error bound 1.6e-7. DAREX
//     14's pole 1 - 2.2e-8 is as close, but outside its bound: a genuinely stable pole.
//     kStabilityMargin = 1e-10 alone refuses CAREX 14 (poles -5e-13 +- 1j).
// `status == kSuccess` means both passed.

#include <Eigen/Core>
#include <optional>
#include <string>

namespace armctl::control {

/// Why a Riccati solve did not give a design.
enum class LqrStatus {
  kSuccess,
  kRNotPositiveDefinite,      ///< R not symmetric positive definite (or, R singular, R + B'PB)
  kQNotPositiveSemidefinite,  ///< Q (or [Q N; N' R]) not symmetric positive semidefinite
  kNotStabilizable,           ///< an unstable mode of A is uncontrollable from B
  kNoStabilizingSolution,     ///< the pencil has eigenvalues on the stability boundary, or the
                              ///< stable subspace is not a graph (e.g. (Q, A) not detectable)
  kMarginal,                  ///< a closed-loop pole lies within its margin (kStabilityMargin or
                              ///< its own eigenvalue error bound, see above) of the
                              ///< stability boundary: not asymptotically stable to working accuracy
  kInaccurate,                ///< the relative residual is above max_relative_residual
};

/// The closed-loop poles' required distance from the stability boundary (see the file comment).
inline constexpr double kStabilityMargin = 1e-10;

const char* ToString(LqrStatus status);

struct LqrOptions {
  /// Cross weight N (n x m): cost x'Qx + 2 x'N u + u'R u, as MATLAB's lqr(A, B, Q, R, N).
  std::optional<Eigen::MatrixXd> N;
  /// Symplectic diagonal balancing of the pencil (and the weights' scaling) before the QZ.
  bool balance = true;
  /// Solve the Riccati equation with Q (or [Q N; N' R]) indefinite, as a Riccati solver (SciPy's
  /// solve_*_are) does; an LQR design refuses them (kQNotPositiveSemidefinite) by default, since
  /// its cost is then not bounded below.
  bool allow_indefinite_weights = false;
  /// The residual bar of the acceptance check (relative, see the file comment).
  double max_relative_residual = 1e-10;
};

struct LqrResult {
  LqrStatus status = LqrStatus::kNoStabilizingSolution;
  std::string message;                 ///< empty on success, else one line
  Eigen::MatrixXd K;                   ///< m x n gain, u = -K x
  Eigen::MatrixXd P;                   ///< n x n stabilising solution, symmetric (PSD
                                       ///< unless allow_indefinite_weights let Q be indefinite)
  Eigen::VectorXcd closed_loop_poles;  ///< eig(A - B K)
  double relative_residual = 0.0;      ///< ||Riccati(P)||_F / sum of the terms' norms
  bool ok() const { return status == LqrStatus::kSuccess; }
};

/// Continuous-time LQR: minimises int x'Qx + 2x'Nu + u'Ru dt by u = -Kx, K = R^-1 (B'P + N'),
/// where P solves A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0 with A - BK Hurwitz.
/// Shapes: A n x n, B n x m, Q n x n, R m x m. R symmetric positive definite.
/// @throws std::invalid_argument on wrong shapes or non-finite entries. Numerical refusals
///         (see LqrStatus) are returned, not thrown.
LqrResult Lqr(const Eigen::Ref<const Eigen::MatrixXd>& A,
              const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Q,
              const Eigen::Ref<const Eigen::MatrixXd>& R, const LqrOptions& options = {});

/// Discrete-time LQR: minimises sum x'Qx + 2x'Nu + u'Ru by u = -Kx,
/// K = (R + B'PB)^-1 (B'PA + N'), where P solves
/// A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0 with A - BK Schur stable.
/// R symmetric positive semidefinite (it may be singular, even zero) with R + B'PB positive
/// definite.
/// @throws std::invalid_argument on wrong shapes or non-finite entries.
LqrResult DiscreteLqr(const Eigen::Ref<const Eigen::MatrixXd>& A,
                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const LqrOptions& options = {});

/// A Riccati design on complex matrices: K, P (Hermitian) and the poles complex.
struct ComplexLqrResult {
  LqrStatus status = LqrStatus::kNoStabilizingSolution;
  std::string message;
  Eigen::MatrixXcd K;
  Eigen::MatrixXcd P;
  Eigen::VectorXcd closed_loop_poles;
  double relative_residual = 0.0;
  bool ok() const { return status == LqrStatus::kSuccess; }
};

/// Lqr and DiscreteLqr for complex A, B, Q, R (and N): Q and R Hermitian, the costs
/// x^H Q x + 2 Re(x^H N u) + u^H R u. Solved as the real problem of twice the size on
/// [Re x; Im x] (M = Mr + i Mi becomes [Mr -Mi; Mi Mr]), whose stabilising solution has that
/// structure; the same checks, on the real problem. options.N, when given, is a real cross term.
/// @throws std::invalid_argument as the real versions.
ComplexLqrResult ComplexLqr(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                            const Eigen::Ref<const Eigen::MatrixXcd>& B,
                            const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                            const Eigen::Ref<const Eigen::MatrixXcd>& R,
                            const LqrOptions& options = {});
ComplexLqrResult ComplexDiscreteLqr(const Eigen::Ref<const Eigen::MatrixXcd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& B,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& Q,
                                    const Eigen::Ref<const Eigen::MatrixXcd>& R,
                                    const LqrOptions& options = {});

}  // namespace armctl::control
