// MPC on a [robot] and tracking MPC (scenarios/mpc_tracking.toml: the thesis arm written as
// arms/thesis_arm.urdf, 100 Hz): the chain's MPC plans as the 2-link arm's closed form does;
// linearised along a reference held at its target it is the MPC about that target; following
// references it keeps to the file's efforts at every sample, solves once per sample, and tracks
// where the LQR of the same weights (designed for regulation) and computed torque do not.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "armctl/control/mpc.hpp"
#include "armctl/control/mpc_terminal_set.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/mpc_chain_controller.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/simulate.hpp"
#include "support/robot_scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::study {
namespace {

const scenario::Scenario& TrackingScenario() {
  static const scenario::Scenario s = scenario::LoadScenarioFile(
      std::filesystem::path(testing::SourceDir()) / "scenarios/mpc_tracking.toml");
  return s;
}

const DesignSet& TrackingDesigns() {
  static const DesignSet d = DesignAll(TrackingScenario());
  return d;
}

const std::vector<SimulationRun>& TrackingRuns() {
  static const std::vector<SimulationRun> r = RunSimulations(TrackingScenario(), TrackingDesigns());
  return r;
}

const SimulationRun& TrackingRun(const std::string& name) {
  for (const SimulationRun& r : TrackingRuns()) {
    if (r.spec->name == name) return r;
  }
  throw std::invalid_argument(name);
}

const control::MpcResult& LinearMpc() {
  return std::get<control::MpcResult>(TrackingDesigns().FindController("mpc")->result);
}

// The same MPC designed on the 2-link [plant] of the thesis (the closed-form model).
const control::MpcResult& TwoLinkMpc() {
  static const ControllerDesign d = [] {
    const scenario::Scenario thesis = scenario::LoadScenarioFile(
        std::filesystem::path(testing::SourceDir()) / "scenarios/thesis.toml");
    return DesignController(thesis.plant, *TrackingScenario().FindController("mpc"));
  }();
  return std::get<control::MpcResult>(d.result);
}

// Seeded states about upright within the joints' reach: |q| <= 1 rad, |dq| <= 3 rad/s.
std::vector<Eigen::VectorXd> SeededStates(int count) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd x(4);
    x << unit(rng), unit(rng), 3.0 * unit(rng), 3.0 * unit(rng);
    out.push_back(x);
  }
  return out;
}

// The MPC designed on the chain (its linearisation by the chain's exact derivatives) and on the
// 2-link [plant] of the thesis (the closed-form model) are one controller: at 100 states, most
// at a torque limit, the first torques agree to 1e-9 N m (measured: 3e-13).
TEST(MpcTrackingTest, TheThesisArmAsAChainPlansAsTheTwoLinkArm) {
  const control::MpcResult& a = TwoLinkMpc();
  const control::MpcResult& b = LinearMpc();
  control::MpcController on_plant(a);
  control::MpcController on_chain(b);
  Eigen::VectorXd ua(2), ub(2);
  int limited = 0;
  for (const Eigen::VectorXd& x : SeededStates(100)) {
    on_plant.Step(x, ua);
    on_chain.Step(x, ub);
    EXPECT_LT((ua - ub).cwiseAbs().maxCoeff(), 1e-9) << x.transpose();
    if (std::abs(ua(0)) > 80.0 - 1e-9 || std::abs(ua(1)) > 15.0 - 1e-9) ++limited;
  }
  EXPECT_GT(limited, 50);  // the limits are what the two plan around
}

