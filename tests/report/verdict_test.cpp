// The verdict: axes, best strategies, the Pareto set and the sentences, against values made by
// hand (where every expected answer is known by construction) and against a real scenario's
// runs re-run one by one.

#include "armctl/report/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/strategies.hpp"
#include "support/test_support.hpp"

namespace armctl::report {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A strategy's runs, made by hand: settling time (nullopt: does not settle), IAE of q1 + q2,
// peak torque and energy, the same from every initial state.
struct Made {
  std::string name;
  std::optional<double> settling;
  double iae, peak, energy;
};

// Common-start runs whose metrics are those given; every run finished and, when it settles,
// ends at the operating point.
study::CommonStartRuns MadeRuns(const std::vector<Made>& made, int starts) {
  study::CommonStartRuns st;
  st.t_end = 2.0;
  for (int k = 0; k < starts; ++k)
    st.initial_states.push_back(model::Vector4d::Constant(0.1 * (k + 1)));
  for (const Made& m : made) {
    auto first = std::make_unique<scenario::SimulationSpec>();
    first->name = m.name;
    first->controller = m.name;
    st.strategies.push_back({m.name, m.name, std::nullopt, first.get()});
    st.specs.push_back(std::move(first));
    for (int k = 0; k < starts; ++k) {
      auto spec = std::make_unique<scenario::SimulationSpec>(*st.specs.back());
      spec->x0 = st.initial_states[static_cast<size_t>(k)];
      study::SimulationRun run;
      run.spec = spec.get();
      run.result.t = Eigen::VectorXd::LinSpaced(3, 0.0, 2.0);
      sim::RunMetrics metrics;
      metrics.norm_settling_time = m.settling;
      metrics.position_settling_time = m.settling;
      metrics.final_position_error = Eigen::Vector2d::Constant(m.settling ? 0.0 : 0.1);
      metrics.states[0].iae = 0.5 * m.iae;
      metrics.states[1].iae = 0.5 * m.iae;
      metrics.peak_torque = Eigen::Vector2d(m.peak, 0.5 * m.peak);
      metrics.control_energy = m.energy;
      metrics.final_error_norm = m.settling ? 0.0 : 1.0;
      run.metrics = metrics;
      st.runs.push_back(std::move(run));
      st.seconds.push_back(0.0);
      st.specs.push_back(std::move(spec));
    }
  }
  return st;
}

size_t IndexOf(const Verdict& v, const std::string& name) {
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    if (v.strategies[i].strategy.name == name) return i;
  }
  ADD_FAILURE() << "no strategy " << name;
  return 0;
}

