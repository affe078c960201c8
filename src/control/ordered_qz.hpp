#pragma once

// Thin wrappers over LAPACK for the Riccati solvers: the ordered real generalized Schur (QZ)
// decomposition, matrix balancing and the Lyapunov solve of a Newton step. Only this file's .cpp
// includes lapacke.h.

#include <Eigen/Core>

namespace armctl::control::internal {

/// Which generalized eigenvalues lambda = alpha / beta to move to the top-left.
enum class EigenvalueRegion {
  kOpenLeftHalfPlane,  ///< Re(lambda) < 0 (continuous time)
  kOpenUnitDisk,       ///< |lambda| < 1 (discrete time)
};

struct OrderedQzResult {
  int info = 0;                  ///< LAPACK's INFO; 0 on success
  int selected = 0;              ///< number of eigenvalues in the region (SDIM)
  Eigen::MatrixXd Z;             ///< right Schur vectors; the first `selected` columns span
                                 ///< the deflating subspace of the selected eigenvalues
  Eigen::VectorXcd eigenvalues;  ///< alpha / beta (infinite where beta = 0)
};

/// QZ of the pencil (H, J) with the eigenvalues of `region` ordered first (LAPACK dgges).
OrderedQzResult OrderedQz(Eigen::MatrixXd H, Eigen::MatrixXd J, EigenvalueRegion region);

/// Real Schur form of H with the eigenvalues of `region` ordered first (LAPACK dgees).
/// `Z` holds the Schur vectors, `eigenvalues` the eigenvalues.
OrderedQzResult OrderedSchur(Eigen::MatrixXd H, EigenvalueRegion region);

/// The eigenvalues lambda_i of the pencil (H, J) (J empty: the identity) and the first-order
/// bound on each one's error under perturbations of eps ||H||_F and eps ||J||_F:
/// eps (||H|| + |lambda| ||J||) ||x|| ||y|| / |y^H J x| with x, y its right and left eigenvectors
/// (LAPACK dggev). Empty on LAPACK failure; an infinite bound where y^H J x = 0.
struct EigenvalueBounds {
  Eigen::VectorXcd eigenvalues;
  Eigen::VectorXd error_bounds;
};
EigenvalueBounds PencilEigenvalueBounds(Eigen::MatrixXd H, Eigen::MatrixXd J);

/// The eigenvalues of a square matrix (LAPACK dgees without vectors: several times faster than
/// Eigen's EigenSolver from n ~ 50). Entries NaN if LAPACK fails.
Eigen::VectorXcd Eigenvalues(Eigen::MatrixXd M);

/// X with F'X + XF = C (a Lyapunov equation; F n x n, C n x n), by the real Schur form of F and
/// LAPACK's dtrsyl (Bartels-Stewart). Returns false when F and -F share an eigenvalue (dtrsyl's
/// INFO = 1: perturbed values) or LAPACK fails.
bool SolveLyapunov(const Eigen::MatrixXd& F, const Eigen::MatrixXd& C, Eigen::MatrixXd* X);

/// Diagonal scaling of a square matrix (LAPACK dgebal, job 'S'): D^-1 M D has rows and columns
/// of similar norms. Returns diag(D); entries are powers of 2.
Eigen::VectorXd BalancingScales(Eigen::MatrixXd M);

}  // namespace armctl::control::internal
