// The recommendation: of the strategies that work, those that meet the [comparison]
// constraints, ranked by its priority order or its weights, and the sentence the report opens
// with. Every number a sentence quotes is a value of the verdict or of the runs behind it.

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "armctl/report/verdict.hpp"
#include "axis_order.hpp"

namespace armctl::report {

namespace {

constexpr double kInfinite = std::numeric_limits<double>::infinity();
constexpr double kSlack = 1e-9;  // relative: a value at its constraint meets it

using Left = Recommendation::Exclusion;

// A value with its axis's unit, 3 significant digits; a period in ms.
std::string Quantity(const Axis& a, double x) {
  if (a.unit == "s" && a.key == "max_sample_period") return fmt::format("{:.3g} ms", 1e3 * x);
  if (a.unit.empty()) return fmt::format("{:.3g}", x);
  return fmt::format("{:.3g} {}", x, a.unit);
}

const std::string& NameOf(const Verdict& v, size_t i) { return v.strategies[i].strategy.name; }

std::optional<double> ValueOn(const Verdict& v, size_t i, const std::string& key) {
  const auto k = v.AxisIndex(key);
  if (!k) return std::nullopt;
  return v.strategies[i].values[*k];
}

// --- Stage 1: what is applied. ----------------------------------------------------------------

struct Applied {
  scenario::ComparisonSpec spec;
  bool from_scenario = false;
  std::vector<std::string> defaulted;
};

Applied ConstraintsOf(const scenario::Scenario* s) {
  Applied a;
  const scenario::ComparisonSpec defaults = DefaultComparison(s);
  if (s == nullptr || !s->comparison) {
    a.spec = defaults;
    if (a.spec.min_success_rate) a.defaulted.push_back("min_success_rate");
    a.defaulted.push_back("priority");
    return a;
  }
  a.spec = *s->comparison;
  a.from_scenario = true;
  if (!a.spec.min_success_rate && defaults.min_success_rate) {
    a.spec.min_success_rate = defaults.min_success_rate;
    a.defaulted.push_back("min_success_rate");
  }
  if (a.spec.priority.empty() && a.spec.weights.empty()) {
    a.spec.priority = defaults.priority;  // with the table's tolerance (0.1 unless it says)
    a.defaulted.push_back("priority");
  }
  return a;
}

// --- Stage 2: the constraints, strategy by strategy. -----------------------------------------

// The largest |u_j| of strategy i over its common runs (a joint per entry, as the constraint).
Eigen::VectorXd PeakTorque(const study::CommonStartRuns& st, size_t i, Eigen::Index joints) {
  Eigen::VectorXd peak = Eigen::VectorXd::Zero(joints);
  for (size_t k = 0; k < st.initial_states.size(); ++k) {
    const study::SimulationRun& run = st.At(i, k);
    if (run.metrics && run.metrics->peak_torque.size() == joints) {
      peak = peak.cwiseMax(run.metrics->peak_torque);
    }
  }
  return peak;
}

std::optional<std::string> CheckPeakTorque(const VerdictInputs& in, size_t i,
                                           const Eigen::VectorXd& limit) {
  const Eigen::VectorXd peak = PeakTorque(*in.starts, i, limit.size());
  for (Eigen::Index j = 0; j < limit.size(); ++j) {
    if (peak(j) > limit(j) * (1.0 + kSlack)) {
      return fmt::format("peak torque {:.4g} N m at joint {}, above the constraint's {:g} N m",
                         peak(j), j + 1, limit(j));
    }
  }
  return std::nullopt;
}

const study::SamplingEntry* SamplingOf(const VerdictInputs& in, const std::string& name) {
  if (in.sampling == nullptr) return nullptr;
  for (const auto& e : *in.sampling) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::optional<std::string> CheckSampleTime(const VerdictInputs& in, const std::string& name,
                                           double board) {
  const study::SamplingEntry* e = SamplingOf(in, name);
  if (e == nullptr || e->skipped || !e->analysis) {
    return fmt::format("no T* to check against the board's {:.3g} ms{}", 1e3 * board,
                       e != nullptr && e->skipped ? " (" + *e->skipped + ")" : std::string());
  }
  if (e->design_sample_time) {
    const double ratio = *e->design_sample_time / board;
    if (!e->analysis->max_stable_sample_time) {
      return fmt::format("unstable at its own period {:.3g} ms", 1e3 * *e->design_sample_time);
    }
    if (ratio < 1.0 - kSlack || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      return fmt::format("designed for {:.3g} ms, not a whole multiple of the board's {:.3g} ms",
                         1e3 * *e->design_sample_time, 1e3 * board);
    }
    return std::nullopt;
  }
  const std::optional<double>& t_star = e->analysis->max_stable_sample_time;
  if (!t_star) return "unstable at every sample period scanned";
  if (*t_star < board * (1.0 - kSlack)) {
    return fmt::format("T* {:.3g} ms, below the board's {:.3g} ms", 1e3 * *t_star, 1e3 * board);
  }
  return std::nullopt;
}

std::optional<std::string> CheckMinimum(const Verdict& v, size_t i, const std::string& key,
                                        double minimum, const char* missing) {
  const std::optional<double> x = ValueOn(v, i, key);
  if (!x) return std::string(missing);
  if (*x < minimum * (1.0 - kSlack)) {
    const Axis& a = v.axes[*v.AxisIndex(key)];
    return fmt::format("{} {}, below the constraint's {:g} %", a.name, Quantity(a, *x), minimum);
  }
  return std::nullopt;
}

// Why strategy i cannot be recommended, or nullopt. The first failed constraint, in the order
// of the table; a strategy that does not work, or has no value on a ranked axis, is out too.
// `regulation`: the common runs' exclusions apply (the tracking recommendation ranks by its own
// tasks' runs, whose failures are infinite values on its ranked axes).
std::optional<Left> Check(const VerdictInputs& in, const Verdict& v,
                          const scenario::ComparisonSpec& c, const std::vector<std::string>& ranked,
                          size_t i, bool regulation) {
  const StrategyScore& s = v.strategies[i];
  if (regulation && s.excluded) return Left{i, s.exclusion_kind, *s.excluded};
  const study::CommonStartRuns& st = *in.starts;
  if (st.initial_states.empty() || st.At(i, 0).skipped) {
    return Left{i, "not run",
                st.initial_states.empty() ? std::string("the scenario runs it from no start")
                                          : "not run: " + *st.At(i, 0).skipped};
  }

  if (c.peak_torque) {
    if (auto why = CheckPeakTorque(in, i, *c.peak_torque)) {
      return Left{i, "peak torque above the constraint", *why};
    }
  }
  if (c.sample_time) {
    if (auto why = CheckSampleTime(in, s.strategy.name, *c.sample_time)) {
      return Left{i, "not stable at the board's period", *why};
    }
  }
  if (c.min_success_rate) {
    if (auto why = CheckMinimum(v, i, "success_rate", *c.min_success_rate,
                                "not run in the robustness study, so its success rate is "
                                "unknown")) {
      return Left{i, "success rate below the constraint", *why};
    }
  }
  if (c.min_region_fraction) {
    if (auto why = CheckMinimum(v, i, "measured_fraction", *c.min_region_fraction,
                                "no sampled region of attraction")) {
      return Left{i, "region below the constraint", *why};
    }
  }
  for (const std::string& key : ranked) {
    const std::optional<double> x = ValueOn(v, i, key);
    if (!x || !std::isfinite(*x)) {
      const Axis& a = v.axes[*v.AxisIndex(key)];
      return Left{i, "no value on a ranked axis", fmt::format("no {} to rank it by", a.name)};
    }
  }
  return std::nullopt;
}

// --- Stage 3: the ranking. --------------------------------------------------------------------

// x is within `tolerance` (relative) of the best value b.
bool Within(const Axis& a, double x, double b, double tolerance) {
  const double slack = std::max(tolerance, kSlack) * std::abs(b);
  return a.higher_is_better ? x >= b - slack : x <= b + slack;
}

struct Pick {
  std::optional<size_t> winner;
  // Per ranked axis: how many were still in, and the best among them (priority only).
  std::vector<std::pair<size_t, size_t>> stages;  // (candidates kept, best index)
  double score = 0.0;                             // weights only
};

size_t BestOf(const Verdict& v, size_t axis, const std::vector<size_t>& in) {
  size_t best = in.front();
  for (size_t i : in) {
    if (internal::Better(v.axes[axis], *v.strategies[i].values[axis],
                         *v.strategies[best].values[axis])) {
      best = i;
    }
  }
  return best;
}

Pick ByPriority(const Verdict& v, const std::vector<size_t>& axes, double tolerance,
                std::vector<size_t> in) {
  Pick p;
  if (in.empty()) return p;
  for (size_t n = 0; n < axes.size(); ++n) {
    const size_t k = axes[n];
    const size_t best = BestOf(v, k, in);
    p.stages.emplace_back(in.size(), best);
    if (n + 1 == axes.size()) {
      p.winner = best;
      break;
    }
    const double b = *v.strategies[best].values[k];
    std::erase_if(
        in, [&](size_t i) { return !Within(v.axes[k], *v.strategies[i].values[k], b, tolerance); });
  }
  return p;
}

// The weighted sum of a strategy's values relative to the best of `in` on each axis.
double Score(const Verdict& v, const std::vector<std::pair<size_t, double>>& weights,
             const std::vector<size_t>& in, size_t i) {
  double score = 0.0;
  for (const auto& [k, w] : weights) {
    const double b = *v.strategies[BestOf(v, k, in)].values[k];
    const double x = *v.strategies[i].values[k];
    // Equal to the best (0 and 0 included) is 1; else the ratio, infinite against a zero.
    const double relative = x == b                       ? 1.0
                            : v.axes[k].higher_is_better ? (x > 0.0 ? b / x : kInfinite)
                                                         : (b > 0.0 ? x / b : kInfinite);
    score += w * relative;
  }
  return score;
}

Pick ByWeights(const Verdict& v, const std::vector<std::pair<size_t, double>>& weights,
               const std::vector<size_t>& in) {
  Pick p;
  double best = kInfinite;
  for (size_t i : in) {
    const double score = Score(v, weights, in, i);
    if (!p.winner || score < best * (1.0 - kSlack)) {
      p.winner = i;
      best = score;
    }
  }
  p.score = best;
  return p;
}

// --- Stage 4: the sentences. -----------------------------------------------------------------

std::string Value(const Verdict& v, size_t i, size_t k) {
  return Quantity(v.axes[k], *v.strategies[i].values[k]);
}

std::string PriorityReason(const Verdict& v, const std::vector<size_t>& axes, double tolerance,
                           const Pick& p) {
  const size_t w = *p.winner;
  std::vector<std::string> parts;
  for (size_t n = 0; n < axes.size(); ++n) {
    const size_t k = axes[n];
    const auto [kept, best] = p.stages[n];
    const std::string of =
        n == 0 ? fmt::format("of the {} that qualify", kept) : fmt::format("of the {} left", kept);
    if (n > 0 && kept == 1) {
      parts.back() += fmt::format(", and the only one within {:g} % of it", 100.0 * tolerance);
      break;
    }
    if (best == w) {
      parts.push_back(fmt::format("the best {} {} ({})", v.axes[k].name, of, Value(v, w, k)));
    } else {
      parts.push_back(fmt::format("{} {}, within {:g} % of the best {} ({}'s {})", v.axes[k].name,
                                  Value(v, w, k), 100.0 * tolerance, of, NameOf(v, best),
                                  Value(v, best, k)));
    }
  }
  return fmt::format("{}", fmt::join(parts, "; then "));
}

std::string WeightsReason(const Verdict& v, const std::vector<std::pair<size_t, double>>& weights,
                          const Pick& p) {
  std::vector<std::string> parts;
  parts.reserve(weights.size());
  for (const auto& [k, w] : weights) {
    parts.push_back(fmt::format("{} {}", v.axes[k].name, Value(v, *p.winner, k)));
  }
  return fmt::format(
      "the lowest weighted score, {:.3g} (the weights' sum when it is the best on every "
      "weighted axis): {}",
      p.score, fmt::join(parts, ", "));
}

// Its numbers on the constrained axes, against the constraints.
std::string ConstraintsMet(const VerdictInputs& in, const Verdict& v,
                           const scenario::ComparisonSpec& c, size_t w) {
  std::vector<std::string> met;
  if (c.peak_torque) {
    const Eigen::VectorXd peak = PeakTorque(*in.starts, w, c.peak_torque->size());
    met.push_back(fmt::format("peak torque [{:.3g}] N m within [{:g}]", fmt::join(peak, ", "),
                              fmt::join(*c.peak_torque, ", ")));
  }
  if (c.sample_time) {
    if (const auto k = v.AxisIndex("max_sample_period"); k && v.strategies[w].values[*k]) {
      met.push_back(
          fmt::format("T* {} at the board's {:.3g} ms", Value(v, w, *k), 1e3 * *c.sample_time));
    }
  }
  const auto minimum = [&](const std::string& key, const std::optional<double>& m) {
    if (!m) return;
    const auto k = v.AxisIndex(key);
    if (k && v.strategies[w].values[*k]) {
      met.push_back(fmt::format("{} {} >= {:g} %", v.axes[*k].name, Value(v, w, *k), *m));
    }
  };
  minimum("success_rate", c.min_success_rate);
  minimum("measured_fraction", c.min_region_fraction);
  return met.empty() ? std::string() : fmt::format("{}", fmt::join(met, ", "));
}

// The winner against the runner-up on each ranked axis: "settling time 0.62 s against 0.58 s
// (worse)".
std::string Cost(const Verdict& v, const std::vector<size_t>& ranked, size_t w, size_t r) {
  std::vector<std::string> parts;
  for (size_t k : ranked) {
    const double x = *v.strategies[w].values[k], y = *v.strategies[r].values[k];
    const char* word = internal::Tie(x, y)                 ? "equal"
                       : internal::Better(v.axes[k], x, y) ? "better"
                                                           : "worse";
    parts.push_back(
        fmt::format("{} {} against {} ({})", v.axes[k].name, Value(v, w, k), Value(v, r, k), word));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

// "ts, ts+tso: outside its model; lqr2: peak torque above the constraint".
std::string ExcludedText(const Verdict& v, const std::vector<Left>& excluded) {
  std::vector<std::pair<std::string, std::vector<std::string>>> groups;
  for (const Left& e : excluded) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const auto& g) { return g.first == e.kind; });
    if (it == groups.end()) {
      groups.push_back({e.kind, {}});
      it = groups.end() - 1;
    }
    it->second.push_back(NameOf(v, e.strategy));
  }
  std::vector<std::string> parts;
  parts.reserve(groups.size());
  for (const auto& [kind, names] : groups) {
    parts.push_back(fmt::format("{} ({})", fmt::join(names, ", "), kind));
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

std::string RuleText(const Verdict& v, const scenario::ComparisonSpec& c) {
  std::vector<std::string> names;
  if (!c.weights.empty()) {
    for (const auto& [key, w] : c.weights) {
      const auto k = v.AxisIndex(key);
      if (k) names.push_back(fmt::format("{} x {}", w, v.axes[*k].name));
    }
    return fmt::format(
        "the lowest sum of weight x value relative to the best that qualifies on each axis "
        "(best / value where higher is better): {}",
        fmt::join(names, " + "));
  }
  for (const auto& key : c.priority) {
    if (const auto k = v.AxisIndex(key)) names.push_back(v.axes[*k].name);
  }
  if (names.size() == 1) return fmt::format("the best {}", names.front());
  return fmt::format(
      "by {} in that order: each keeps the strategies within {:g} % of the best on it, and "
      "the best on the last wins",
      fmt::join(names, ", then "), 100.0 * c.tolerance);
}

}  // namespace

scenario::ComparisonSpec DefaultComparison(const scenario::Scenario* s) {
  scenario::ComparisonSpec c;
  c.priority = {"settling_time", "peak_torque", "control_energy"};
  c.tolerance = 0.1;
  if (s != nullptr && s->uncertainty) c.min_success_rate = 90.0;
  return c;
}

namespace {

// The recommendation under `applied`, among the strategies that have a value on `required`
// (every one when it is empty); `task` names the task in the sentence ("" for the common runs).
Recommendation RecommendWith(const VerdictInputs& in, const Verdict& v, Applied applied,
                             const std::string& required, const std::string& task) {
  Recommendation r;
  r.from_scenario = applied.from_scenario;
  r.defaulted = applied.defaulted;
  scenario::ComparisonSpec& c = applied.spec;
  // The ranked axes the scenario computed; the others are named in the notes.
  std::vector<std::string> ranked_keys;
  std::vector<std::pair<size_t, double>> weights;
  std::vector<size_t> priority;
  const auto keep = [&](const std::string& key) -> std::optional<size_t> {
    const auto k = v.AxisIndex(key);
    if (!k)
      r.notes.push_back(fmt::format("'{}' is not computed for this scenario: not ranked", key));
    return k;
  };
  for (const auto& key : c.priority) {
    if (const auto k = keep(key)) {
      priority.push_back(*k);
      ranked_keys.push_back(key);
    }
  }
  for (const auto& [key, w] : c.weights) {
    if (const auto k = keep(key); k && w > 0.0) {
      weights.emplace_back(*k, w);
      ranked_keys.push_back(key);
    }
  }
  // A constraint on an axis the scenario did not compute cannot be checked: it is not applied,
  // and the notes say so (it would otherwise leave every strategy out for a missing study).
  if (c.min_region_fraction && !v.AxisIndex("measured_fraction")) {
    r.notes.push_back("min_region_fraction: no region of attraction was sampled");
    c.min_region_fraction.reset();
  }
  if (c.min_success_rate && !v.AxisIndex("success_rate")) {
    r.notes.push_back(
        "min_success_rate: no run of the robustness study (every simulation on "
        "MuJoCo, or no [uncertainty])");
    c.min_success_rate.reset();
  }
  if (c.sample_time && !v.AxisIndex("max_sample_period")) {
    r.notes.push_back("sample_time: no sampled-data analysis was made");
    c.sample_time.reset();
  }
  r.rule = RuleText(v, c);
  r.applied = c;
  std::vector<size_t> qualify;
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    if (!required.empty() && !ValueOn(v, i, required)) continue;  // not run on these tasks
    if (auto e = Check(in, v, c, ranked_keys, i, required.empty())) {
      r.excluded.push_back(std::move(*e));
    } else {
      qualify.push_back(i);
    }
  }
  std::vector<size_t> ranked_axes = priority;
  for (const auto& [k, w] : weights) ranked_axes.push_back(k);
  if (ranked_axes.empty()) {
    r.notes.push_back("no ranked axis is computed: the first strategy that qualifies is named");
  }
  const auto pick = [&](const std::vector<size_t>& among) {
    if (among.empty()) return Pick{};
    if (ranked_axes.empty()) return Pick{among.front(), {}, 0.0};
    return weights.empty() ? ByPriority(v, priority, c.tolerance, among)
                           : ByWeights(v, weights, among);
  };
  const Pick first = pick(qualify);
  const std::string excluded = ExcludedText(v, r.excluded);
  if (!first.winner) {
    const auto working =
        static_cast<size_t>(std::count_if(v.strategies.begin(), v.strategies.end(),
                                          [](const StrategyScore& x) { return !x.excluded; }));
    const std::string why =
        working == 0 ? std::string("none of the strategies works")
        : working == v.strategies.size()
            ? std::string("every strategy works, but none meets every constraint")
            : fmt::format("{} of the {} strategies work, and none of them meets every constraint",
                          working, v.strategies.size());
    r.sentence = fmt::format("{}o strategy can be recommended: {}{}.",
                             task.empty() ? "N" : "For " + task + ", n", why,
                             excluded.empty() ? "" : " (" + excluded + ")");
    return r;
  }
  r.strategy = first.winner;
  std::vector<size_t> rest = qualify;
  std::erase(rest, *first.winner);
  const Pick second = pick(rest);
  r.runner_up = second.winner;
  const std::string met = ConstraintsMet(in, v, c, *first.winner);
  r.reason = ranked_axes.empty() ? std::string(
                                       "no ranked axis is computed, so it is the first "
                                       "strategy, in the scenario's order, that "
                                       "qualifies")
             : weights.empty() ? PriorityReason(v, priority, c.tolerance, first)
                               : WeightsReason(v, weights, first);
  if (!met.empty()) r.reason += "; " + met;
  if (r.runner_up && !ranked_axes.empty()) r.cost = Cost(v, ranked_axes, *r.strategy, *r.runner_up);
  const std::string against =
      !r.runner_up ? std::string(" No other strategy qualifies.")
      : r.cost.empty()
          ? fmt::format(" The runner-up is {}.", NameOf(v, *r.runner_up))
          : fmt::format(" Against the runner-up {}: {}.", NameOf(v, *r.runner_up), r.cost);
  r.sentence = fmt::format("{}se {}: {}.{}{}", task.empty() ? "U" : "For " + task + ", u",
                           NameOf(v, *r.strategy), r.reason, against,
                           excluded.empty() ? "" : " Left out: " + excluded + ".");
  if (const StrategyScore& w = v.strategies[*r.strategy]; !task.empty() && w.excluded) {
    r.sentence +=
        fmt::format(" It is left out of the regulation recommendation ({}).", *w.excluded);
  }
  return r;
}

}  // namespace

Recommendation Recommend(const VerdictInputs& in, const Verdict& v) {
  return RecommendWith(in, v, ConstraintsOf(in.scenario), "", "");
}

std::optional<Recommendation> RecommendTracking(const VerdictInputs& in, const Verdict& v) {
  if (!v.AxisIndex("tracking_rms")) return std::nullopt;
  // The scenario's constraints, ranked by the tracking axes (weights and priority set aside).
  Applied applied = ConstraintsOf(in.scenario);
  applied.spec.priority = {"tracking_rms", "tracking_peak"};
  if (v.AxisIndex("disturbed_tracking")) applied.spec.priority.push_back("disturbed_tracking");
  applied.spec.weights.clear();
  std::erase(applied.defaulted, std::string("priority"));
  return RecommendWith(in, v, std::move(applied), "tracking_rms", "the tracking tasks");
}

}  // namespace armctl::report
