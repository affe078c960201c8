#pragma once

// The standard form handed to the backends, in the "dual" (LMI) form both solvers take:
//   minimise c'y  subject to  F_j(y) = F0_j + sum_i y_i F_ij >= 0 per block j,
//                             -bound <= y_i <= bound.
// Only this module's backend files include solver headers.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::lmi::internal {

struct SdpBlock {
  int size = 0;
  Eigen::MatrixXd F0;
  std::vector<std::pair<int, Eigen::MatrixXd>> F;  ///< (variable, coefficient), sorted

  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& y) const {
    Eigen::MatrixXd value = F0;
    for (const auto& [var, coeff] : F) value += y(var) * coeff;
    return value;
  }
};

struct SdpData {
  int num_vars = 0;
  Eigen::VectorXd c;
  std::vector<SdpBlock> blocks;
  double bound = 1e6;
  /// A dual-feasible start: every block F_j(start_y) > 0 and |start_y| < bound. Empty: the
  /// solver's own (infeasible) start. The solver's other iterate starts centred on it,
  /// X_j = start_mu F_j(start_y)^-1.
  Eigen::VectorXd start_y;
  double start_mu = 1.0;

  /// Whether start_y is given and strictly dual feasible (Cholesky of every F_j(start_y)).
  bool HasUsableStart() const {
    if (start_y.size() != num_vars || !(start_mu > 0.0)) return false;
    if (!(start_y.array().abs() < bound).all()) return false;
    for (const SdpBlock& b : blocks) {
      if (Eigen::LLT<Eigen::MatrixXd>(b.Evaluate(start_y)).info() != Eigen::Success) return false;
    }
    return true;
  }
};

enum class SdpOutcome {
  kSolved,
  kReducedAccuracy,
  kInfeasible,
  kUnbounded,
  kIterationLimit,
  kFailed
};

struct SdpSolution {
  SdpOutcome outcome = SdpOutcome::kFailed;
  Eigen::VectorXd y;
  int iterations = 0;
  bool stopped_early = false;  ///< AcceptIterate said yes
  std::string message;         ///< the solver's return code and its meaning
};

/// Called by a backend between iterations with the current y; returning true stops the solve
/// with that y (feasp's early exit: any certified point will do). May be empty.
using AcceptIterate = std::function<bool(const Eigen::VectorXd& y)>;

SdpSolution SolveWithCsdp(const SdpData& data, int max_iterations, bool verbose,
                          const AcceptIterate& accept = {});
SdpSolution SolveWithDsdp(const SdpData& data, int max_iterations, bool verbose,
                          const AcceptIterate& accept = {});

/// Reports an iteration of a solve to the hook SetSolveProgressHook set, if any.
void ReportSolveProgress(int variables, int iteration) noexcept;

}  // namespace armctl::lmi::internal
