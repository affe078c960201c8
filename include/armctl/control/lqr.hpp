#pragma once

// Linear-quadratic regulators (thesis section 3.3): the continuous and discrete algebraic
// Riccati equations, solved through the stable deflating subspace of the extended
// Hamiltonian/symplectic pencil (Arnold & Laub 1984), which tolerates an ill-conditioned R and
// a cross term N, after a QR compression of the input columns and a symplectic diagonal
// balancing, with LAPACK's ordered QZ (dgges).

#include <Eigen/Core>
#include <optional>
#include <string>

namespace armctl::control {

/// Why a Riccati solve did not give a design.
enum class LqrStatus {
  kSuccess,
  kRNotPositiveDefinite,      ///< R not symmetric positive definite (or R + B'PB in discrete)
  kQNotPositiveSemidefinite,  ///< Q (or [Q N; N' R]) not symmetric positive semidefinite
  kNotStabilizable,           ///< an unstable mode of A is uncontrollable from B
  kNoStabilizingSolution,     ///< the pencil has eigenvalues on the stability boundary, or the
                              ///< stable subspace is not a graph (e.g. (Q, A) not detectable)
};

const char* ToString(LqrStatus status);

struct LqrOptions {
  /// Cross weight N (n x m): cost x'Qx + 2 x'N u + u'R u, as MATLAB's lqr(A, B, Q, R, N).
  std::optional<Eigen::MatrixXd> N;
  /// Symplectic diagonal balancing of the pencil before the QZ.
  bool balance = true;
};

struct LqrResult {
  LqrStatus status = LqrStatus::kNoStabilizingSolution;
  std::string message;                 ///< empty on success, else one line
  Eigen::MatrixXd K;                   ///< m x n gain, u = -K x
  Eigen::MatrixXd P;                   ///< n x n stabilising solution, symmetric PSD
  Eigen::VectorXcd closed_loop_poles;  ///< eig(A - B K)
  double relative_residual = 0.0;      ///< ||Riccati(P)||_F / sum of the terms' norms
  bool ok() const { return status == LqrStatus::kSuccess; }
};

/// Continuous-time LQR: minimises int x'Qx + 2x'Nu + u'Ru dt by u = -Kx, K = R^-1 (B'P + N'),
/// where P solves A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0 with A - BK Hurwitz.
/// Shapes: A n x n, B n x m, Q n x n, R m x m.
/// @throws std::invalid_argument on wrong shapes or non-finite entries. Numerical refusals
///         (see LqrStatus) are returned, not thrown.
LqrResult Lqr(const Eigen::Ref<const Eigen::MatrixXd>& A,
              const Eigen::Ref<const Eigen::MatrixXd>& B,
              const Eigen::Ref<const Eigen::MatrixXd>& Q,
              const Eigen::Ref<const Eigen::MatrixXd>& R, const LqrOptions& options = {});

/// Discrete-time LQR: minimises sum x'Qx + 2x'Nu + u'Ru by u = -Kx,
/// K = (R + B'PB)^-1 (B'PA + N'), where P solves
/// A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0 with A - BK Schur stable.
/// @throws std::invalid_argument on wrong shapes or non-finite entries.
LqrResult DiscreteLqr(const Eigen::Ref<const Eigen::MatrixXd>& A,
                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const LqrOptions& options = {});

}  // namespace armctl::control