TEST(VerdictTest, DominatedStrategyIsNotParetoAndTiesAreNotDomination) {
  // fast dominates slow everywhere; twin equals fast; cheap trades settling for effort; never
  // does not settle at all.
  const auto st = MadeRuns({{"fast", 0.5, 1.0, 100.0, 10.0},
                            {"slow", 0.9, 2.0, 150.0, 20.0},
                            {"twin", 0.5, 1.0, 100.0, 10.0},
                            {"cheap", 1.5, 3.0, 20.0, 2.0},
                            {"never", std::nullopt, 9.0, 500.0, 90.0}},
                           2);
  VerdictInputs in;
  in.starts = &st;
  const Verdict v = Compare(in);
  // Only what was computed: no regions, robustness, sampling or designs were given.
  ASSERT_EQ(v.axes.size(), 4u);
  for (const char* absent :
       {"certified_volume", "success_rate", "max_sample_period", "design_seconds", "run_seconds"}) {
    EXPECT_FALSE(v.AxisIndex(absent)) << absent;
  }
  const size_t settling = *v.AxisIndex("settling_time");
  const auto& fast = v.strategies[IndexOf(v, "fast")];
  const auto& slow = v.strategies[IndexOf(v, "slow")];
  const auto& twin = v.strategies[IndexOf(v, "twin")];
  const auto& cheap = v.strategies[IndexOf(v, "cheap")];
  const auto& never = v.strategies[IndexOf(v, "never")];
  EXPECT_TRUE(fast.pareto);
  EXPECT_TRUE(twin.pareto) << "equal on every axis is not dominated";
  EXPECT_TRUE(cheap.pareto);
  EXPECT_FALSE(slow.pareto);
  // A strategy that does not settle does not compete: not in the set, dominated by none.
  EXPECT_FALSE(never.pareto);
  ASSERT_TRUE(never.excluded.has_value());
  EXPECT_EQ(never.excluded->rfind("does not settle from", 0), 0u) << *never.excluded;
  EXPECT_TRUE(never.dominated_by.empty());
  EXPECT_EQ(slow.dominated_by, (std::vector<size_t>{IndexOf(v, "fast"), IndexOf(v, "twin")}));
  // The best settling time is shared by the twins; a run that does not settle is +inf,
  // counted as settling from none of the starts.
  EXPECT_EQ(v.best[settling], (std::vector<size_t>{IndexOf(v, "fast"), IndexOf(v, "twin")}));
  EXPECT_EQ(*never.values[settling], kInf);
  EXPECT_EQ(never.settled_starts, 0);
  EXPECT_EQ(fast.settled_starts, 2);
  EXPECT_EQ(v.best[*v.AxisIndex("peak_torque")], std::vector<size_t>{IndexOf(v, "cheap")});
  EXPECT_DOUBLE_EQ(*cheap.values[*v.AxisIndex("peak_torque")], 20.0);
  EXPECT_DOUBLE_EQ(*slow.values[*v.AxisIndex("iae")], 2.0);
  // The sentences say it from the numbers.
  EXPECT_NE(cheap.summary.find("best on peak torque (20 N m)"), std::string::npos) << cheap.summary;
  EXPECT_NE(never.summary.find("not compared (left out of best and the Pareto set): does not "
                               "settle from"),
            std::string::npos)
      << never.summary;
  EXPECT_NE(slow.summary.find("dominated by fast, twin"), std::string::npos) << slow.summary;
  // "worst" is among the strategies that compete: never's 9 rad s does not count.
  EXPECT_NE(cheap.summary.find("IAE (3 rad s, 3x the best)"), std::string::npos) << cheap.summary;
  // JSON: a value that does not settle is null; the Pareto list is the set.
  const nlohmann::json j = ToJson(v);
  EXPECT_TRUE(j["strategies"]["never"]["values"]["settling_time"].is_null());
  EXPECT_EQ(j["strategies"]["fast"]["values"]["settling_time"], 0.5);
  EXPECT_EQ(j["pareto"], (nlohmann::json{"fast", "twin", "cheap"}));
  EXPECT_EQ(j["best"]["settling_time"], (nlohmann::json{"fast", "twin"}));
  EXPECT_EQ(j["axes"][0]["better"], "lower");
}

// The worst over the starts: a strategy that settles from one start only does not settle.
TEST(VerdictTest, AStrategyIsAsGoodAsItsWorstStart) {
  auto st = MadeRuns({{"a", 0.5, 1.0, 100.0, 10.0}, {"b", 0.7, 1.0, 100.0, 10.0}}, 2);
  st.runs[1].metrics->position_settling_time = std::nullopt;  // "a" from the second start
  st.runs[1].metrics->peak_torque(0) = 300.0;
  VerdictInputs in;
  in.starts = &st;
  const Verdict v = Compare(in);
  EXPECT_EQ(*v.strategies[0].values[*v.AxisIndex("settling_time")], kInf);
  EXPECT_DOUBLE_EQ(*v.strategies[0].values[*v.AxisIndex("peak_torque")], 300.0);
  EXPECT_EQ(v.strategies[0].settled_starts, 1);
  EXPECT_FALSE(v.strategies[0].pareto);
  EXPECT_TRUE(v.strategies[0].excluded.has_value());
  EXPECT_TRUE(v.strategies[1].pareto);
}

