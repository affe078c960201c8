// The comparison and its recommendation on a [robot] (issue 37). The thesis arm as a robot must
// be compared as the 2-link [plant] is (two implementations of the arm and of its runs); on the
// planar 3-link arm, a per-joint peak-torque constraint is checked joint by joint, and what is
// recommended meets every constraint it was given.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "armctl/control/reference.hpp"
#include "armctl/report/verdict.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "support/robot_scenario.hpp"

namespace armctl::report {
namespace {

using testing::RobotScenario;

// Two controllers of the thesis, each run from its own start: the comparison runs both from
// both. thesis_arm.urdf's efforts are [80, 15] N m, the [actuators] of the [plant] form.
const char* const kThesisTables = R"(
[[controller]]
name = "lqr1"
type = "lqr"
Q = [1e9, 1e9, 1e3, 1e3]
R = [1, 1]

[[controller]]
name = "place1"
type = "place"
poles = [-6, -7, -8, -9]

[[simulation]]
name = "a"
plant = "nonlinear"
controller = "lqr1"
x0 = [0.3, 0.2, 0, 0]
t_end = 2
output_dt = 0.01

[[simulation]]
name = "b"
plant = "nonlinear"
controller = "place1"
x0 = [-0.2, 0.4, 0, 0]
t_end = 2
output_dt = 0.01
)";

Verdict Judge(const scenario::Scenario& s, study::CommonStartRuns* starts) {
  const study::DesignSet designs = study::DesignAll(s);
  *starts = study::RunFromCommonStarts(s, designs, 1);
  VerdictInputs in;
  in.starts = starts;
  in.designs = &designs;
  in.scenario = &s;
  return Compare(in);
}

TEST(RobotVerdict, TheThesisArmAsARobotIsComparedAsThePlantIs) {
  const scenario::Scenario plant = scenario::ParseScenario(
      std::string(kThesisTables) + "[actuators]\ntorque_limit = [80, 15]\n", "plant.toml");
  const scenario::Scenario robot = RobotScenario("thesis_arm.urdf", kThesisTables);
  study::CommonStartRuns a_runs, b_runs;
  const Verdict a = Judge(plant, &a_runs), b = Judge(robot, &b_runs);
  ASSERT_EQ(a.initial_states.size(), 2u);
  ASSERT_EQ(a.initial_states, b.initial_states);
  ASSERT_EQ(a.strategies.size(), b.strategies.size());
  ASSERT_EQ(b.strategies[0].torque_limit, Eigen::VectorXd(Eigen::Vector2d(80, 15)));
  for (const char* key : {"settling_time", "iae", "peak_torque", "control_energy"}) {
    SCOPED_TRACE(key);
    const auto ka = a.AxisIndex(key), kb = b.AxisIndex(key);
    ASSERT_TRUE(ka && kb);
    for (size_t i = 0; i < a.strategies.size(); ++i) {
      const auto &x = a.strategies[i].values[*ka], &y = b.strategies[i].values[*kb];
      ASSERT_TRUE(x && y);
      ASSERT_GT(*x, 0.0);
      // Two integrations of two implementations of one arm, each to rel_tol 1e-8 (a settling
      // time is read off the 0.01 s output grid, interpolated: to 1e-4 relative).
      EXPECT_NEAR(*x, *y, 1e-4 * *x) << a.strategies[i].strategy.name;
    }
  }
  for (size_t i = 0; i < a.strategies.size(); ++i) {
    EXPECT_EQ(a.strategies[i].excluded, b.strategies[i].excluded);
    EXPECT_EQ(a.strategies[i].pareto, b.strategies[i].pareto);
  }
  EXPECT_EQ(a.recommendation.strategy, b.recommendation.strategy);
  ASSERT_TRUE(b.recommendation.strategy.has_value());
  EXPECT_NE(b.limits.find("torque limit [80, 15] N m"), std::string::npos) << b.limits;
}

// The planar 3-link arm's lqr and place from one start; the constraint on joint 3 set just
// below the peak of whichever is best without it, so that it is left out naming joint 3.
const char* const kPlanarTables = R"(
[[controller]]
name = "lqr"
type = "lqr"
at = [0.3, 0.4, -0.2]
Q = [100, 100, 100, 1, 1, 1]
R = [1, 1, 1]

[[controller]]
name = "place"
type = "place"
at = [0.3, 0.4, -0.2]
poles = [-4, -5, -6, -7, -8, -9]

[[simulation]]
name = "lqr_run"
controller = "lqr"
x0 = [0.4, 0.3, -0.1, 0, 0, 0]
t_end = 3

[[simulation]]
name = "place_run"
controller = "place"
x0 = [0.4, 0.3, -0.1, 0, 0, 0]
t_end = 3
)";

