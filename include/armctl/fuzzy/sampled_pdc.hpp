#pragma once

// A PDC run by a digital controller: the TS vertices discretised by zero-order hold at the
// sample period T, Phi_i = exp(A_i T), Gamma_i = int_0^T exp(A_i s) ds B_i, and the discrete
// closed-loop vertices G_ij = Phi_i - Gamma_i F_j. Tanaka & Wang's discrete-time conditions
// (Fuzzy Control Systems Design and Analysis, thm 2.2 with the PDC): one P > 0 with
//   G_ii' P G_ii - P < 0                                   for every rule i,
//   ((G_ij + G_ji) / 2)' P ((G_ij + G_ji) / 2) - P <= 0    for i < j.
// What this certifies is the discretised TS model, an approximation: the exact TS embedding of
// the arm holds in continuous time, the premises are read only at the samples, and the
// gravity compensation G(q_k) is held over the period while q moves.

#include <Eigen/Core>
#include <optional>
#include <utility>
#include <vector>

#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/lmi/problem.hpp"

namespace armctl::fuzzy {

/// The LMI check at period T > 0: feasible (and re-certified by eigenvalues) or not.
lmi::LmiResult CertifySampledPdc(const TsModel& model,
                                 const std::vector<Eigen::Matrix<double, 2, 4>>& F, double T,
                                 const lmi::LmiOptions& options = {});

struct SampledPdcLimit {
  /// The largest period certified (the first loss of feasibility on the scan, refined by
  /// bisection); nullopt when not even the shortest period is; `upper` when all are.
  std::optional<double> max_certified_sample_time;
  bool certified_over_scan = false;
  std::vector<std::pair<double, bool>> scan;  ///< (T, certified), T increasing
  int solves = 0;
};

/// A log scan of `points` periods in [lower, upper], then bisection to a relative `tolerance`.
SampledPdcLimit FindMaxCertifiedSampleTime(const TsModel& model,
                                           const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                                           double lower, double upper, int points, double tolerance,
                                           const lmi::LmiOptions& options = {});

}  // namespace armctl::fuzzy