// A run's applied torques: 3 samples, joint 1 at `u1` in the middle and `end1` at the end.
void SetTorques(study::SimulationRun* run, double u1, double end1) {
  run->result.u = Eigen::MatrixXd::Zero(3, 2);
  run->result.u(1, 0) = u1;
  run->result.u(2, 0) = end1;
}

// The other reasons not to compete, each named: a run held at the torque limit it was run with
// when it ends (it saturates), one that leaves its model's box; a transient at the limit is
// allowed, and said. The strategies that work make the best and the set.
TEST(VerdictTest, StrategiesThatSaturateOrLeaveTheirBoxDoNotCompete) {
  auto st = MadeRuns({{"ok", 0.9, 2.0, 100.0, 10.0},
                      {"saturates", 0.4, 1.0, 300.0, 30.0},
                      {"leaves", 0.3, 0.5, 80.0, 5.0},
                      {"transient", 0.95, 2.5, 300.0, 40.0}},
                     2);
  for (size_t k = 0; k < 2; ++k) {
    // "saturates" and "transient" ran with a 300 N m limit on joint 1 and reached it; the
    // first is still at it when its runs end.
    for (size_t i : {size_t{1}, size_t{3}}) {
      auto spec = std::make_unique<scenario::SimulationSpec>(*st.runs[2 * i + k].spec);
      spec->options.torque_limit = Eigen::Vector2d(300.0, 500.0);
      st.runs[2 * i + k].spec = spec.get();
      st.specs.push_back(std::move(spec));
    }
    SetTorques(&st.runs[2 + k], 300.0, -300.0);
    SetTorques(&st.runs[6 + k], -300.0, 12.0);
  }
  st.runs[5].metrics->left_box_time = 0.25;  // "leaves", second start
  VerdictInputs in;
  in.starts = &st;
  const Verdict v = Compare(in);
  const auto& ok = v.strategies[IndexOf(v, "ok")];
  const auto& saturates = v.strategies[IndexOf(v, "saturates")];
  const auto& leaves = v.strategies[IndexOf(v, "leaves")];
  const auto& transient = v.strategies[IndexOf(v, "transient")];
  EXPECT_FALSE(ok.excluded.has_value());
  EXPECT_FALSE(transient.excluded.has_value()) << *transient.excluded;
  ASSERT_TRUE(saturates.excluded && leaves.excluded);
  EXPECT_EQ(saturates.exclusion_kind, "saturates");
  EXPECT_NE(saturates.excluded->find("joint 1 at its 300 N m from [0.1, 0.1, 0.1, 0.1]"),
            std::string::npos)
      << *saturates.excluded;
  EXPECT_EQ(leaves.exclusion_kind, "leaves its TS box");
  EXPECT_NE(leaves.excluded->find("leaves its TS box from"), std::string::npos) << *leaves.excluded;
  EXPECT_NE(leaves.excluded->find("at 0.25 s"), std::string::npos) << *leaves.excluded;
  // The transient's time at the limit, from its samples: 1 s (the sample at t = 1 of the grid
  // 0, 1, 2 s held over its interval), said as a cause.
  ASSERT_EQ(transient.causes.size(), 1u);
  EXPECT_NE(transient.causes[0].find("joint 1 is at its torque limit for 1 s"), std::string::npos)
      << transient.causes[0];
  EXPECT_NE(transient.summary.find(transient.causes[0]), std::string::npos);
  // Faster on everything, both would have beaten "ok": they do not, as they do not compete.
  for (size_t k = 0; k < v.axes.size(); ++k) {
    if (v.axes[k].in_pareto) {
      EXPECT_EQ(v.best[k], std::vector<size_t>{IndexOf(v, "ok")}) << v.axes[k].key;
    }
  }
  EXPECT_TRUE(ok.pareto);
  EXPECT_FALSE(saturates.pareto || leaves.pareto || transient.pareto);
  const nlohmann::json j = ToJson(v);
  EXPECT_EQ(j["pareto"], nlohmann::json{"ok"});
  EXPECT_TRUE(j["strategies"]["ok"]["excluded"].is_null());
  EXPECT_EQ(j["strategies"]["leaves"]["excluded"], *leaves.excluded);
  EXPECT_EQ(j["strategies"]["transient"]["limits"]["torque_limit"], nlohmann::json({300.0, 500.0}));
  EXPECT_TRUE(j["strategies"]["ok"]["limits"]["torque_limit"].is_null());
}

