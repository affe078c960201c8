#pragma once

// State-feedback pole placement (thesis section 3.2).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace armctl::control {

enum class PlacementStatus {
  kSuccess,
  kWrongPoleCount,       ///< not n poles
  kUnpairedComplexPole,  ///< a complex pole without its conjugate
  kMultiplicityTooHigh,  ///< a pole repeated more than rank(B) times
  kRankDeficientB,       ///< B does not have full column rank
  kNotControllable,      ///< (A, B) not controllable
  kFailed,               ///< the closed loop could not be formed (singular eigenvectors)
  kInaccurate,           ///< a pole of A - BK is farther than max_relative_error from its target
};

const char* ToString(PlacementStatus status);

struct PlacementOptions {
  int max_iterations = 30;           ///< sweeps of the eigenvector update
  double tolerance = 1e-3;           ///< stop when |det X| grows by less than this, relatively
  double warn_relative_error = 0.1;  ///< warn when an achieved pole is farther (as MATLAB)
  /// The acceptance bar: a gain whose achieved poles are farther than this from the requested
  /// ones (|achieved - requested| / max(|requested|, PlacementResult::check_floor)) is
  /// kInaccurate, not a success.
  double max_relative_error = 1e-6;
};

struct PlacementResult {
  PlacementStatus status = PlacementStatus::kFailed;
  std::string message;         ///< empty on success
  Eigen::MatrixXd K;           ///< m x n, eig(A - B K) = requested poles
  Eigen::VectorXcd requested;  ///< as given
  Eigen::VectorXcd achieved;   ///< eig(A - BK), matched to `requested` one to one
  /// max_i |achieved_i - requested_i| / max(|requested_i|, check_floor_i)
  double max_relative_error = 0.0;
  /// Per requested pole, the size below which its error is judged absolutely: the resolution
  /// of the eigenvalue check (16 n eps (||A|| + ||B|| ||K||) times the achieved eigenvalue's
  /// condition number) over the bar, at most 1. A pole far smaller than the others is checked to
  /// the accuracy the arithmetic allows, not to the unit of the poles (1 rad/s) as before.
  Eigen::VectorXd check_floor;
  double eigenvector_condition = 0.0;  ///< 2-norm condition number of the closed-loop
                                       ///< eigenvector matrix (robustness: smaller is better)
  int iterations = 0;
  std::vector<std::string> warnings;  ///< e.g. a pole more than 10% from its target
  bool ok() const { return status == PlacementStatus::kSuccess; }
};

/// Multi-input robust pole placement by the method 0 of Kautsky, Nichols and Van Dooren (1985),
/// the family of MATLAB's place and scipy's place_poles: closed-loop eigenvectors are chosen in
/// the admissible subspaces S_j = ker U1'(A - lambda_j I) to make the eigenvector matrix as
/// well conditioned as the sweeps achieve, then K = Z^-1 U0' (A - X Lambda X^-1).
/// Real poles and complex-conjugate pairs in any order: they are sorted into one canonical order
/// first, so every permutation of the same poles gives the same gain, to the bit. Each pole at
/// most rank(B) times. A square B (m = n) has one solution, K = B^-1 (A - M). A returned gain
/// is finite and places every pole within options.max_relative_error (else kInaccurate).
/// @throws std::invalid_argument on wrong shapes or non-finite entries; the refusals of
///         PlacementStatus are returned.
PlacementResult PlacePoles(const Eigen::Ref<const Eigen::MatrixXd>& A,
                           const Eigen::Ref<const Eigen::MatrixXd>& B,
                           const Eigen::Ref<const Eigen::VectorXcd>& poles,
                           const PlacementOptions& options = {});

/// Ackermann's formula K = e_n' Pc^-1 phi(A) for a single input (B is n x 1). Numerically
/// fragile beyond small n; provided as the textbook reference.
/// @throws std::invalid_argument when B has more than one column or on shapes.
PlacementResult Ackermann(const Eigen::Ref<const Eigen::MatrixXd>& A,
                          const Eigen::Ref<const Eigen::MatrixXd>& B,
                          const Eigen::Ref<const Eigen::VectorXcd>& poles);

/// Matches `achieved` to `requested` one to one (greedy by distance) and returns the
/// achieved values reordered like `requested`.
Eigen::VectorXcd MatchPoles(const Eigen::Ref<const Eigen::VectorXcd>& requested,
                            const Eigen::Ref<const Eigen::VectorXcd>& achieved);

}  // namespace armctl::control
