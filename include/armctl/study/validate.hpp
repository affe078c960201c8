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
  RunStatus status = RunStatus::kOk;  ///< of the side that did not finish, when one did not
  ///< (the message says which)
  std::string message;
  std::optional<std::array<double, 4>> max_abs_diff;  ///< |x_mujoco - x_model|, per state
};

/// For every [[simulation]] whose plant is "nonlinear" or "mujoco" (MuJoCo's time step from the
/// spec, 1e-4 s by default). Runs of the scenario already made (`done`, e.g. by
/// RunSimulations) are reused for their own plant, so each pair costs one new run.
std::vector<ValidationEntry> RunValidation(const scenario::Scenario& scenario,
                                           const DesignSet& designs, unsigned threads = 0,
                                           const std::vector<SimulationRun>* done = nullptr);

}  // namespace armctl::study