// --- The recommendation, on strategies whose numbers are made by hand. ------------------------

struct Recommended {
  std::optional<std::string> strategy, runner_up;
  Recommendation r;
  Verdict v;
};

Recommended RecommendOn(const std::vector<Made>& made, const scenario::Scenario* s) {
  auto st = MadeRuns(made, 1);
  VerdictInputs in;
  in.starts = &st;
  in.scenario = s;
  Recommended out;
  out.v = Compare(in);
  out.r = out.v.recommendation;
  if (out.r.strategy) out.strategy = out.v.strategies[*out.r.strategy].strategy.name;
  if (out.r.runner_up) out.runner_up = out.v.strategies[*out.r.runner_up].strategy.name;
  return out;
}

const std::vector<Made> kFour = {{"a", 0.50, 1.0, 100.0, 10.0},
                                 {"b", 0.54, 1.0, 60.0, 20.0},
                                 {"c", 0.70, 1.0, 30.0, 5.0},
                                 {"d", std::nullopt, 1.0, 10.0, 1.0}};

// The defaults: settling time, then peak torque, then energy, each keeping those within 10 %
// of the best. a and b settle within 10 % of a's 0.50 s (0.54 <= 0.55); of those, b's peak
// torque 60 N m is the least and nothing else is within 10 % of it: b. Without b, a.
TEST(RecommendationTest, DefaultsRankBySettlingThenTorqueWithinTenPercent) {
  const Recommended got = RecommendOn(kFour, nullptr);
  EXPECT_EQ(got.strategy, "b");
  EXPECT_EQ(got.runner_up, "a");
  EXPECT_FALSE(got.r.from_scenario);
  EXPECT_EQ(got.r.applied.priority,
            (std::vector<std::string>{"settling_time", "peak_torque", "control_energy"}));
  ASSERT_EQ(got.r.excluded.size(), 1u);
  EXPECT_EQ(got.v.strategies[got.r.excluded[0].strategy].strategy.name, "d");
  EXPECT_EQ(got.r.excluded[0].kind, "does not settle");
  // The sentence cites the numbers it chose by.
  for (const char* cited : {"Use b:", "settling time 0.54 s", "a's 0.5 s", "60 N m",
                            "Against the runner-up a", "100 N m", "d (does not settle)"}) {
    EXPECT_NE(got.r.sentence.find(cited), std::string::npos) << cited << " in " << got.r.sentence;
  }
  const nlohmann::json j = ToJson(got.v)["recommendation"];
  EXPECT_EQ(j["strategy"], "b");
  EXPECT_EQ(j["runner_up"], "a");
  EXPECT_EQ(j["constraints"]["source"], "defaults");
  EXPECT_TRUE(j["constraints"]["peak_torque"].is_null());
  EXPECT_EQ(j["excluded"].size(), 1u);
  EXPECT_TRUE(j["excluded"].contains("d"));
}

// A zero tolerance is a strict priority order: the fastest wins whatever its torque.
TEST(RecommendationTest, ZeroToleranceIsAStrictOrder) {
  scenario::Scenario s;
  s.comparison = scenario::ComparisonSpec{};
  s.comparison->priority = {"settling_time", "peak_torque"};
  s.comparison->tolerance = 0.0;
  const Recommended got = RecommendOn(kFour, &s);
  EXPECT_EQ(got.strategy, "a");
  EXPECT_EQ(got.runner_up, "b");
  EXPECT_TRUE(got.r.from_scenario);
  EXPECT_TRUE(got.r.defaulted.empty());
}

