#pragma once

// Runs the [[simulation]] tables of a scenario: builds each closed loop from the designs, runs
// them in parallel (each run is independent and deterministic, so the results do not depend on
// the number of threads), and computes their metrics.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/metrics.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"

namespace armctl::study {

/// A closed-loop run's outcome in a study: the simulator's status, or that a design the run
/// needs failed (then it was not made).
enum class RunStatus {
  kOk,
  kDiverged,  ///< sim::SimulationStatus::kDiverged
  kFailed,    ///< sim::SimulationStatus::kFailed
  kNoDesign,  ///< a controller or observer design it needs failed
};

/// "ok", "diverged", "failed", "no design" (the JSON and CSV spelling).
const char* ToString(RunStatus status);

/// The simulator's status as a study outcome.
RunStatus StatusOf(sim::SimulationStatus status);

struct SimulationRun {
  const scenario::SimulationSpec* spec = nullptr;
  /// Why the run was not made (a design it needs failed), or nullopt: then `result` holds it.
  std::optional<std::string> skipped;
  sim::SimulationResult result;
  std::optional<sim::RunMetrics> metrics;             ///< when the run finished
  Eigen::VectorXd target = Eigen::VectorXd::Zero(4);  ///< the metrics' reference state (2n)
  bool target_is_final_sample = false;                ///< natural responses: lsiminfo's default
  /// A [robot]'s run (its JSON adds "left_travel"; the 2-link arm's is as it was).
  bool robot = false;
  /// A [robot]'s run: the first joint (1-based) found outside its travel [lower, upper] and
  /// the first output time it is (the plants model no end stops: the run goes on).
  std::optional<std::pair<int, double>> left_travel;
};

/// Runs the named simulations (all when `only` is empty) on `threads` threads (0: all cores).
/// Designs are taken from `designs` (DesignAll of the same scenario); a run whose design failed
/// is returned with `skipped` set.
/// @throws std::invalid_argument for an unknown name in `only`.
std::vector<SimulationRun> RunSimulations(const scenario::Scenario& scenario,
                                          const DesignSet& designs,
                                          const std::vector<std::string>& only = {},
                                          unsigned threads = 0);

/// Runs `run->spec` on `loop` (BuildLoop of its designs) and measures it: the step every study
/// of simulations shares.
void RunOn(const BuiltLoop& loop, SimulationRun* run);

/// True when the run was made and finished.
inline bool Finished(const SimulationRun& run) { return !run.skipped && run.result.ok(); }

/// The run succeeded: it finished and its joint positions settled (sim::RunMetrics::
/// position_settling_time: each |q_i - q_i*| stays within 2 % of its initial error, at least
/// 1e-3 rad, to the end of the run), the one settling definition of every study.
bool RunSucceeded(const SimulationRun& run);

/// The run's outcome: kNoDesign when it was skipped, else the simulator's status.
RunStatus StatusOf(const SimulationRun& run);

/// The run's status for people: "ok", "ok, left TS box at 0.3 s", "ok, joint 4 leaves its
/// travel at 0.2 s" (a [robot]'s), "ok, ends 1.57 rad off" (a
/// controlled run whose joints have not settled on their target by the end), "diverged",
/// "no design"; an MPC's run whose solves applied a plan short of the optimum adds "K of N QP
/// solves not optimal" ("ok, 3 of 602 QP solves not optimal", "ok, ends 1.2 rad off; 3 of ...").
std::string StatusText(const SimulationRun& run);

/// The run's CSV: header t,q1..qn,dq1..dqn,u1..un (t,q1,q2,dq1,dq2,u1,u2 on the 2-link arm),
/// then qh1..qhn,dqh1..dqhn with an observer, one row per output time, numbers in shortest
/// round-trip form.
std::string ToCsv(const sim::SimulationResult& result);

/// The most worker threads a study runs per process: a machine has fewer cores, and each
/// thread reserves its stack (a million threads end in "Resource temporarily unavailable").
inline constexpr unsigned kMaxThreads = 256;
static_assert(kMaxThreads == cluster::kMaxDefaultThreads);

/// Runs body(i) for i in [0, count) on `threads` threads (0: all cores), each index once.
void ParallelFor(size_t count, unsigned threads, const std::function<void(size_t)>& body);

}  // namespace armctl::study
