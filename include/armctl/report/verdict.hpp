#pragma once

// The comparison itself: every strategy of a scenario scored on the axes the scenario computed
// (performance, effort, region of attraction, robustness, digital implementation, cost), the
// best on each axis, the Pareto-optimal set, and a sentence per strategy generated from the
// numbers. Nothing here knows a particular scenario.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/strategies.hpp"

namespace armctl::report {

/// One axis of the comparison.
struct Axis {
  std::string key;         ///< the JSON key: "settling_time", "peak_torque", ...
  std::string group;       ///< "performance", "effort", "region of attraction", ...
  std::string name;        ///< for people: "settling time"
  std::string unit;        ///< "s", "N m", "%", ... ("" when none)
  std::string definition;  ///< what the number is, in one sentence
  bool higher_is_better = false;
  /// Part of the Pareto comparison. Wall times are reported but not compared: they change
  /// from run to run and from machine to machine.
  bool in_pareto = true;
};

/// A strategy's scores.
struct StrategyScore {
  study::Strategy strategy;
  /// Per axis (Verdict::axes): the value; nullopt when the strategy has none on that axis
  /// (e.g. no robustness run of it). +infinity on the settling axes means "does not settle".
  std::vector<std::optional<double>> values;
  int settled_starts = 0;  ///< of the common initial states, those its run settles from
  /// Why it does not compete (left out of "best" and of the Pareto set): a common start outside
  /// its model's validity box ("outside its model"), a run that leaves that box, does not
  /// settle, or is held at the torque limit it was run with when the run ends. nullopt: it works.
  std::optional<std::string> excluded;
  /// The reason's kind, for a sentence that groups them: "outside its model", "leaves its TS
  /// box", "does not settle" or "saturates" (empty when it works).
  std::string exclusion_kind;
  /// Why it is slow or fails, where the numbers say (an observer slower than the controller,
  /// a start outside its certified region, time at the torque limit); one clause each.
  std::vector<std::string> causes;
  /// The limits its common runs had (N m, rad/s, N m/s per joint; nullopt: none).
  std::optional<Eigen::VectorXd> torque_limit, velocity_limit, rate_limit;
  /// No other working strategy is at least as good everywhere and better somewhere.
  bool pareto = false;
  std::vector<size_t> dominated_by;  ///< indices of the strategies that dominate it
  std::string summary;               ///< what it is good and bad at, from the numbers
};

/// The answer the report opens with: the strategy to use under the scenario's [comparison]
/// constraints (or the defaults), why, what it costs against the runner-up, and why each other
/// strategy was left out.
struct Recommendation {
  std::optional<size_t> strategy;   ///< index in Verdict::strategies; nullopt: none qualifies
  std::optional<size_t> runner_up;  ///< the one the same rule picks without the first
  std::string reason;               ///< its numbers on the ranked and the constrained axes
  std::string cost;                 ///< against the runner-up ("" without one)
  struct Exclusion {
    size_t strategy;
    std::string kind;    ///< short: "does not settle", "peak torque above the constraint"
    std::string reason;  ///< with its numbers
  };
  std::vector<Exclusion> excluded;     ///< in the order of the strategies
  scenario::ComparisonSpec applied;    ///< the constraints and the ranking applied
  bool from_scenario = false;          ///< the scenario has a [comparison] table
  std::vector<std::string> defaulted;  ///< what the defaults filled in ("priority", ...)
  std::string rule;                    ///< the ranking in words
  std::vector<std::string> notes;      ///< what could not be applied, and why
  std::string sentence;                ///< the report's opening sentence
};

struct Verdict {
  std::vector<Axis> axes;  ///< only those the scenario computed
  std::vector<StrategyScore> strategies;
  std::vector<std::vector<size_t>> best;  ///< per axis, the strategies best on it (ties share)
  std::vector<Eigen::VectorXd> initial_states;
  double t_end = 0.0;  ///< s, of the common runs
  /// The limits of the common runs in words: "[actuators]: ..." or each strategy's own.
  std::string limits;
  Recommendation recommendation;
  /// The same constraints ranked by the tracking axes (tracking_rms, then tracking_peak, then
  /// disturbed_tracking) among the strategies run on every tracking task, when the scenario has
  /// tracking tasks: the report's second opening sentence.
  std::optional<Recommendation> tracking_recommendation;

  /// The axis's index, or nullopt when the scenario did not compute it.
  std::optional<size_t> AxisIndex(const std::string& key) const;
};

/// What the comparison is made from; null members were not computed.
struct VerdictInputs {
  const study::CommonStartRuns* starts = nullptr;
  const study::DesignSet* designs = nullptr;
  const std::vector<study::RoaEntry>* regions = nullptr;
  /// On a [robot]: its controllers' sampled regions (no certified set), in place of `regions`.
  const std::vector<study::RobotRegion>* robot_regions = nullptr;
  const std::vector<study::SamplingEntry>* sampling = nullptr;
  const study::RobustnessStudy* robustness = nullptr;
  const scenario::Scenario* scenario = nullptr;  ///< maps robustness runs to strategies
  /// The scenario's own runs: those that follow a reference (on the nonlinear plant) are the
  /// tracking tasks of the tracking axes (tracking_rms, tracking_peak, and disturbed_tracking
  /// over the runs with a disturbance or a payload change).
  const std::vector<study::SimulationRun>* runs = nullptr;
};

/// What the recommendation applies without a [comparison] table, or where the table is
/// silent: rank by settling time, then peak torque, then control energy, each keeping those
/// within 10 % of the best on it; where the scenario has [uncertainty], a success rate of at
/// least 90 %.
scenario::ComparisonSpec DefaultComparison(const scenario::Scenario* scenario);

/// The recommendation from a verdict whose axes and exclusions are filled in (Compare calls
/// it last).
Recommendation Recommend(const VerdictInputs& in, const Verdict& v);
/// The tracking recommendation (Verdict::tracking_recommendation), or nullopt without tracking
/// axes.
std::optional<Recommendation> RecommendTracking(const VerdictInputs& in, const Verdict& v);

/// Scores every strategy of `in.starts` (required). Values equal to 1e-9 relative are ties.
Verdict Compare(const VerdictInputs& in);

/// A value for people: "0.451", "does not settle", "-" (none), with `digits` significant digits.
std::string FormatValue(const std::optional<double>& value, int digits = 4);

/// {"initial_states", "t_end", "axes": [{"key", "group", "name", "unit", "definition",
///  "better": "lower" | "higher", "in_pareto"}], "strategies": {NAME: {"controller", "observer",
///  "values": {KEY: number | null}, "settled_starts", "excluded": REASON | null, "pareto",
///  "dominated_by", "summary"}}, "best": {KEY: [NAME, ...]}, "pareto": [NAME, ...]}, best and
///  pareto over the working strategies only; "limits", and "recommendation":
///  {"strategy": NAME | null, "reason", "runner_up": NAME | null, "cost", "excluded": {NAME:
///  REASON}, "constraints": {"peak_torque", "sample_time", "min_success_rate",
///  "min_region_fraction" (null when not applied), "source": "scenario" | "defaults"},
///  "priority" or "weights", "tolerance", "rule", "defaulted", "notes", "sentence"}, and
///  "tracking_recommendation" (the same, or null). A value that
///  does not settle is null with settled_starts below the number of initial states.
nlohmann::json ToJson(const Verdict& v);

}  // namespace armctl::report