// A hard constraint leaves out what breaks it, whatever its rank, and says by how much.
TEST(RecommendationTest, AConstraintExcludesWithItsNumbers) {
  scenario::Scenario s;
  s.comparison = scenario::ComparisonSpec{};
  s.comparison->peak_torque = Eigen::Vector2d(80.0, 80.0);
  const Recommended got = RecommendOn(kFour, &s);
  // a (100 N m at joint 1) is out: b is still first; the runner-up is now c.
  EXPECT_EQ(got.strategy, "b");
  EXPECT_EQ(got.runner_up, "c");
  EXPECT_EQ(got.r.defaulted, std::vector<std::string>{"priority"});
  bool found = false;
  for (const auto& e : got.r.excluded) {
    if (got.v.strategies[e.strategy].strategy.name != "a") continue;
    found = true;
    EXPECT_EQ(e.kind, "peak torque above the constraint");
    EXPECT_NE(e.reason.find("peak torque 100 N m at joint 1, above the constraint's 80 N m"),
              std::string::npos)
        << e.reason;
  }
  EXPECT_TRUE(found);
  // Every strategy out: no recommendation, and the sentence says why.
  s.comparison->peak_torque = Eigen::Vector2d(5.0, 5.0);
  const Recommended none = RecommendOn(kFour, &s);
  EXPECT_FALSE(none.strategy.has_value());
  EXPECT_NE(none.r.sentence.find("No strategy can be recommended"), std::string::npos);
  // Those that work are out by the constraint, and the sentence says that, not "none works".
  ASSERT_TRUE(std::any_of(none.v.strategies.begin(), none.v.strategies.end(),
                          [](const StrategyScore& x) { return !x.excluded; }));
  EXPECT_NE(none.r.sentence.find("3 of the 4 strategies work, and none of them meets every "
                                 "constraint"),
            std::string::npos)
      << none.r.sentence;
  EXPECT_TRUE(ToJson(none.v)["recommendation"]["strategy"].is_null());
}

// A strategy whose design failed is not run: left out as such, never recommended, whatever
// values its other axes have.
TEST(RecommendationTest, AStrategyNotRunIsLeftOutAsSuch) {
  auto st = MadeRuns(kFour, 1);
  st.runs[1].skipped = "no design: controller 'b': LMIs infeasible";
  st.runs[1].metrics.reset();
  VerdictInputs in;
  in.starts = &st;
  const Verdict v = Compare(in);
  const Recommendation& r = v.recommendation;
  ASSERT_TRUE(r.strategy.has_value());
  EXPECT_EQ(v.strategies[*r.strategy].strategy.name, "a");
  bool found = false;
  for (const auto& e : r.excluded) {
    if (v.strategies[e.strategy].strategy.name != "b") continue;
    found = true;
    EXPECT_EQ(e.kind, "not run");
    EXPECT_NE(e.reason.find("LMIs infeasible"), std::string::npos) << e.reason;
  }
  EXPECT_TRUE(found);
}

// Weights on an axis where every strategy that qualifies has 0 (and higher is better): each is
// as good as the best there, so the other weights decide.
TEST(RecommendationTest, WeightsOnAnAxisOfZerosLeaveTheOthersToDecide) {
  std::vector<Made> made = kFour;
  auto st = MadeRuns(made, 1);
  VerdictInputs in;
  in.starts = &st;
  std::vector<study::RoaEntry> regions;
  for (const Made& m : made) {
    study::RoaEntry e;
    e.name = m.name;
    e.controller = m.name;
    e.samples.resize(10);
    e.converged = 0;  // measured fraction 0 for all
    regions.push_back(std::move(e));
  }
  in.regions = &regions;
  scenario::Scenario s;
  s.comparison = scenario::ComparisonSpec{};
  s.comparison->weights = {{"control_energy", 1.0}, {"measured_fraction", 1.0}};
  in.scenario = &s;
  const Verdict v = Compare(in);
  ASSERT_TRUE(v.recommendation.strategy.has_value());
  // Energy alone decides among a, b, c (d does not settle): c's 5 is the least.
  EXPECT_EQ(v.strategies[*v.recommendation.strategy].strategy.name, "c");
  EXPECT_NE(v.recommendation.reason.find("score, 2 "), std::string::npos)
      << v.recommendation.reason;
}