// The robot regions study marks the starts the terminal set certifies as the 2-link design
// does: the same X_f (to 1e-9) and, at every sample and at states about X_f's boundary, the
// same verdict from the other model's MPC.
TEST(MpcTrackingTest, TheRobotRegionsMarkWhatTheTwoLinkTerminalSetCertifies) {
  const control::MpcResult& a = TwoLinkMpc();
  const control::MpcResult& b = LinearMpc();
  ASSERT_TRUE(a.ok() && b.ok());
  const control::MpcTerminalSet ta = control::TerminalSetOf(a), tb = control::TerminalSetOf(b);
  EXPECT_NEAR(tb.level, ta.level, 1e-9 * ta.level);
  EXPECT_NEAR(tb.certified_cost, ta.certified_cost, 1e-9 * ta.certified_cost);
  EXPECT_EQ(tb.limited_by, ta.limited_by);
  RoaOptions o;
  o.only = {"mpc"};
  o.samples = 60;
  const std::vector<RobotRegion> regions =
      SampleRobotRegions(TrackingScenario(), o, TrackingDesigns());
  ASSERT_EQ(regions.size(), 1u);
  const RobotRegion& r = regions[0];
  ASSERT_TRUE(r.terminal_set);
  int certified = 0;
  for (const RobotRegionSample& sample : r.samples) {
    EXPECT_EQ(sample.model_certified, control::TerminalSetCertifies(a, ta, sample.x0))
        << sample.x0.transpose();
    certified += sample.model_certified;
  }
  EXPECT_EQ(r.model_certified, certified);
  // About X_f's boundary, where the verdict changes: inside it both certify.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  int inside = 0;
  for (int i = 0; i < 40; ++i) {
    Eigen::Vector4d z(normal(rng), normal(rng), normal(rng), normal(rng));
    const Eigen::Vector4d dx = a.P.llt().matrixU().solve(z);
    const double scale = (i % 2 == 0 ? 0.9 : 1.2) * ta.level / dx.dot(a.P * dx);
    const Eigen::Vector4d x = a.x0 + std::sqrt(scale) * dx;
    const bool on_plant = control::TerminalSetCertifies(a, ta, x);
    EXPECT_EQ(control::TerminalSetCertifies(b, tb, x), on_plant) << x.transpose();
    if (i % 2 == 0) {
      EXPECT_TRUE(on_plant) << x.transpose();
      ++inside;
    }
  }
  EXPECT_EQ(inside, 20);
}

// Linearised along a reference held at its target, the time-varying MPC's model is the ZOH
// model there up to RK4's error (4 substeps of 2.5 ms): its torques are the MPC's about the
// target to 1e-5 of the motors' limits (measured: 6.5e-7), over a run of 100 samples from each
// of 10 states.
TEST(MpcTrackingTest, AlongAReferenceAtRestIsTheMpcAboutItsTarget) {
  const control::MpcResult& mpc = LinearMpc();
  const model::SerialChain& arm = *TrackingDesigns().FindController("mpc")->chain;
  const control::NmpcResult along = control::AlongTheReference(mpc, arm, 0.01);
  ASSERT_TRUE(along.ok());
  const Eigen::Vector2d limit(80.0, 15.0);
  double worst = 0.0;
  for (const Eigen::VectorXd& x0 : SeededStates(10)) {
    control::MpcController regulating(mpc);
    control::NmpcController tracking(along);
    Eigen::VectorXd u(2);
    Eigen::VectorXd x = x0;
    for (int k = 0; k < 100; ++k) {
      regulating.Step(x, u);
      const Eigen::VectorXd& v = tracking.Step(x);
      worst = std::max(worst, ((u - v).array() / limit.array()).abs().maxCoeff());
      // The state moves on the ZOH model under the MPC's torque: a run's states.
      x = mpc.x0 + mpc.A * (x - mpc.x0) + mpc.B * (u - mpc.u0);
    }
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(worst, 0.0);  // two models, not one computation twice
}

// A run's controller as the run made it: the design's on its chain, following the run's
// reference.
std::unique_ptr<MpcChainController> ControllerOfRun(const DesignSet& designs,
                                                    const SimulationRun& run) {
  const ControllerDesign& c = *designs.FindController(*run.spec->controller);
  if (const auto* mpc = std::get_if<control::MpcResult>(&c.result)) {
    return std::make_unique<MpcChainController>(*mpc, *c.chain, *c.sample_time,
                                                run.spec->reference);
  }
  return std::make_unique<MpcChainController>(std::get<control::NmpcResult>(c.result),
                                              run.spec->reference);
}

// The output rows at a run's sample instants (the 10 ms period on its 1 ms grid): there the
// state is the one the controller read, and the torque the one it then computed.
std::vector<Eigen::Index> SampleRows(const SimulationRun& run) {
  const double T = run.spec->options.sampling->sample_time;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index k = 0; k < run.result.t.size(); ++k) {
    const double instants = run.result.t(k) / T;
    if (std::abs(instants - std::round(instants)) < 1e-9) rows.push_back(k);
  }
  EXPECT_EQ(static_cast<double>(rows.size()), std::floor(run.spec->options.t_end / T) + 1);
  return rows;
}

