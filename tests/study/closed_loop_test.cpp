// The study layer: loops assembled from designs behave as the closed-loop algebra says, a run
// whose design failed is skipped with the status that says so, and parallel runs are
// independent of the thread count.

#include "armctl/study/closed_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {
namespace {

// An LQR and a pole placement on the thesis arm, each on the linear plant with and without the
// LQR observer, plus an LQR with no stabilising solution (the arm without gravity and damping
// is two double integrators; Q = 0 leaves their poles on the axis).
constexpr const char* kClosedLoopScenario = R"(
[[controller]]
name = "k_lqr"
type = "lqr"
Q = [100, 100, 1, 1]
R = [0.01, 0.01]

[[controller]]
name = "k_place"
type = "place"
poles = [-4, -5, -6, -7]

[[observer]]
name = "obs"
type = "lqr"
Q = [1e4, 1e4, 1e4, 1e4]
R = [1, 1]

[[simulation]]
name = "lqr_state"
plant = "linear"
controller = "k_lqr"
x0 = [0.2, -0.1, 0.3, 0.0]
t_end = 1.5

[[simulation]]
name = "place_state"
plant = "linear"
controller = "k_place"
x0 = [-0.1, 0.2, 0.0, 0.4]
t_end = 1.5

[[simulation]]
name = "place_observed"
plant = "linear"
controller = "k_place"
observer = "obs"
x0 = [-0.1, 0.2, 0.0, 0.4]
xhat0 = [0.0, 0.0, 0.0, 0.0]
t_end = 1.5
)";

scenario::Scenario TestScenario() {
  return scenario::ParseScenario(kClosedLoopScenario, "study test");
}

// x(t) = expm((A - B K) t) x0: the state-feedback loop on the linear plant, exactly.
TEST(ClosedLoopTest, StateFeedbackOnTheLinearPlantIsTheMatrixExponential) {
  const scenario::Scenario s = TestScenario();
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> runs = RunSimulations(s, designs, {"lqr_state", "place_state"});
  ASSERT_EQ(runs.size(), 2u);
  for (const SimulationRun& run : runs) {
    ASSERT_TRUE(Finished(run)) << run.spec->name << ": " << StatusText(run);
    EXPECT_EQ(StatusOf(run), RunStatus::kOk);
    const ControllerDesign& c = *designs.FindController(*run.spec->controller);
    const Eigen::MatrixXd Acl = c.linearization.sys.A - c.linearization.sys.B * (*c.K());
    const sim::SimulationResult& r = run.result;
    for (Eigen::Index k = 0; k < r.t.size(); k += r.t.size() / 7 + 1) {
      const Eigen::MatrixXd Phi = (Acl * r.t(k)).exp();
      const Eigen::Vector4d expected = Phi * run.spec->x0;
      EXPECT_LT((r.x.row(k).transpose() - expected).norm(), 1e-6 * (1.0 + expected.norm()))
          << run.spec->name << " at t = " << r.t(k);
    }
  }
}

// With an observer the loop is the 8-state system [x; e], e = x - xhat:
// x' = (A - B K) x + B K e, e' = (A - L C) e.
TEST(ClosedLoopTest, ObserverLoopIsTheSeparatedEightStateSystem) {
  const scenario::Scenario s = TestScenario();
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> runs = RunSimulations(s, designs, {"place_observed"});
  ASSERT_EQ(runs.size(), 1u);
  const SimulationRun& run = runs[0];
  ASSERT_TRUE(Finished(run)) << StatusText(run);
  const ControllerDesign& c = *designs.FindController("k_place");
  const ObserverDesign& o = *designs.FindObserver("obs");
  const Eigen::MatrixXd& A = c.linearization.sys.A;
  const Eigen::MatrixXd& B = c.linearization.sys.B;
  const Eigen::MatrixXd& K = *c.K();
  const Eigen::MatrixXd& L = o.luenberger()->L;
  const Eigen::MatrixXd& C = o.linearization.sys.C;
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(8, 8);
  big.topLeftCorner(4, 4) = A - B * K;
  big.topRightCorner(4, 4) = B * K;
  big.bottomRightCorner(4, 4) = A - L * C;
  Eigen::VectorXd z0(8);
  z0 << run.spec->x0, run.spec->x0 - run.spec->xhat0;
  const sim::SimulationResult& r = run.result;
  ASSERT_EQ(r.xhat.rows(), r.t.size());
  for (Eigen::Index k = 0; k < r.t.size(); k += r.t.size() / 7 + 1) {
    const Eigen::VectorXd z = (big * r.t(k)).exp() * z0;
    EXPECT_LT((r.x.row(k).transpose() - z.head(4)).norm(), 1e-6 * (1.0 + z.norm())) << r.t(k);
    const Eigen::VectorXd xhat = z.head(4) - z.tail(4);
    EXPECT_LT((r.xhat.row(k).transpose() - xhat).norm(), 1e-6 * (1.0 + z.norm())) << r.t(k);
  }
}