// Weights: each axis relative to the best that qualifies. With settling and energy weighted 1
// each: a 1 + 2 = 3, b 1.08 + 4 = 5.08, c 1.4 + 1 = 2.4: c.
TEST(RecommendationTest, WeightsSumValuesRelativeToTheBest) {
  scenario::Scenario s;
  s.comparison = scenario::ComparisonSpec{};
  s.comparison->weights = {{"settling_time", 1.0}, {"control_energy", 1.0}};
  const Recommended got = RecommendOn(kFour, &s);
  EXPECT_EQ(got.strategy, "c");
  EXPECT_EQ(got.runner_up, "a");
  EXPECT_NE(got.r.reason.find("2.4"), std::string::npos) << got.r.reason;
  const nlohmann::json j = ToJson(got.v)["recommendation"];
  EXPECT_EQ(j["weights"]["control_energy"], 1.0);
  EXPECT_FALSE(j.contains("priority"));
}

// A real scenario: the strategies are the simulations' (controller, observer) pairs, each run
// from every controlled simulation's initial state on the nonlinear model; a common run equals
// the same loop run as a simulation of its own.
TEST(VerdictTest, CommonStartsRunEveryStrategyFromEveryInitialState) {
  const scenario::Scenario s = scenario::ParseScenario(R"(
name = "bench"
[plant]
m1 = 2.0
m2 = 1.2
l1 = 0.6
lc1 = 0.3
lc2 = 0.25
I1 = 0.06
I2 = 0.03
d1 = 1.0
d2 = 1.0
[[controller]]
name = "fast"
type = "lqr"
Q = [1e4, 1e4, 10, 10]
R = [1, 1]
[[controller]]
name = "gentle"
type = "lqr"
Q = [10, 10, 1, 1]
R = [1, 1]
[[observer]]
name = "obs"
type = "lqr"
Q = [1e4, 1e4, 1e4, 1e4]
R = [1, 1]
[[simulation]]
name = "a"
plant = "linear"
controller = "fast"
x0 = [0.3, 0.1, 0, 0]
t_end = 1.5
[[simulation]]
name = "b"
controller = "gentle"
x0 = [0.1, -0.2, 0, 0]
t_end = 3.0
[[simulation]]
name = "c"
controller = "fast"
observer = "obs"
x0 = [0.3, 0.1, 0, 0]
t_end = 1.0
[[simulation]]
name = "natural"
x0 = [0.05, 0, 0, 0]
)",
                                                       "verdict test");
  const study::DesignSet designs = study::DesignAll(s);
  const study::CommonStartRuns st = study::RunFromCommonStarts(s, designs, 2);
  ASSERT_EQ(st.strategies.size(), 3u);
  EXPECT_EQ(st.strategies[0].name, "fast");
  EXPECT_EQ(st.strategies[1].name, "gentle");
  EXPECT_EQ(st.strategies[2].name, "fast+obs");
  ASSERT_EQ(st.initial_states.size(), 2u);  // "natural" is not a strategy's run
  EXPECT_EQ(st.t_end, 3.0);
  for (size_t i = 0; i < 3; ++i) {
    for (size_t k = 0; k < 2; ++k) {
      const study::SimulationRun& run = st.At(i, k);
      ASSERT_TRUE(study::Finished(run)) << run.spec->name;
      EXPECT_EQ(run.spec->plant, scenario::PlantKind::kNonlinear);
      EXPECT_EQ(run.spec->x0, st.initial_states[k]);
      EXPECT_DOUBLE_EQ(run.result.t(run.result.t.size() - 1), 3.0);
    }
  }
  // gentle from the first start, as a simulation of its own: the same samples.
  scenario::Scenario alone = s;
  alone.simulations[1].x0 = st.initial_states[0];
  const auto direct = study::RunSimulations(alone, designs, {"b"}, 1);
  ASSERT_EQ(direct.size(), 1u);
  EXPECT_EQ(direct[0].result.x, st.At(1, 0).result.x);
  // The verdict over them: the strong LQR settles faster than the gentle one, with more torque.
  VerdictInputs in;
  in.starts = &st;
  in.designs = &designs;
  const Verdict v = Compare(in);
  const size_t settling = *v.AxisIndex("settling_time"), peak = *v.AxisIndex("peak_torque");
  EXPECT_LT(*v.strategies[0].values[settling], *v.strategies[1].values[settling]);
  EXPECT_GT(*v.strategies[0].values[peak], *v.strategies[1].values[peak]);
  double worst_peak = 0.0;
  for (size_t k = 0; k < 2; ++k) {
    worst_peak = std::max(worst_peak, st.At(0, k).metrics->peak_torque.maxCoeff());
  }
  EXPECT_DOUBLE_EQ(*v.strategies[0].values[peak], worst_peak);
  EXPECT_TRUE(v.AxisIndex("design_seconds"));
  EXPECT_FALSE(v.axes[*v.AxisIndex("design_seconds")].in_pareto);
  // The Pareto set by brute force over the compared axes.
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    bool dominated = false;
    for (size_t j = 0; j < v.strategies.size() && !dominated; ++j) {
      bool no_worse = true, better = false;
      for (size_t k = 0; k < v.axes.size(); ++k) {
        if (!v.axes[k].in_pareto) continue;
        const double a = *v.strategies[j].values[k], b = *v.strategies[i].values[k];
        const bool hi = v.axes[k].higher_is_better;
        no_worse = no_worse && (hi ? a >= b : a <= b);
        better = better || (hi ? a > b : a < b);
      }
      dominated = j != i && no_worse && better;
    }
    EXPECT_EQ(v.strategies[i].pareto, !dominated) << v.strategies[i].strategy.name;
  }
}

