#pragma once

// The strategies a scenario compares, and every one of them run from the same initial states:
// the scenario's own runs start each strategy where its thesis figure did, which says nothing
// about which is better; the comparison needs them side by side.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

/// A strategy: a controller, with the observer a simulation pairs it with (or none).
struct Strategy {
  std::string name;  ///< "CONTROLLER" or "CONTROLLER+OBSERVER" (as RoaEntry and SamplingEntry)
  std::string controller;
  std::optional<std::string> observer;
  /// Its first simulation in the scenario: the options its comparison runs take.
  const scenario::SimulationSpec* first = nullptr;
};

/// The strategy's name: the controller's, or "controller+observer".
std::string StrategyName(const std::string& controller, const std::optional<std::string>& observer);

/// Every (controller, observer) pair the scenario's simulations run, in order of first
/// appearance. Natural responses (no controller) are not strategies.
std::vector<Strategy> Strategies(const scenario::Scenario& scenario);

/// The strategies whose regions of attraction are analysed (either arm's): every controller in
/// scenario order, with the first simulation that runs it (or none), then every pair in the
/// order simulations first run them; only those named in `only` when it is not empty.
/// @throws std::invalid_argument for a name in `only` that is neither.
std::vector<Strategy> RegionStrategies(const scenario::Scenario& scenario,
                                       const std::vector<std::string>& only);

/// The distinct initial states x0 of the scenario's controlled simulations, in file order
/// (4 entries each, 2n on a [robot]).
std::vector<Eigen::VectorXd> CommonInitialStates(const scenario::Scenario& scenario);

/// A run made repeatable for a study that compares runs (validate, robustness, the comparison):
/// a delay that is each sample's measured solve time (delay = "solve") becomes none, as the
/// regions study runs it, so that the study is bit-identical over threads and ranks.
void WithoutMeasuredDelay(sim::SimulationOptions* options);

/// A run's limits replaced by the arm's motors: the torque and velocity limits of [actuators]
/// (or none where it gives none), and its rate limit where the run has a digital controller.
void UnderActuators(const scenario::ActuatorSpec& actuators, sim::SimulationOptions* options);

/// The motors a study runs a strategy under when it runs the strategy on its own (the regions
/// study's samples, an exported unit's clip): its first simulation's limits; without one, the
/// [sweep]'s when the sweep runs its controller (and observer); else [actuators]'s; else none.
/// On the 2-link arm.
struct StrategyMotors {
  std::optional<Eigen::Vector2d> torque_limit;    ///< N m per joint
  std::optional<Eigen::Vector2d> velocity_limit;  ///< rad/s per joint
  std::optional<Eigen::Vector2d> rate_limit;      ///< N m/s per joint; digital runs only
  /// Where they come from: "simulation 'NAME'", "the [sweep]", "the scenario's [actuators]",
  /// or "" (nothing runs it and there is no [actuators]).
  std::string from;
};
StrategyMotors MotorsOf(const scenario::Scenario& scenario, const Strategy& strategy);

/// Every strategy from every common initial state, on the nonlinear model of [plant] (the arm
/// the designs were made for; on a [robot], its chain), each with its first simulation's
/// options (sampling, observer start) and the longest t_end of the scenario's controlled
/// simulations. Their limits are those of [actuators] where the scenario has it (on a [robot],
/// its file's efforts), whatever a strategy's own simulations say (a figure may run unlimited;
/// the strategies are compared on the same motors), else those of the strategy's first
/// simulation.
struct CommonStartRuns {
  std::vector<Strategy> strategies;
  std::vector<Eigen::VectorXd> initial_states;
  double t_end = 0.0;  ///< s
  /// The runs' specs (named "STRATEGY_xK", K from 1), owned here: runs point at them.
  std::vector<std::unique_ptr<const scenario::SimulationSpec>> specs;
  /// runs[i * initial_states.size() + k]: strategy i from initial state k.
  std::vector<SimulationRun> runs;
  std::vector<double> seconds;  ///< each run's wall time, s

  const SimulationRun& At(size_t strategy, size_t start) const {
    return runs[strategy * initial_states.size() + start];
  }
  double SecondsAt(size_t strategy, size_t start) const {
    return seconds[strategy * initial_states.size() + start];
  }
};

/// Runs them on `threads` threads (0: all cores). A strategy whose design failed has its runs
/// skipped, with the reason.
CommonStartRuns RunFromCommonStarts(const scenario::Scenario& scenario, const DesignSet& designs,
                                    unsigned threads = 0);

}  // namespace armctl::study