TEST(ClosedLoopTest, ARunWhoseDesignFailedIsSkippedAsNoDesign) {
  const scenario::Scenario s = scenario::ParseScenario(R"(
[plant]
g = 0
d1 = 0
d2 = 0
[[controller]]
name = "lazy"
type = "lqr"
Q = [0, 0, 0, 0]
R = [1, 1]
[[simulation]]
name = "run"
plant = "nonlinear"
controller = "lazy"
x0 = [0.1, 0, 0, 0]
t_end = 0.5
)",
                                                       "failing design");
  const DesignSet designs = DesignAll(s);
  ASSERT_FALSE(designs.FindController("lazy")->ok());
  const auto missing = MissingDesign(designs, std::string("lazy"), std::nullopt);
  ASSERT_TRUE(missing.has_value());
  EXPECT_NE(missing->find("lazy"), std::string::npos) << *missing;
  const std::vector<SimulationRun> runs = RunSimulations(s, designs);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(StatusOf(runs[0]), RunStatus::kNoDesign);
  EXPECT_STREQ(ToString(StatusOf(runs[0])), "no design");
  EXPECT_FALSE(Finished(runs[0]));
}

TEST(ClosedLoopTest, SimulatorStatusesMapOneToOne) {
  EXPECT_EQ(StatusOf(sim::SimulationStatus::kOk), RunStatus::kOk);
  EXPECT_EQ(StatusOf(sim::SimulationStatus::kDiverged), RunStatus::kDiverged);
  EXPECT_EQ(StatusOf(sim::SimulationStatus::kFailed), RunStatus::kFailed);
  // The spellings are the simulator's own where they overlap (JSON and CSV keep them).
  for (auto status : {sim::SimulationStatus::kOk, sim::SimulationStatus::kDiverged,
                      sim::SimulationStatus::kFailed}) {
    EXPECT_STREQ(ToString(StatusOf(status)), sim::ToString(status));
  }
}

TEST(ClosedLoopTest, RunsDoNotDependOnTheThreadCount) {
  const scenario::Scenario s = TestScenario();
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> one = RunSimulations(s, designs, {}, 1);
  const std::vector<SimulationRun> three = RunSimulations(s, designs, {}, 3);
  ASSERT_EQ(one.size(), three.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].spec->name, three[i].spec->name);
    EXPECT_EQ(one[i].result.x, three[i].result.x) << one[i].spec->name;
    EXPECT_EQ(one[i].result.u, three[i].result.u) << one[i].spec->name;
  }
}

TEST(ParallelForTest, EveryIndexRunsExactlyOnce) {
  for (unsigned threads : {0u, 1u, 2u, 5u}) {
    for (size_t count : {size_t{0}, size_t{1}, size_t{7}, size_t{100}}) {
      std::vector<std::atomic<int>> hits(count);
      ParallelFor(count, threads, [&](size_t i) { hits[i].fetch_add(1); });
      for (size_t i = 0; i < count; ++i) {
        EXPECT_EQ(hits[i].load(), 1) << "index " << i << ", " << threads << " threads";
      }
    }
  }
}

// One bound for every study: beyond it a request is refused, not attempted until the machine
// runs out of threads.
TEST(ParallelForTest, MoreThreadsThanTheBoundAreRefused) {
  int runs = 0;
  EXPECT_THROW(ParallelFor(3, kMaxThreads + 1, [&](size_t) { ++runs; }), std::invalid_argument);
  EXPECT_EQ(runs, 0);
  std::vector<std::atomic<int>> hits(3);
  ParallelFor(3, kMaxThreads, [&](size_t i) { hits[i].fetch_add(1); });
  for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
}

TEST(UprightConfigurationTest, IsTheOperatingPointTheLinearDesignsUse) {
  const scenario::Scenario s = TestScenario();
  const DesignSet designs = DesignAll(s);
  // Upright is an equilibrium with zero input: gravity has no moment there.
  EXPECT_EQ(designs.FindController("k_lqr")->linearization.u0.norm(), 0.0);
  EXPECT_EQ(designs.FindController("k_lqr")->linearization.x0.head<2>(), UprightConfiguration());
}

}  // namespace
}  // namespace armctl::study
