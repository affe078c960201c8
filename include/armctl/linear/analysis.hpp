#pragma once

// Structural analysis of a linear model (thesis sections 3.2 and 3.4): the Kalman
// controllability and observability matrices, their numerical rank, and the
// Popov-Belevitch-Hautus (PBH) eigenvalue test, which is the better-conditioned criterion.

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <string>
#include <vector>

namespace armctl::linear {

/// Numerical rank from singular values.
struct RankInfo {
  int rank = 0;                     ///< number of singular values above tolerance
  Eigen::VectorXd singular_values;  ///< descending
  double tolerance = 0.0;           ///< absolute threshold used
};

/// Rank of M by SVD. The default tolerance is MATLAB's: max(rows, cols) * eps * sigma_max.
RankInfo NumericalRank(const Eigen::Ref<const Eigen::MatrixXd>& M,
                       std::optional<double> tolerance = std::nullopt);

/// Kalman controllability matrix [B, AB, ..., A^(n-1) B], n x (n m).
/// @throws std::invalid_argument when A is not square or B has another row count.
Eigen::MatrixXd ControllabilityMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B);

/// Kalman observability matrix [C; CA; ...; C A^(n-1)], (n p) x n.
/// @throws std::invalid_argument when A is not square or C has another column count.
Eigen::MatrixXd ObservabilityMatrix(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& C);

/// The PBH test at one eigenvalue lambda of A: rank [A - lambda I, B] = n (controllability).
struct PbhEigenvalueTest {
  std::complex<double> eigenvalue;
  double min_singular_value = 0.0;           ///< smallest singular value of the PBH pencil
  double relative_min_singular_value = 0.0;  ///< divided by ||[A, B]||_F
  bool passes = false;                       ///< relative value above the tolerance
};

/// The PBH test of (A, B) at one eigenvalue `lambda` of A (shapes as below, not checked).
PbhEigenvalueTest PbhTestAt(const Eigen::Ref<const Eigen::MatrixXd>& A,
                            const Eigen::Ref<const Eigen::MatrixXd>& B,
                            const std::complex<double>& lambda, double relative_tolerance = 1e-10);

/// The PBH test of (A, B) at every eigenvalue of A, with sigma_min relative to ||[A B]||_F.
/// @throws std::invalid_argument on shapes.
std::vector<PbhEigenvalueTest> PbhControllabilityTests(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                                       const Eigen::Ref<const Eigen::MatrixXd>& B,
                                                       double relative_tolerance = 1e-10);

/// Thresholds of the structural tests.
struct StructuralOptions {
  /// PBH: an eigenvalue passes when sigma_min / ||[A B]||_F exceeds this.
  double pbh_relative_tolerance = 1e-10;
  /// Kalman matrix: a full rank with sigma_min / sigma_max below this draws a warning.
  double weak_rank_warning_ratio = 1e-9;
};

/// Result of a controllability or observability test.
struct StructuralTest {
  Eigen::MatrixXd matrix;              ///< Kalman matrix
  RankInfo rank;                       ///< its numerical rank
  std::vector<PbhEigenvalueTest> pbh;  ///< one entry per eigenvalue of A
  bool full_rank = false;              ///< Kalman rank = n
  bool pbh_passes = false;             ///< every PBH test passes
  std::vector<std::string> warnings;   ///< e.g. tests disagree, weak rank
};

/// Controllability of (A, B) by Kalman rank and PBH. @throws std::invalid_argument on shapes.
StructuralTest AnalyzeControllability(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                      const Eigen::Ref<const Eigen::MatrixXd>& B,
                                      const StructuralOptions& options = {});

/// Observability of (A, C), by duality with (A', C'). @throws std::invalid_argument on shapes.
StructuralTest AnalyzeObservability(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                    const Eigen::Ref<const Eigen::MatrixXd>& C,
                                    const StructuralOptions& options = {});

/// An eigenvalue as messages and reports print it: 6 significant digits, "a+bj", or "a" alone
/// when it is real.
std::string FormatComplex(const std::complex<double>& z);

/// Comma-separated FormatComplex of each entry.
std::string FormatComplexList(const Eigen::Ref<const Eigen::VectorXcd>& v);

/// Right-aligned matrix rows under a line "label (rows x cols):", for the readable reports:
/// `precision` decimals, scientific beyond 1e7 or below 10^-precision.
std::string FormatMatrix(const std::string& label, const Eigen::Ref<const Eigen::MatrixXd>& M,
                         int precision = 4);

}  // namespace armctl::linear
