// Linear MPC as a strategy of the studies (scenarios/mpc.toml): its torques within the limits at
// every sample of every run, on the analytic arm and on MuJoCo; the discrete LQR of the same
// weights wherever no limit binds; a soft speed box that the runs keep to within its price; one
// solver count per sample in each run; and runs that share a loop not sharing its plan.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/simulate.hpp"
#include "support/test_support.hpp"

namespace armctl::study {
namespace {

const scenario::Scenario& MpcScenario() {
  static const scenario::Scenario s =
      scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/mpc.toml");
  return s;
}

const DesignSet& MpcDesigns() {
  static const DesignSet d = DesignAll(MpcScenario());
  return d;
}

// The scenario's runs and a copy of each on MuJoCo: every sample's torque within [actuators]'s
// limit (the applied torque is the MPC's own: its QP bounds it, the simulator's clamp is
// not needed), one solve per sample, every solve optimal without the box.
TEST(MpcStrategyTest, TorquesWithinTheLimitAtEverySampleOfEveryRun) {
  scenario::Scenario s = MpcScenario();
  const size_t shipped = s.simulations.size();
  for (size_t i = 0; i < shipped; ++i) {
    scenario::SimulationSpec twin = s.simulations[i];
    twin.name += "_mujoco";
    twin.plant = scenario::PlantKind::kMujoco;
    s.simulations.push_back(twin);
  }
  const DesignSet designs = DesignAll(s);
  const Eigen::Vector2d limit = s.actuators->torque_limit;
  int runs = 0;
  for (const SimulationRun& run : RunSimulations(s, designs)) {
    SCOPED_TRACE(run.spec->name);
    ASSERT_TRUE(Finished(run)) << StatusText(run);
    const bool mpc = run.spec->controller->find("mpc") != std::string::npos;
    if (!mpc) continue;
    ++runs;
    for (Eigen::Index k = 0; k < run.result.u.rows(); ++k) {
      ASSERT_LE(std::abs(run.result.u(k, 0)), limit(0) * (1 + 1e-15)) << "t = " << run.result.t(k);
      ASSERT_LE(std::abs(run.result.u(k, 1)), limit(1) * (1 + 1e-15)) << "t = " << run.result.t(k);
    }
    ASSERT_TRUE(run.result.solver.has_value());
    const sim::SolverReport& q = *run.result.solver;
    // One solve per sample instant of [0, t_end].
    const double T = *MpcScenario().FindController(*run.spec->controller)->sample_time;
    EXPECT_NEAR(static_cast<double>(q.steps), run.spec->options.t_end / T + 1, 1.0);
    EXPECT_EQ(q.steps_stalled, 0);
    if (*run.spec->controller != "mpc_boxed") {
      EXPECT_EQ(q.steps_at_iteration_limit, 0);
      EXPECT_EQ(q.steps_softened, 0);
    }
    // The start saturates: the limits are reached, so the bound is what held the torque.
    EXPECT_NEAR(run.result.u.col(0).cwiseAbs().maxCoeff(), limit(0), 1e-9);
    // And the run settles on the target.
    EXPECT_LT(run.result.x.bottomRows(1).norm(), 1e-3);
  }
  EXPECT_EQ(runs, 6);  // mpc, its boxed form and nmpc, on each plant
}

// From a start where no limit binds, the MPC is the discrete LQR of its weights (its terminal
// cost is the LQR's cost-to-go): the two runs agree to rounding.
TEST(MpcStrategyTest, IsTheDiscreteLqrWhereNoLimitBinds) {
  scenario::Scenario s = MpcScenario();
  s.simulations.resize(2);
  for (auto& run : s.simulations) run.x0 << 0.05, -0.04, 0.0, 0.0;
  const std::vector<SimulationRun> runs = RunSimulations(s, MpcDesigns());
  ASSERT_TRUE(Finished(runs[0]) && Finished(runs[1]));
  ASSERT_EQ(*runs[0].spec->controller, "lqr_100hz");
  ASSERT_EQ(*runs[1].spec->controller, "mpc_100hz");
  const Eigen::MatrixXd& lqr = runs[0].result.u;
  const Eigen::MatrixXd& mpc = runs[1].result.u;
  ASSERT_EQ(lqr.rows(), mpc.rows());
  EXPECT_LT(lqr.cwiseAbs().maxCoeff(), 15.0) << "the start should leave the limits alone";
  EXPECT_LT((lqr - mpc).cwiseAbs().maxCoeff(), 1e-8 * lqr.cwiseAbs().maxCoeff());
  EXPECT_LT((runs[0].result.x - runs[1].result.x).cwiseAbs().maxCoeff(), 1e-9);
}

// The soft box |dq| <= 2 rad/s holds the boxed MPC's speeds near 2 where the same MPC without
// it reaches 3: the box is planned for, within the price of its violation (2 % here).
TEST(MpcStrategyTest, TheSoftSpeedBoxIsPlannedFor) {
  const std::vector<SimulationRun> runs =
      RunSimulations(MpcScenario(), MpcDesigns(), {"mpc_from_the_side", "mpc_boxed_from_the_side"});
  ASSERT_TRUE(Finished(runs[0]) && Finished(runs[1]));
  const double free_speed = runs[0].result.x.rightCols(2).cwiseAbs().maxCoeff();
  const double boxed_speed = runs[1].result.x.rightCols(2).cwiseAbs().maxCoeff();
  EXPECT_GT(free_speed, 3.0);
  EXPECT_LT(boxed_speed, 2.0 * 1.05);
  EXPECT_GT(runs[1].result.solver->steps_softened, 0);
}

// One built loop, two runs: the second's plan does not start from the first's (each run gets its
// own controller), so both runs are the same, sample for sample.
TEST(MpcStrategyTest, RunsSharingALoopDoNotShareAPlan) {
  const scenario::Scenario& s = MpcScenario();
  const ControllerDesign* mpc = MpcDesigns().FindController("mpc_100hz");
  ASSERT_NE(mpc, nullptr);
  LoopRequest request;
  request.controller = mpc;
  const BuiltLoop loop = BuildLoop(s.plant, request, nullptr);
  const sim::SimulationOptions& o = s.FindSimulation("mpc_from_the_side")->options;
  const model::Vector4d x0(1.2, -1.2, 0.0, 0.0);
  const sim::SimulationResult first = sim::Simulate(loop.View(x0, x0), o);
  const sim::SimulationResult second = sim::Simulate(loop.View(x0, x0), o);
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ((first.u - second.u).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(first.solver->steps, second.solver->steps);
  // And it runs at its own period only.
  sim::SimulationOptions continuous = o;
  continuous.DropSampling();
  EXPECT_THROW(sim::Simulate(loop.View(x0, x0), continuous), std::invalid_argument);
}

// Where the MPC settles and the saturated LQR of the same weights does not: a light arm (2.0 and
// 1.2 kg links, 0.05 N m s/rad of friction: scenarios/light_arm.toml's) on motors too weak
// to hold it out level ([6, 1] N m; gravity needs up to 7.9 and 1.5), at 100 Hz. Both laws are the
// same near upright (from 0.05 rad the LQR settles, unsaturated); from the starts named here the
// clipped LQR saturates for the whole run and the arm falls, while the MPC plans within the limits
// and brings it up. (On the thesis arm, damped and on strong motors, the saturated LQR settles from
// every start sampled: docs/mpc.md.)
constexpr const char* kLightArmOnWeakMotors = R"(
[plant]
m1 = 2.0
m2 = 1.2
l1 = 0.30
l2 = 0.25
lc1 = 0.15
lc2 = 0.125
I1 = 0.015
I2 = 0.00625
g = 9.81
d1 = 0.05
d2 = 0.05

[actuators]
torque_limit = [6.0, 1.0]

[[controller]]
name = "lqr"
type = "lqr"
Q = [1e4, 1e4, 1, 1]
R = [1e-4, 1e-4]
sample_time = 0.01

[[controller]]
name = "mpc"
type = "mpc"
sample_time = 0.01
horizon = 30
Q = [1e4, 1e4, 1, 1]
R = [1e-4, 1e-4]
)";

TEST(MpcStrategyTest, SettlesWhereTheSaturatedLqrDoesNot) {
  scenario::Scenario s = scenario::ParseScenario(kLightArmOnWeakMotors, "light_arm_weak.toml");
  const std::vector<Eigen::Vector4d> starts = {{0.340, -0.123, -0.375, -0.060},
                                               {-0.739, 0.992, -3.283, -3.190},
                                               {-0.388, 0.574, -0.019, 1.797}};
  const auto run_spec = [&](const std::string& controller, const Eigen::Vector4d& x0) {
    scenario::SimulationSpec spec;
    spec.name = controller + "_" + std::to_string(s.simulations.size());
    spec.controller = controller;
    spec.x0 = x0;
    spec.options.t_end = 6.0;
    spec.options.torque_limit = s.actuators->torque_limit;
    spec.options.sampling = sim::Sampling{0.01, 0.0, {}};
    s.simulations.push_back(spec);
  };
  for (const Eigen::Vector4d& x0 : starts) {
    run_spec("lqr", x0);
    run_spec("mpc", x0);
  }
  run_spec("lqr", Eigen::Vector4d(0.05, -0.05, 0.0, 0.0));  // the same law near upright
  const std::vector<SimulationRun> runs = RunSimulations(s, DesignAll(s));
  ASSERT_EQ(runs.size(), 2 * starts.size() + 1);
  for (size_t i = 0; i < starts.size(); ++i) {
    SCOPED_TRACE(::testing::Message() << "start " << starts[i].transpose());
    const SimulationRun& lqr = runs[2 * i];
    const SimulationRun& mpc = runs[2 * i + 1];
    ASSERT_TRUE(Finished(lqr) && Finished(mpc));
    EXPECT_GT(lqr.result.x.bottomRows(1).norm(), 0.5) << "the saturated LQR should not settle";
    EXPECT_LT(mpc.result.x.bottomRows(1).norm(), 1e-3) << "the MPC should settle";
    EXPECT_TRUE(mpc.metrics && mpc.metrics->position_settling_time.has_value());
    EXPECT_LE(mpc.result.u.col(0).cwiseAbs().maxCoeff(), 6.0 * (1 + 1e-15));
    EXPECT_LE(mpc.result.u.col(1).cwiseAbs().maxCoeff(), 1.0 * (1 + 1e-15));
  }
  EXPECT_LT(runs.back().result.x.bottomRows(1).norm(), 1e-3) << "the LQR near upright";
}

// The regions study of scenarios/mpc.toml's `only` entries, `samples` random starts in `box`.
std::vector<RoaEntry> MpcRegions(const std::vector<std::string>& only, const Eigen::Vector4d& box,
                                 int samples, DesignSet* designs) {
  scenario::Scenario s = MpcScenario();
  s.roa = scenario::RoaSpec{};
  s.roa->box = box;
  RoaOptions o;
  o.only = only;
  o.samples = samples;
  o.grid = 0;
  return AnalyseRegions(s, o, designs);
}

// The issue's other half, as found (docs/mpc.md, "On the thesis arm, the saturated LQR is as
// good"): under the thesis arm's own motors (80 and 15 N m, where gravity needs at most 40.3
// and 1.8) there is no start from which the MPC settles and the saturated LQR of the same
// weights does not. Over 300 starts of a wide box (measured: 300 of 300 settle under each), the
// LQR's outcome is at least the MPC's at every start, and both settle from nearly all.
TEST(MpcStrategyTest, UnderTheThesisArmsMotorsTheSaturatedLqrSettlesWhereTheMpcDoes) {
  DesignSet designs;
  const std::vector<RoaEntry> entries =
      MpcRegions({"lqr_100hz", "mpc_100hz"}, Eigen::Vector4d(1.8, 1.3, 6.0, 6.0), 300, &designs);
  ASSERT_EQ(entries.size(), 2u);
  const RoaEntry& lqr = entries[0];
  const RoaEntry& mpc = entries[1];
  ASSERT_EQ(lqr.samples.size(), mpc.samples.size());
  for (size_t i = 0; i < lqr.samples.size(); ++i) {
    ASSERT_EQ(lqr.samples[i].x0, mpc.samples[i].x0);
    if (mpc.samples[i].outcome == RoaOutcome::kConverged) {
      EXPECT_EQ(lqr.samples[i].outcome, RoaOutcome::kConverged) << lqr.samples[i].x0.transpose();
    }
  }
  EXPECT_GE(mpc.converged, 285);
  EXPECT_GE(lqr.converged, mpc.converged);
  RecordProperty("lqr_converged", lqr.converged);
  RecordProperty("mpc_converged", mpc.converged);
}

// A run whose solves stopped short of the optimum says so in its status ("ok" alone would hide
// it): mpc_boxed held to one QP iteration a sample, against the same run at its own cap.
TEST(MpcStrategyTest, ARunWithSolvesShortOfTheOptimumSaysSo) {
  scenario::Scenario s = MpcScenario();
  std::erase_if(s.simulations, [](const scenario::SimulationSpec& sim) {
    return sim.controller != std::optional<std::string>("mpc_boxed");
  });
  ASSERT_EQ(s.simulations.size(), 1u);
  const std::vector<SimulationRun> full = RunSimulations(s, DesignAll(s));
  for (auto& c : s.controllers) {
    if (c.name == "mpc_boxed") std::get<scenario::MpcSpec>(c.kind).max_iterations = 1;
  }
  const std::vector<SimulationRun> capped = RunSimulations(s, DesignAll(s));
  ASSERT_TRUE(Finished(full[0]) && Finished(capped[0]));
  ASSERT_TRUE(full[0].result.solver && capped[0].result.solver);
  EXPECT_EQ(full[0].result.solver->steps_at_iteration_limit, 0);
  EXPECT_EQ(StatusText(full[0]).find("QP solves"), std::string::npos) << StatusText(full[0]);
  const sim::SolverReport& q = *capped[0].result.solver;
  const long short_of_optimal = q.steps_at_iteration_limit + q.steps_stalled;
  ASSERT_GT(short_of_optimal, 0);
  EXPECT_NE(StatusText(capped[0]).find(
                fmt::format("{} of {} QP solves not optimal", short_of_optimal, q.steps)),
            std::string::npos)
      << StatusText(capped[0]);
}

// delay = "solve": each torque applies when its solve ends (its measured wall time), so the
// first is not there at t = 0, where without the delay it is; the run stays within the limits,
// its late solves are counted and named in its status, and the arm ends where the undelayed run
// ends to the delay's small effect.
TEST(MpcStrategyTest, TheSolveTimeAsTheDelay) {
  scenario::Scenario s = MpcScenario();
  std::erase_if(s.simulations, [](const scenario::SimulationSpec& sim) {
    return sim.controller != std::optional<std::string>("nmpc_100hz");
  });
  ASSERT_EQ(s.simulations.size(), 1u);
  scenario::SimulationSpec solve = s.simulations[0];
  solve.name += "_solve";
  solve.options.sampling->delay_is_solve_time = true;
  s.simulations.push_back(solve);
  const std::vector<SimulationRun> runs = RunSimulations(s, DesignAll(s));
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_TRUE(Finished(runs[0]) && Finished(runs[1]));
  EXPECT_GT(runs[0].result.u.row(0).norm(), 1.0) << "the undelayed first torque";
  EXPECT_EQ(runs[1].result.u.row(0).norm(), 0.0) << "the delayed first torque is not there yet";
  // Late solves are wall time, which this test does not bound (a sanitiser build's cold solve
  // can exceed the period): they are counted, and the status says so exactly when there are.
  ASSERT_TRUE(runs[1].result.solver.has_value());
  const sim::SolverReport& q = *runs[1].result.solver;
  EXPECT_LE(q.steps_late, q.steps);
  EXPECT_EQ(StatusText(runs[1]).find("longer than the period") != std::string::npos,
            q.steps_late > 0)
      << StatusText(runs[1]);
  const Eigen::Vector2d limit = s.actuators->torque_limit;
  for (Eigen::Index k = 0; k < runs[1].result.u.rows(); ++k) {
    ASSERT_LE(std::abs(runs[1].result.u(k, 0)), limit(0) * (1 + 1e-15));
    ASSERT_LE(std::abs(runs[1].result.u(k, 1)), limit(1) * (1 + 1e-15));
  }
  const Eigen::Index last = runs[0].result.x.rows() - 1;
  EXPECT_LT((runs[1].result.x.row(last) - runs[0].result.x.row(last)).norm(), 1e-2);
}

// The region study of a strategy no simulation runs: its samples run under [actuators]'s motors,
// as its design plans with them. The same outcomes, sample by sample, as under a simulation that
// names those limits; more samples converge on motors without a limit.
TEST(MpcStrategyTest, RegionsOfAStrategyNoSimulationRunsAreUnderTheActuators) {
  const scenario::Scenario bare =
      scenario::ParseScenario(kLightArmOnWeakMotors, "light_arm_weak.toml");
  RoaOptions o;
  o.only = {"lqr"};
  o.samples = 40;
  o.grid = 0;
  const auto regions = [&](const scenario::Scenario& s) {
    DesignSet designs;
    const std::vector<RoaEntry> entries = AnalyseRegions(s, o, &designs);
    EXPECT_EQ(entries.size(), 1u);
    return entries.at(0);
  };
  scenario::Scenario named = bare;
  scenario::SimulationSpec spec;
  spec.name = "lqr_run";
  spec.controller = "lqr";
  spec.options.torque_limit = bare.actuators->torque_limit;
  spec.options.sampling = sim::Sampling{0.01, 0.0, {}};
  named.simulations.push_back(spec);
  scenario::Scenario unlimited = bare;
  unlimited.actuators.reset();

  const RoaEntry under_actuators = regions(bare);
  const RoaEntry under_simulation = regions(named);
  const RoaEntry without_limits = regions(unlimited);
  ASSERT_EQ(under_actuators.samples.size(), under_simulation.samples.size());
  for (size_t i = 0; i < under_actuators.samples.size(); ++i) {
    EXPECT_EQ(under_actuators.samples[i].outcome, under_simulation.samples[i].outcome)
        << under_actuators.samples[i].x0.transpose();
  }
  EXPECT_LT(under_actuators.converged, without_limits.converged);
}

// The regions study of a linear MPC gives its terminal set (of the prediction model) and marks
// each sample its plan certifies; against the argument's own bounds: a sample inside X_f
// (dx' P dx <= c_f) is certified, one past N d + c_f in dx' P dx is not (the plan costs at least
// the LQR's dx' P dx). On the thesis arm at 100 Hz, in a box of the terminal set's scale, the
// certified starts all converge on the arm.
TEST(MpcStrategyTest, TheRegionsStudyMarksTheStartsTheTerminalSetCertifies) {
  DesignSet designs;
  const std::vector<RoaEntry> entries =
      MpcRegions({"mpc_100hz"}, Eigen::Vector4d(0.15, 0.15, 1.0, 1.0), 120, &designs);
  ASSERT_EQ(entries.size(), 1u);
  const RoaEntry& mpc = entries[0];
  ASSERT_TRUE(mpc.terminal_set) << mpc.reason;
  const control::MpcResult& d =
      std::get<control::MpcResult>(designs.FindController("mpc_100hz")->result);
  const control::MpcTerminalSet& t = *mpc.terminal_set;
  int inside = 0, certified = 0;
  for (const RoaSample& sample : mpc.samples) {
    const Eigen::Vector4d dx = sample.x0 - mpc.center;
    const double v = dx.dot(d.P * dx);
    if (v <= t.level) {
      ++inside;
      EXPECT_TRUE(sample.model_certified) << dx.transpose();
    }
    if (v > t.certified_cost) {
      EXPECT_FALSE(sample.model_certified) << dx.transpose();
    }
    if (sample.model_certified) {
      ++certified;
      EXPECT_EQ(sample.outcome, RoaOutcome::kConverged) << dx.transpose();
    }
  }
  EXPECT_EQ(mpc.model_certified, certified);
  EXPECT_EQ(mpc.model_certified_unconverged, 0);
  EXPECT_GE(inside, 10);
  EXPECT_GT(certified, inside);  // beyond X_f
  EXPECT_LT(certified, 120);
  RecordProperty("inside", inside);
  RecordProperty("certified", certified);
}

}  // namespace
}  // namespace armctl::study