TEST(RobotVerdict, APerJointPeakTorqueConstraintIsAppliedJointByJoint) {
  const scenario::Scenario free = RobotScenario("planar3.urdf", kPlanarTables);
  study::CommonStartRuns runs;
  const Verdict v = Judge(free, &runs);
  ASSERT_TRUE(v.recommendation.strategy.has_value());
  const size_t first = *v.recommendation.strategy;
  const Eigen::VectorXd peak = runs.At(first, 0).metrics->peak_torque;
  ASSERT_EQ(peak.size(), 3);
  const std::string constraint =
      fmt::format("[comparison]\npeak_torque = [1000, 1000, {}]\n", 0.99 * peak(2));
  const scenario::Scenario tight =
      RobotScenario("planar3.urdf", std::string(kPlanarTables) + constraint);
  ASSERT_EQ(tight.comparison->peak_torque->size(), 3);
  const Verdict w = Judge(tight, &runs);
  bool left_out = false;
  for (const auto& e : w.recommendation.excluded) {
    if (e.strategy != first) continue;
    left_out = true;
    EXPECT_NE(e.reason.find("at joint 3"), std::string::npos) << e.reason;
  }
  EXPECT_TRUE(left_out);
  if (w.recommendation.strategy) {
    const Eigen::VectorXd p = runs.At(*w.recommendation.strategy, 0).metrics->peak_torque;
    EXPECT_TRUE((p.array() <= tight.comparison->peak_torque->array()).all());
  }
  // A number is every joint's; a list has one entry per joint.
  const scenario::Scenario number = RobotScenario(
      "planar3.urdf", std::string(kPlanarTables) + "[comparison]\npeak_torque = 30\n");
  EXPECT_EQ(*number.comparison->peak_torque, Eigen::VectorXd::Constant(3, 30.0));
  try {
    RobotScenario("planar3.urdf",
                  std::string(kPlanarTables) + "[comparison]\npeak_torque = [30, 30]\n");
    ADD_FAILURE() << "two entries accepted for three joints";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("comparison.peak_torque"), std::string::npos) << e.what();
  }
  // No certified region on a robot: its volume cannot rank.
  try {
    RobotScenario("planar3.urdf",
                  std::string(kPlanarTables) + "[comparison]\npriority = [\"certified_volume\"]\n");
    ADD_FAILURE() << "a robot ranked by a certified volume it has not";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("comparison.priority: 'certified_volume'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace armctl::report

namespace armctl::report {
namespace {

// The tracking axes from the scenario's own runs that follow a reference: LQR and computed
// torque on two tasks, passivity on one of them only (so it has no tracking value and is not
// ranked), and a push on each.
TEST(RobotVerdict, TheTrackingAxesAndRecommendationComeFromTheReferenceRuns) {
  const scenario::Scenario s = testing::RobotScenario(
      "thesis_arm.urdf", R"(
[[controller]]
name = "lqr"
type = "lqr"
Q = [100, 100, 1, 1]
R = [1, 1]

[[controller]]
name = "ct"
type = "computed-torque"
natural_frequency = 8
damping_ratio = 1

[[controller]]
name = "passivity"
type = "passivity"
lambda = 8
Kd = [20, 4]
)" + [] {
        std::string runs;
        for (const char* c : {"lqr", "ct", "passivity"}) {
          runs += fmt::format(
              "[[simulation]]\nname = \"{0}_wave\"\ncontroller = \"{0}\"\nsample_time = 1e-3\n"
              "reference = {{ type = \"sinusoid\", amplitude = [0.3, 0.2], frequency = [0.5, 0.8] "
              "}}\nt_end = 3\n\n"
              "[[simulation]]\nname = \"{0}_push\"\ncontroller = \"{0}\"\nsample_time = 1e-3\n"
              "reference = {{ type = \"sinusoid\", amplitude = 0.1, frequency = 0.5 }}\n"
              "disturbance = {{ joint = 2, start = 1, duration = 0.1, torque = 3 }}\nt_end = 3\n\n",
              c);
          if (std::string(c) != "passivity") {
            runs += fmt::format(
                "[[simulation]]\nname = \"{0}_move\"\ncontroller = \"{0}\"\nsample_time = 1e-3\n"
                "reference = {{ type = \"quintic\", to = [0.5, -0.5], duration = 1 }}\nt_end = "
                "2\n\n",
                c);
          }
        }
        return runs;
      }());
  const study::DesignSet designs = study::DesignAll(s);
  const study::CommonStartRuns starts = study::RunFromCommonStarts(s, designs, 1);
  const std::vector<study::SimulationRun> runs = study::RunSimulations(s, designs);
  VerdictInputs in;
  in.starts = &starts;
  in.designs = &designs;
  in.scenario = &s;
  in.runs = &runs;
  const Verdict v = Compare(in);
  const auto rms = v.AxisIndex("tracking_rms"), peak = v.AxisIndex("tracking_peak"),
             disturbed = v.AxisIndex("disturbed_tracking");
  ASSERT_TRUE(rms && peak && disturbed);
  // Each value recomputed from the runs: the largest joint's RMS (peak) of q - q_d on the
  // output grid, the worst over the strategy's undisturbed (disturbed) tasks.
  const auto recomputed = [&](const std::string& controller, bool with_push, bool rms_not_peak) {
    double worst = 0.0;
    for (const study::SimulationRun& r : runs) {
      if (*r.spec->controller != controller || r.spec->disturbances.empty() == with_push) continue;
      Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(2), top = Eigen::ArrayXd::Zero(2);
      for (Eigen::Index k = 0; k < r.result.t.size(); ++k) {
        const Eigen::ArrayXd e = r.result.x.row(k).head(2).transpose().array() -
                                 control::DesiredAt(*r.spec->reference, r.result.t(k)).q.array();
        sum += e.square();
        top = top.max(e.abs());
      }
      const double value = rms_not_peak
                               ? (sum / static_cast<double>(r.result.t.size())).sqrt().maxCoeff()
                               : top.maxCoeff();
      worst = std::max(worst, value);
    }
    return worst;
  };
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    const std::string& name = v.strategies[i].strategy.name;
    SCOPED_TRACE(name);
    const auto& values = v.strategies[i].values;
    if (name == "passivity") {
      EXPECT_FALSE(values[*rms]);  // not run on the quintic task
      EXPECT_FALSE(values[*peak]);
      EXPECT_NEAR(*values[*disturbed], recomputed(name, true, false), 1e-6);
      continue;
    }
    ASSERT_TRUE(values[*rms] && values[*peak]);
    EXPECT_NEAR(*values[*rms], recomputed(name, false, true), 1e-3 * *values[*rms]);
    EXPECT_NEAR(*values[*peak], recomputed(name, false, false), 1e-6);
    EXPECT_NEAR(*values[*disturbed], recomputed(name, true, false), 1e-6);
  }
  // Ranked by tracking error among those run on every task: computed torque over LQR.
  ASSERT_TRUE(v.tracking_recommendation && v.tracking_recommendation->strategy);
  EXPECT_EQ(v.strategies[*v.tracking_recommendation->strategy].strategy.name, "ct");
  EXPECT_EQ(v.strategies[*v.tracking_recommendation->runner_up].strategy.name, "lqr");
  EXPECT_EQ(v.tracking_recommendation->sentence.rfind("For the tracking tasks, use ct: ", 0), 0u)
      << v.tracking_recommendation->sentence;
  const nlohmann::json json = ToJson(v);
  EXPECT_EQ(json["tracking_recommendation"]["strategy"], "ct");
  EXPECT_EQ(json["tracking_recommendation"]["priority"][0], "tracking_rms");
}

}  // namespace
}  // namespace armctl::report