// Every MPC run of the scenario: the controller's own torques, replayed on the run's states at
// its samples, are the torques the run applied, so that the
// simulator's clamp did nothing, and are within the file's efforts; one solve per sample
// instant of [0, t_end] (and one where the last rounds past it), each optimal.
TEST(MpcTrackingTest, RunsKeepToTheEffortsAndSolveOncePerSample) {
  const Eigen::VectorXd limit = *TrackingScenario().robot->efforts();
  int runs = 0;
  for (const SimulationRun& run : TrackingRuns()) {
    SCOPED_TRACE(run.spec->name);
    ASSERT_TRUE(Finished(run)) << StatusText(run);
    if (run.spec->controller->find("mpc") == std::string::npos) {
      EXPECT_FALSE(run.result.solver.has_value());
      continue;
    }
    ++runs;
    const std::unique_ptr<MpcChainController> replay = ControllerOfRun(TrackingDesigns(), run);
    Eigen::VectorXd u(2), w, x;
    for (const Eigen::Index k : SampleRows(run)) {
      x = run.result.x.row(k).transpose();
      replay->Torque(run.result.t(k), x, w, u);
      ASSERT_LT((u - run.result.u.row(k).transpose()).cwiseAbs().maxCoeff(), 1e-9)
          << "t = " << run.result.t(k);
      for (Eigen::Index i = 0; i < 2; ++i) {
        ASSERT_LE(std::abs(u(i)), limit(i) * (1 + 1e-15)) << "t = " << run.result.t(k);
      }
    }
    ASSERT_TRUE(run.result.solver.has_value());
    const sim::SolverReport& q = *run.result.solver;
    EXPECT_NEAR(static_cast<double>(q.steps), 301.0, 1.0);  // t = 0, 0.01, ..., 3
    EXPECT_EQ(q.steps_at_iteration_limit, 0);
    EXPECT_EQ(q.steps_stalled, 0);
  }
  EXPECT_EQ(runs, 8);
}

// The slow move limits no motor: the MPCs, with the reference ahead and its inverse dynamics as
// feed-forward, follow it to 1e-3 rad, ten times closer than computed torque (its error
// dynamics at 8 rad/s lag the move) and a hundred times closer than the LQR of the same weights,
// which follows in its error coordinates with upright's holding torque only. On the fast move
// every controller saturates, and the MPCs, which plan within the limits, have the least RMS
// error.
TEST(MpcTrackingTest, TracksWhereTheRegulatorsDoNot) {
  const auto rms = [](const std::string& name) {
    const SimulationRun& r = TrackingRun(name);
    EXPECT_TRUE(r.metrics.has_value()) << name;
    return r.metrics ? r.metrics->rms_tracking_error.maxCoeff() : 0.0;
  };
  const auto peak = [](const std::string& name) {
    return TrackingRun(name).metrics->peak_tracking_error.maxCoeff();
  };
  for (const char* mpc : {"mpc", "nmpc"}) {
    SCOPED_TRACE(mpc);
    const std::string slow = fmt::format("{}_slow", mpc), fast = fmt::format("{}_fast", mpc);
    EXPECT_LT(peak(slow), 1e-3);
    EXPECT_LT(10.0 * peak(slow), peak("ct_slow"));
    EXPECT_LT(100.0 * peak(slow), peak("lqr_slow"));
    EXPECT_GT(TrackingRun(fast).metrics->saturation_fraction, 0.05);
    EXPECT_LT(rms(fast), rms("ct_fast"));
    EXPECT_LT(rms(fast), rms("lqr_fast"));
  }
}

