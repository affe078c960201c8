// PD plus gravity as a strategy of the studies: it runs on every plant, its region of
// attraction is the energy certificate's and every sampled run keeps it, its largest stable
// sample period by the linearised loop's spectral radius is where the sampled nonlinear arm
// stops converging, and it exports and reports like the other kinds.

#include <gtest/gtest.h>

#include <cmath>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {
namespace {

// A target away from upright (the law holds any q*), from a start 1 rad away on each joint.
constexpr const char* kPdScenario = R"(
[[controller]]
name = "pd"
type = "pd-gravity"
at = [0.4, -0.3]
kp = [90, 40]
kd = [25, 1]

[[simulation]]
name = "analytic"
plant = "nonlinear"
controller = "pd"
x0 = [1.4, 0.7, 0, 0]
t_end = 4.0

[[simulation]]
name = "multibody"
plant = "mujoco"
controller = "pd"
x0 = [1.4, 0.7, 0, 0]
t_end = 4.0

[roa]
box = [1.2, 1.2, 4.0, 4.0]
)";

const scenario::Scenario& PdScenario() {
  static const scenario::Scenario s = scenario::ParseScenario(kPdScenario, "pd.toml");
  return s;
}

TEST(PdGravityStrategyTest, ReachesItsTargetOnTheModelAndOnMujoco) {
  const DesignSet designs = DesignAll(PdScenario());
  const ControllerDesign& c = *designs.FindController("pd");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_TRUE(c.stable);
  EXPECT_STREQ(c.type(), "pd-gravity");
  const model::Vector4d target(0.4, -0.3, 0.0, 0.0);
  EXPECT_EQ(c.operating_point(), target);
  const std::vector<SimulationRun> runs = RunSimulations(PdScenario(), designs);
  ASSERT_EQ(runs.size(), 2u);
  for (const SimulationRun& run : runs) {
    ASSERT_TRUE(Finished(run)) << run.spec->name << ": " << StatusText(run);
    EXPECT_TRUE(RunSucceeded(run)) << run.spec->name;
    const Eigen::Index last = run.result.t.size() - 1;
    EXPECT_LT((run.result.x.row(last).transpose() - target).norm(), 1e-3) << run.spec->name;
  }
  // MuJoCo's multibody arm, a second implementation of the dynamics, follows the same path.
  const Eigen::Index n = std::min(runs[0].result.t.size(), runs[1].result.t.size());
  const double gap =
      (runs[0].result.x.topRows(n) - runs[1].result.x.topRows(n)).cwiseAbs().maxCoeff();
  EXPECT_LT(gap, 1e-2) << "largest state difference between the analytic and MuJoCo runs";
}

TEST(PdGravityStrategyTest, RegionIsTheWholeBoxAndEveryRunKeepsTheEnergyCertificate) {
  DesignSet designs;
  RoaOptions o;
  o.samples = 60;
  o.grid = 5;
  o.t_end = 6.0;
  const std::vector<RoaEntry> entries = AnalyseRegions(PdScenario(), o, &designs);
  ASSERT_EQ(entries.size(), 1u);
  const RoaEntry& e = entries[0];
  ASSERT_TRUE(e.certified.has_value()) << e.reason;
  ASSERT_TRUE(e.certified->energy.has_value());
  EXPECT_TRUE(e.certified->energy->whole_box);
  EXPECT_DOUBLE_EQ(e.certified->Volume(), 16.0 * e.certified_box.prod());
  EXPECT_EQ(e.center, model::Vector4d(0.4, -0.3, 0.0, 0.0));
  ASSERT_EQ(e.samples.size(), 85u);
  for (const RoaSample& sample : e.samples) {
    EXPECT_TRUE(sample.inside_certified) << sample.x0.transpose();
    EXPECT_TRUE(sample.kept_certificate) << "V rose along the run from " << sample.x0.transpose();
  }
  EXPECT_EQ(e.converged, 85);
  EXPECT_EQ(e.certified_violations, 0);
}

TEST(PdGravityStrategyTest, LargestStablePeriodIsWhereTheSampledArmStopsConverging) {
  DesignSet designs;
  SamplingOptions o;
  const std::vector<SamplingEntry> entries = AnalyseSampling(PdScenario(), o, &designs);
  ASSERT_FALSE(entries.empty());
  const SamplingEntry& e = entries[0];
  ASSERT_TRUE(e.analysis.has_value()) << e.skipped.value_or("");
  ASSERT_TRUE(e.analysis->max_stable_sample_time.has_value());
  const double T = *e.analysis->max_stable_sample_time;
  // The sampled nonlinear arm from a small step (where the linearisation rules): converges at
  // 0.8 T*, not at 1.25 T*.
  scenario::Scenario small = PdScenario();
  small.simulations.resize(1);
  small.simulations[0].x0 = model::Vector4d(0.41, -0.29, 0.0, 0.0);
  small.simulations[0].options.t_end = 40.0 * T + 2.0;
  const std::vector<PeriodStudy> studies = RunAtSamplePeriods(small, designs, {0.8 * T, 1.25 * T});
  ASSERT_EQ(studies.size(), 1u);
  ASSERT_EQ(studies[0].sampled.size(), 2u);
  EXPECT_EQ(studies[0].sampled[0].status, RunStatus::kOk);
  EXPECT_TRUE(studies[0].sampled[0].settling_time.has_value()) << "0.8 T* did not settle";
  EXPECT_FALSE(studies[0].sampled[1].status == RunStatus::kOk &&
               studies[0].sampled[1].settling_time.has_value())
      << "1.25 T* (T* = " << T << " s) settled";
}

}  // namespace
}  // namespace armctl::study
