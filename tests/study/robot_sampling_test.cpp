// The sample-period study on a [robot] (issue 37): T* of each sampled linearised loop and the
// period at which the settling time on the nonlinear chain grows by 10 %. The thesis arm as a
// robot must give the [plant] scenario's T* (two implementations of the arm's linearisation);
// on the Panda, T* is checked by the exact sampled loop's spectral radius on either side of it.

#include <gtest/gtest.h>

#include <string>

#include "armctl/linear/sampled_loop.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/sampling.hpp"
#include "support/robot_scenario.hpp"

namespace armctl::study {
namespace {

using testing::RobotScenario;

constexpr const char* kThesisLoops = R"(
[[controller]]
name = "lqr1"
type = "lqr"
Q = [1e9, 1e9, 1e3, 1e3]
R = [1, 1]

[[controller]]
name = "pp1"
type = "place"
poles = [-20, -20, -5, -5]

[[observer]]
name = "obs"
type = "lqr"
Q = [1e6, 1e6, 1e6, 1e6]
R = [1, 1]

[[simulation]]
name = "nonlinear"
controller = "lqr1"
x0 = [0.5, 0.5, 0, 0]
t_end = 1.5
torque_limit = "none"

[[simulation]]
name = "placed"
controller = "pp1"
x0 = [0.3, -0.1, 0, 0]
t_end = 3
torque_limit = "none"

[[simulation]]
name = "observed"
controller = "lqr1"
observer = "obs"
x0 = [0.2, 0.1, 0, 0]
t_end = 1.5
torque_limit = "none"
)";

TEST(RobotSampling, TheThesisArmAsARobotHasThePlantsSamplePeriods) {
  const scenario::Scenario plant = scenario::ParseScenario(kThesisLoops, "plant.toml");
  const scenario::Scenario robot = RobotScenario("thesis_arm.urdf", kThesisLoops);
  DesignSet a, b;
  const std::vector<SamplingEntry> x = AnalyseSampling(plant, {}, &a);
  const std::vector<SamplingEntry> y = AnalyseSampling(robot, {}, &b);
  ASSERT_EQ(x.size(), 3u);
  ASSERT_EQ(y.size(), 3u);
  for (size_t k = 0; k < x.size(); ++k) {
    SCOPED_TRACE(x[k].name);
    EXPECT_EQ(x[k].name, y[k].name);
    ASSERT_TRUE(x[k].analysis && y[k].analysis);
    ASSERT_TRUE(x[k].analysis->max_stable_sample_time && y[k].analysis->max_stable_sample_time);
    EXPECT_NEAR(*y[k].analysis->max_stable_sample_time, *x[k].analysis->max_stable_sample_time,
                1e-6 * *x[k].analysis->max_stable_sample_time);
  }
  // The degradation on the nonlinear chain, the pair's observer on the held angles: the
  // plant's to its search's tolerance (2e-3 relative).
  ASSERT_EQ(x[1].name, "lqr1+obs");
  for (size_t k = 0; k < x.size(); ++k) {
    SCOPED_TRACE(x[k].name);
    EXPECT_EQ(x[k].simulation, y[k].simulation);
    ASSERT_TRUE(x[k].continuous_settling_time && y[k].continuous_settling_time);
    EXPECT_NEAR(*y[k].continuous_settling_time, *x[k].continuous_settling_time, 1e-3);
    ASSERT_EQ(x[k].degraded_10pct_sample_time.has_value(),
              y[k].degraded_10pct_sample_time.has_value());
    if (x[k].degraded_10pct_sample_time) {
      EXPECT_NEAR(*y[k].degraded_10pct_sample_time, *x[k].degraded_10pct_sample_time,
                  5e-3 * *x[k].degraded_10pct_sample_time);
    }
  }
}

TEST(RobotSampling, ThePandasPeriodIsWhereTheSampledLoopLosesStability) {
  const scenario::Scenario s = RobotScenario("panda.urdf", R"(
[[controller]]
name = "lqr"
type = "lqr"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
Q = [400, 400, 400, 400, 100, 100, 100, 1, 1, 1, 1, 0.1, 0.1, 0.1]
R = [1, 1, 1, 1, 1, 1, 1]
)");
  DesignSet designs;
  const std::vector<SamplingEntry> entries = AnalyseSampling(s, {}, &designs);
  ASSERT_EQ(entries.size(), 1u);
  ASSERT_TRUE(entries[0].analysis && entries[0].analysis->max_stable_sample_time);
  const double T = *entries[0].analysis->max_stable_sample_time;
  const ControllerDesign& c = *designs.FindController("lqr");
  const linear::SampledLoop loop{c.linearization.sys.A, c.linearization.sys.B, *c.K(), {}, {}, {}};
  ASSERT_EQ(loop.A.rows(), 14);
  EXPECT_LT(linear::SampledSpectralRadius(loop, 0.99 * T, 0.0), 1.0);
  EXPECT_GT(linear::SampledSpectralRadius(loop, 1.01 * T, 0.0), 1.0);
  // A computation delay: the sampled loop with the torque held back is the analysis's.
  const std::vector<SamplingEntry> delayed = AnalyseSampling(s, {{}, 0.2 * T, 0}, &designs);
  ASSERT_TRUE(delayed[0].analysis && delayed[0].analysis->max_stable_sample_time);
  const double Td = *delayed[0].analysis->max_stable_sample_time;
  EXPECT_LT(linear::SampledSpectralRadius(loop, 0.99 * Td, std::min(0.2 * T, 0.99 * Td)), 1.0);
  EXPECT_GT(linear::SampledSpectralRadius(loop, 1.01 * Td, std::min(0.2 * T, 1.01 * Td)), 1.0);
}

}  // namespace
}  // namespace armctl::study
