#pragma once

// The standard form handed to the backends, in the "dual" (LMI) form both solvers take:
//   minimise c'y  subject to  F_j(y) = F0_j + sum_i y_i F_ij >= 0 per block j,
//                             -bound <= y_i <= bound.
// Only this module's backend files include solver headers.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace armctl::lmi::internal {

struct SdpBlock {
  int size = 0;
  Eigen::MatrixXd F0;
  std::vector<std::pair<int, Eigen::MatrixXd>> F;  ///< (variable, coefficient), sorted
};

struct SdpData {
  int num_vars = 0;
  Eigen::VectorXd c;
  std::vector<SdpBlock> blocks;
  double bound = 1e6;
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
SdpSolution SolveWithDsdp(const SdpData& data, int max_iterations, bool verbose);

}  // namespace armctl::lmi::internal
