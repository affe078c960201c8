#pragma once

// Thin wrappers over LAPACK for the Riccati solvers: the ordered real generalized Schur (QZ)
// decomposition and matrix balancing. Only this file's .cpp includes lapacke.h.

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

/// Diagonal scaling of a square matrix (LAPACK dgebal, job 'S'): D^-1 M D has rows and columns
/// of similar norms. Returns diag(D); entries are powers of 2.
Eigen::VectorXd BalancingScales(Eigen::MatrixXd M);

}  // namespace armctl::control::internal