// On the slow move no limit binds: along the reference or along its own plan, the two MPCs make
// one run (their states within 1e-6 of each other at every output sample).
TEST(MpcTrackingTest, AlongTheReferenceOrAlongItsPlanTheSlowMoveIsOneRun) {
  const sim::SimulationResult& a = TrackingRun("mpc_slow").result;
  const sim::SimulationResult& b = TrackingRun("nmpc_slow").result;
  ASSERT_EQ(a.x.rows(), b.x.rows());
  EXPECT_LT((a.x - b.x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT((a.x - b.x).cwiseAbs().maxCoeff(), 0.0);  // two controllers, not one twice
}

// The thesis arm as a robot with one controller "c" of `type` (the scenario's weights at
// 100 Hz, N = 20, and `controller_keys`) and one run "s" of it with `run_keys` (and any tables
// after them).
scenario::Scenario OneRunOnTheThesisArm(const char* type, const std::string& controller_keys,
                                        const std::string& run_keys) {
  return testing::RobotScenario(
      "thesis_arm.urdf",
      fmt::format("[[controller]]\nname = \"c\"\ntype = \"{}\"\nat = [0, 0]\nQ = [100, 100, 1, "
                  "1]\nR = [0.01, 0.01]\nsample_time = 0.01\nhorizon = 20\n{}\n[[simulation]]\n"
                  "name = \"s\"\ncontroller = \"c\"\nsample_time = 0.01\n{}",
                  type, controller_keys, run_keys));
}

// An NMPC started at 500 rad/s: its prediction along the held state leaves the doubles at one
// sample. The run goes on (that sample's torque is the target's, within the limits), and its
// status says that a solve was not made, instead of the run failing on the model's NaN.
TEST(MpcTrackingTest, AnNmpcWhosePredictionOverflowsSaysSoAndRunsOn) {
  const scenario::Scenario s = OneRunOnTheThesisArm("nmpc", "", "x0 = [0, 0, 0, 500]\nt_end = 1\n");
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> runs = RunSimulations(s, designs);
  ASSERT_EQ(runs.size(), 1u);
  const SimulationRun& run = runs[0];
  ASSERT_TRUE(Finished(run)) << run.result.message;
  ASSERT_TRUE(run.result.solver.has_value());
  EXPECT_GE(run.result.solver->steps_stalled, 1);
  EXPECT_NE(StatusText(run).find("QP solves not optimal"), std::string::npos) << StatusText(run);
  EXPECT_TRUE(run.result.u.allFinite());
  // The controller's own torques (not the simulator's clamp), replayed on the run's states: the
  // run's, within the efforts, the unsolved sample's included.
  const std::unique_ptr<MpcChainController> replay = ControllerOfRun(designs, run);
  Eigen::VectorXd u(2), w, x;
  for (const Eigen::Index k : SampleRows(run)) {
    x = run.result.x.row(k).transpose();
    replay->Torque(run.result.t(k), x, w, u);
    ASSERT_LT((u - run.result.u.row(k).transpose()).cwiseAbs().maxCoeff(), 1e-9);
    ASSERT_LE(std::abs(u(0)), 80.0);
    ASSERT_LE(std::abs(u(1)), 15.0);
  }
}

// The robustness study counts the runs whose QP solves ended short of the optimum: an MPC
// allowed one iteration per sample on the fast move stops short on every arm.
TEST(MpcTrackingTest, RobustnessCountsTheRunsWithSolvesShortOfTheOptimum) {
  const scenario::Scenario s = OneRunOnTheThesisArm(
      "mpc", "max_iterations = 1\n",
      "reference = { type = \"quintic\", to = [1.5, -1.5], duration = 0.5 }\nt_end = 1\n"
      "[uncertainty]\nsamples = 3\nlink2.mass = { rel = 0.1 }\n");
  const DesignSet designs = DesignAll(s);
  RobustnessOptions o;
  o.worst_case_runs = 0;
  const RobustnessStudy study = AnalyseRobustness(s, designs, o);
  ASSERT_EQ(study.entries.size(), 1u);
  const RobustnessEntry& e = study.entries[0];
  ASSERT_EQ(e.samples.size(), 3u);
  EXPECT_EQ(e.runs_not_optimal, 3);
  for (const RobustnessSample& sample : e.samples) EXPECT_GT(sample.solves_not_optimal, 0);
}

// On a robot too, delay = "solve" applies each sample's torque after its measured solve: none at
// t = 0, the first by the next sample whatever the wall time; late solves counted, and named
// in the status exactly when there are (wall time, which a test does not bound).
TEST(MpcTrackingTest, TheSolveTimeAsTheDelayOnARobot) {
  const scenario::Scenario s =
      OneRunOnTheThesisArm("mpc", "", "delay = \"solve\"\nx0 = [0.8, -0.8, 0, 0]\nt_end = 1\n");
  ASSERT_TRUE(s.simulations[0].options.sampling->delay_is_solve_time);
  const std::vector<SimulationRun> runs = RunSimulations(s, DesignAll(s));
  const SimulationRun& run = runs[0];
  ASSERT_TRUE(Finished(run)) << run.result.message;
  ASSERT_DOUBLE_EQ(run.result.t(10), 0.01);
  EXPECT_EQ(run.result.u.row(0).norm(), 0.0) << "the first torque is not there yet";
  EXPECT_GT(run.result.u.row(10).norm(), 1.0) << "it is by the next sample";
  ASSERT_TRUE(run.result.solver.has_value());
  const sim::SolverReport& q = *run.result.solver;
  EXPECT_LE(q.steps_late, q.steps);
  EXPECT_EQ(StatusText(run).find("longer than the period") != std::string::npos, q.steps_late > 0)
      << StatusText(run);
}

}  // namespace
}  // namespace armctl::study
