// AnalyseSampling: T* of each linear controller is where the sampled simulation turns from
// decaying to growing (the simulator as the independent check of the spectral radius), pairs
// come from the simulations, and the fuzzy kinds are skipped by name.

#include "armctl/study/sampling.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/closed_loop.hpp"

namespace armctl::study {
namespace {

constexpr const char* kSamplingScenario = R"(
[[controller]]
name = "fast"
type = "place"
poles = [-20, -25, -30, -35]

[[observer]]
name = "obs"
type = "place"
poles = [-60, -70, -80, -90]

[[controller]]
name = "fuzzy"
type = "ts-pdc"
model = "exact"
decay = 0.5

[[simulation]]
name = "run"
plant = "nonlinear"
controller = "fast"
x0 = [0.2, 0.1, 0, 0]
t_end = 1.5

[[simulation]]
name = "observed"
plant = "nonlinear"
controller = "fast"
observer = "obs"
x0 = [0.2, 0.1, 0, 0]
t_end = 1.5
)";

// The largest |x| over the last tenth of a sampled run on the linear plant (infinite when it
// diverged).
double TailAmplitude(const scenario::Scenario& s, const DesignSet& designs,
                     const std::optional<std::string>& observer, double T) {
  scenario::SimulationSpec spec = *s.FindSimulation(observer ? "observed" : "run");
  spec.plant = scenario::PlantKind::kLinear;
  spec.options.t_end = 400.0 * T;
  spec.options.output_dt = T;
  spec.options.state_bound = 1e12;
  spec.options.sampling = sim::Sampling{T, 0.0, {}};
  const BuiltLoop loop = BuildLoop(s.plant,
                                   {spec.plant, 1e-4, designs.FindController("fast"),
                                    observer ? designs.FindObserver(*observer) : nullptr},
                                   nullptr);
  const sim::SimulationResult r = sim::Simulate(loop.View(spec.x0, spec.xhat0), spec.options);
  // A run that grew beyond the state bound has diverged: unbounded.
  if (!r.ok()) return std::numeric_limits<double>::infinity();
  return r.x.bottomRows(r.x.rows() / 10).cwiseAbs().maxCoeff();
}

TEST(SamplingAnalysisTest, TStarSeparatesDecayingFromGrowingSampledRuns) {
  const scenario::Scenario s = scenario::ParseScenario(kSamplingScenario, "sampling test");
  DesignSet designs;
  const std::vector<SamplingEntry> entries = AnalyseSampling(s, {}, &designs);
  ASSERT_EQ(entries.size(), 3u);  // fast, fast+obs, fuzzy
  EXPECT_EQ(entries[0].name, "fast");
  EXPECT_EQ(entries[1].name, "fast+obs");
  EXPECT_EQ(entries[2].name, "fuzzy");
  ASSERT_TRUE(entries[2].analysis.has_value()) << entries[2].skipped.value_or("");
  EXPECT_FALSE(entries[2].certified_scan.empty());
  for (size_t i = 0; i < 2; ++i) {
    const SamplingEntry& e = entries[i];
    ASSERT_TRUE(e.analysis && e.analysis->max_stable_sample_time) << e.name;
    const double t_star = *e.analysis->max_stable_sample_time;
    EXPECT_GT(t_star, 1e-3) << e.name;
    EXPECT_LT(t_star, 0.5) << e.name;
    // 400 periods: below T* the run has decayed, above it it has grown from |x0| = 0.2.
    EXPECT_LT(TailAmplitude(s, designs, e.observer, 0.9 * t_star), 0.2) << e.name;
    EXPECT_GT(TailAmplitude(s, designs, e.observer, 1.1 * t_star), 0.2) << e.name;
    EXPECT_EQ(e.simulation, i == 0 ? "run" : "observed");
  }
}

TEST(SamplingAnalysisTest, BadSelectionsAreInputErrors) {
  const scenario::Scenario s = scenario::ParseScenario(kSamplingScenario, "sampling test");
  DesignSet designs;
  EXPECT_THROW(AnalyseSampling(s, {{"nope"}, std::nullopt, 0}, &designs), std::invalid_argument);
  EXPECT_THROW(AnalyseSampling(s, {{}, -1.0, 0}, &designs), std::invalid_argument);
  const auto only = AnalyseSampling(s, {{"fuzzy"}, std::nullopt, 0}, &designs);
  ASSERT_EQ(only.size(), 1u);
  ASSERT_EQ(designs.controllers.size(), 1u) << "only the selected controller is designed";
  EXPECT_EQ(designs.controllers[0].name, "fuzzy");
}

}  // namespace
}  // namespace armctl::study