// scenarios/mpc_weak_motors.toml: on motors too weak to hold the arm out level, the comparison
// leaves the clipped LQR out (held at its limit from the MPCs' starts, settling only near upright)
// and recommends an MPC of the same weights, which settles from every common start within the
// motors.
TEST(VerdictTest, OnWeakMotorsTheComparisonRecommendsAnMpcOverTheClippedLqr) {
  const scenario::Scenario s = scenario::LoadScenarioFile(std::string(testing::SourceDir()) +
                                                          "/scenarios/mpc_weak_motors.toml");
  const study::DesignSet designs = study::DesignAll(s);
  const study::CommonStartRuns starts = study::RunFromCommonStarts(s, designs, 2);
  VerdictInputs in;
  in.starts = &starts;
  in.designs = &designs;
  in.scenario = &s;
  const Verdict v = Compare(in);
  ASSERT_EQ(v.initial_states.size(), 4u);
  const StrategyScore& lqr = v.strategies[IndexOf(v, "lqr")];
  EXPECT_EQ(lqr.settled_starts, 1);
  ASSERT_TRUE(lqr.excluded.has_value());
  EXPECT_EQ(lqr.exclusion_kind, "saturates") << *lqr.excluded;
  for (const char* mpc : {"mpc", "nmpc"}) {
    const StrategyScore& m = v.strategies[IndexOf(v, mpc)];
    EXPECT_EQ(m.settled_starts, 4) << mpc;
    EXPECT_FALSE(m.excluded.has_value()) << mpc << ": " << m.excluded.value_or("");
  }
  ASSERT_TRUE(v.recommendation.strategy.has_value()) << v.recommendation.sentence;
  EXPECT_EQ(v.strategies[*v.recommendation.strategy].strategy.name, "mpc")
      << v.recommendation.sentence;
}

}  // namespace
}  // namespace armctl::report
