#pragma once

// Chapter 5's validation: every run of the scenario on a nonlinear plant is repeated on the
// analytic Euler-Lagrange plant and on the MuJoCo multibody plant, and the largest difference
// of each state over the run is reported.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

struct ValidationEntry {
  std::string name;
  RunStatus status = RunStatus::kOk;  ///< of the run that did not finish, when one did not
  ///< (the message says which)
  std::string message;
  double sample_time = 0.0;  ///< s, of the digital controller both plants ran under
  /// |x_mujoco - x_model| per state, both plants under the same sampled controller: the
  /// difference of the plants alone.
  std::optional<std::array<double, 4>> max_abs_diff;
  /// |x_model,sampled - x_model,continuous| per state: what sampling alone changes (nullopt
  /// for a direct discrete design, which has no continuous run).
  std::optional<std::array<double, 4>> sampling_diff;
};

/// For every [[simulation]] whose plant is "nonlinear" or "mujoco" (MuJoCo's time step from the
/// spec, 1e-4 s by default): the analytic Euler-Lagrange plant and MuJoCo both run under the
/// same digital controller (the spec's sampling, else a zero-order hold at the MuJoCo step), and
/// the analytic plant also under the continuous controller. A continuous run of the analytic
/// plant already made (`done`, e.g. by RunSimulations) is reused.
std::vector<ValidationEntry> RunValidation(const scenario::Scenario& scenario,
                                           const DesignSet& designs, unsigned threads = 0,
                                           const std::vector<SimulationRun>* done = nullptr);

}  // namespace armctl::study
