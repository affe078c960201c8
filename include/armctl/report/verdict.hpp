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
  /// settle, or reaches the torque limit it was run with. nullopt: it works.
  std::optional<std::string> excluded;
  /// No other working strategy is at least as good everywhere and better somewhere.
  bool pareto = false;
  std::vector<size_t> dominated_by;  ///< indices of the strategies that dominate it
  std::string summary;               ///< what it is good and bad at, from the numbers
};

struct Verdict {
  std::vector<Axis> axes;  ///< only those the scenario computed
  std::vector<StrategyScore> strategies;
  std::vector<std::vector<size_t>> best;  ///< per axis, the strategies best on it (ties share)
  std::vector<model::Vector4d> initial_states;
  double t_end = 0.0;  ///< s, of the common runs

  /// The axis's index, or nullopt when the scenario did not compute it.
  std::optional<size_t> AxisIndex(const std::string& key) const;
};

/// What the comparison is made from; null members were not computed.
struct VerdictInputs {
  const study::CommonStartRuns* starts = nullptr;
  const study::DesignSet* designs = nullptr;
  const std::vector<study::RoaEntry>* regions = nullptr;
  const std::vector<study::SamplingEntry>* sampling = nullptr;
  const study::RobustnessStudy* robustness = nullptr;
  const scenario::Scenario* scenario = nullptr;  ///< maps robustness runs to strategies
};

/// Scores every strategy of `in.starts` (required). Values equal to 1e-9 relative are ties.
Verdict Compare(const VerdictInputs& in);

/// A value for people: "0.451", "does not settle", "-" (none), with `digits` significant digits.
std::string FormatValue(const std::optional<double>& value, int digits = 4);

/// {"initial_states", "t_end", "axes": [{"key", "group", "name", "unit", "definition",
///  "better": "lower" | "higher", "in_pareto"}], "strategies": {NAME: {"controller", "observer",
///  "values": {KEY: number | null}, "settled_starts", "excluded": REASON | null, "pareto",
///  "dominated_by", "summary"}}, "best": {KEY: [NAME, ...]}, "pareto": [NAME, ...]}, best and
///  pareto over the working strategies only. A value that does not settle is null with
///  settled_starts below the number of initial states.
nlohmann::json ToJson(const Verdict& v);

}  // namespace armctl::report
