// The robustness study: sampled arms follow their distribution and depend on (seed, index)
// only; a zero-width uncertainty is the nominal run exactly; the linear plant is the sampled
// arm's own linearisation; results do not depend on the thread count.

#include "armctl/study/robustness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {
namespace {

constexpr const char* kRuns = R"(
[[controller]]
name = "k"
type = "lqr"
Q = [1e4, 1e4, 1e2, 1e2]
R = [1, 1]

[[observer]]
name = "obs"
type = "lqr"
Q = [1e6, 1e6, 1e6, 1e6]
R = [1, 1]

[[simulation]]
name = "nonlinear"
plant = "nonlinear"
controller = "k"
x0 = [0.4, -0.3, 0.0, 0.0]
t_end = 2.0

[[simulation]]
name = "observed"
plant = "nonlinear"
controller = "k"
observer = "obs"
x0 = [0.4, -0.3, 0.0, 0.0]
t_end = 2.0

[[simulation]]
name = "linear"
plant = "linear"
controller = "k"
x0 = [0.4, -0.3, 0.0, 0.0]
t_end = 2.0
)";

scenario::Scenario WithUncertainty(const std::string& table) {
  return scenario::ParseScenario(std::string(kRuns) + "\n[uncertainty]\n" + table, "r.toml");
}

TEST(RobustnessTest, SamplesFollowTheirDistributionAndDependOnSeedAndIndexOnly) {
  const scenario::Scenario s = WithUncertainty(
      "m1 = { min = 20.0, max = 30.0 }\nd2 = { min = 1.0, max = 9.0 }\n"
      "distribution = \"uniform\"\n");
  const scenario::UncertaintySpec& u = *s.uncertainty;
  const int n = 20000;
  std::vector<double> m1, d2;
  for (int i = 0; i < n; ++i) {
    const std::vector<double> v = SampleParameters(u, 5, i);
    ASSERT_EQ(v.size(), 2u);
    ASSERT_GE(v[0], 20.0);
    ASSERT_LE(v[0], 30.0);
    m1.push_back(v[0]);
    d2.push_back(v[1]);
  }
  // Uniform on [a, b]: mean (a + b) / 2, variance (b - a)^2 / 12; 5 standard errors.
  const auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  };
  EXPECT_NEAR(mean(m1), 25.0, 5.0 * 10.0 / std::sqrt(12.0 * n));
  EXPECT_NEAR(mean(d2), 5.0, 5.0 * 8.0 / std::sqrt(12.0 * n));
  // Sample 17 is the same arm whatever was drawn before it, and another seed moves it.
  EXPECT_EQ(SampleParameters(u, 5, 17), (std::vector<double>{m1[17], d2[17]}));
  EXPECT_NE(SampleParameters(u, 6, 17), SampleParameters(u, 5, 17));

  const scenario::Scenario normal =
      WithUncertainty("m1 = { min = 20.0, max = 30.0 }\ndistribution = \"normal\"\n");
  double sum = 0.0, squares = 0.0;
  for (int i = 0; i < n; ++i) {
    const double v = SampleParameters(*normal.uncertainty, 5, i)[0];
    ASSERT_GE(v, 20.0);
    ASSERT_LE(v, 30.0);
    sum += v;
    squares += (v - 25.0) * (v - 25.0);
  }
  // Normal with sigma = width / 6 truncated at 3 sigma: its sigma is 0.9866 of the untruncated.
  EXPECT_NEAR(sum / n, 25.0, 5.0 * (10.0 / 6.0) / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(squares / n), 0.9866 * 10.0 / 6.0, 0.02);
}

// An uncertainty given by base parameters (an identified arm's) samples arms with exactly the
// sampled base values, the others at their nominal ones.
TEST(RobustnessTest, BaseParameterUncertaintySamplesArmsWithThoseDynamics) {
  const scenario::Scenario s = scenario::ParseScenario(
      "[uncertainty]\nJ1 = { rel = 0.05 }\nmg2 = { min = 1.7, max = 1.9 }\nd2 = { rel = 0.2 }\n"
      "distribution = \"normal\"\n",
      "base.toml");
  const model::BaseParameters nominal = model::BaseOf(s.plant);
  for (int index = 0; index < 50; ++index) {
    const std::vector<double> values = study::SampleParameters(*s.uncertainty, 1, index);
    const model::ArmParameters arm = study::SampledArm(s.plant, *s.uncertainty, values);
    ASSERT_TRUE(arm.Validate());
    model::BaseParameters expected = nominal;
    for (size_t k = 0; k < values.size(); ++k) {
      const std::string& name = s.uncertainty->parameters[k].name;
      for (int i = 0; i < model::kBaseParameterCount; ++i) {
        if (model::BaseParameterInfos()[static_cast<size_t>(i)].name == name)
          expected(i) = values[k];
      }
    }
    EXPECT_LE((model::BaseOf(arm) - expected).cwiseQuotient(expected).cwiseAbs().maxCoeff(), 1e-13)
        << index;
  }
}

TEST(RobustnessTest, AZeroWidthUncertaintyIsTheNominalRunForEverySample) {
  const scenario::Scenario s = WithUncertainty(
      "m1 = { rel = 0.0 }\nd1 = { min = 5.0, max = 5.0 }\npayload = { min = 0.0, max = 0.0 }\n"
      "samples = 20\n");
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> nominal = RunSimulations(s, designs);
  const RobustnessStudy study = AnalyseRobustness(s, designs, {});
  ASSERT_EQ(study.entries.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    const RobustnessEntry& e = study.entries[k];
    const sim::RunMetrics& m = *nominal[k].metrics;
    ASSERT_EQ(e.samples.size(), 20u) << e.simulation;
    EXPECT_EQ(e.succeeded, 20) << e.simulation;
    for (const RobustnessSample& r : e.samples) {
      EXPECT_EQ(r.settling_time, m.position_settling_time) << e.simulation;
      EXPECT_EQ(*r.iae, m.states[0].iae + m.states[1].iae) << e.simulation;
      EXPECT_EQ(*r.peak_torque, m.peak_torque.maxCoeff()) << e.simulation;
      EXPECT_EQ(*r.final_error_norm, m.final_error_norm) << e.simulation;
    }
  }
}

// The linear plant is the sampled arm linearised where the controller was designed: a payload
// changes the linear run too (the design's own linearisation would not see it).
TEST(RobustnessTest, TheLinearPlantIsTheSampledArmsLinearisation) {
  const scenario::Scenario s = WithUncertainty("payload = { min = 1.0, max = 3.0 }\nsamples = 4\n");
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> nominal = RunSimulations(s, designs, {"linear"});
  RobustnessOptions o;
  o.only = {"linear"};
  const RobustnessStudy study = AnalyseRobustness(s, designs, o);
  for (const RobustnessSample& r : study.entries[0].samples) {
    EXPECT_GT(
        std::abs(*r.iae - (nominal[0].metrics->states[0].iae + nominal[0].metrics->states[1].iae)),
        1e-6);
  }
}

// A payload the gains cannot hold: where the sampled arm's linearisation closed with the
// nominal gain has a pole in the right half-plane (an independent, linear account), the run
// fails; the worst sample found is one of those.
TEST(RobustnessTest, APayloadTheGainsCannotHoldIsFoundFailing) {
  const scenario::Scenario s =
      WithUncertainty("payload = { min = 0.0, max = 400.0 }\nsamples = 60\n");
  const DesignSet designs = DesignAll(s);
  RobustnessOptions o;
  o.only = {"nonlinear"};
  const RobustnessStudy study = AnalyseRobustness(s, designs, o);
  const Eigen::Matrix<double, 2, 4> K = *designs.FindController("k")->K();
  int unstable = 0;
  for (const RobustnessSample& r : study.entries[0].samples) {
    const model::ArmParameters arm =
        SampledArm(s.plant, *study.spec, study.parameters[static_cast<size_t>(r.index)]);
    const linear::ArmLinearization lin =
        linear::LinearizeAtConfiguration(arm, Eigen::Vector2d::Zero());
    const double growth = (lin.sys.A - lin.sys.B * K).eigenvalues().real().maxCoeff();
    if (growth > 0.0) {
      ++unstable;
      EXPECT_FALSE(r.success) << "payload " << study.parameters[static_cast<size_t>(r.index)][0];
    }
  }
  EXPECT_GE(unstable, 5);
  EXPECT_LT(study.entries[0].succeeded, 60 - unstable + 1);
  const RobustnessSample& worst =
      study.entries[0].samples[static_cast<size_t>(study.entries[0].worst)];
  EXPECT_FALSE(worst.success);
}

// The worst-case search ends on an arm at least as bad as the worst sample, inside the box,
// within its budget; re-run by hand on that arm, the simulation ends as the search says.
TEST(RobustnessTest, TheWorstCaseSearchFindsAnArmNoBetterThanTheWorstSample) {
  const scenario::Scenario s = WithUncertainty(
      "m2 = { rel = 0.1 }\npayload = { min = 0.0, max = 1.0 }\nsamples = 20\nseed = 4\n");
  const DesignSet designs = DesignAll(s);
  RobustnessOptions o;
  o.only = {"nonlinear"};
  o.worst_case_runs = 60;
  o.certify = false;
  const RobustnessStudy study = AnalyseRobustness(s, designs, o);
  const RobustnessEntry& e = study.entries[0];
  ASSERT_EQ(e.succeeded, 20);  // every sample settles: the search looks for the latest
  ASSERT_TRUE(e.worst_case.has_value());
  const WorstCase& w = *e.worst_case;
  EXPECT_GT(w.runs, 0);
  EXPECT_LE(w.runs, 60);
  ASSERT_EQ(w.parameters.size(), 2u);
  for (size_t j = 0; j < 2; ++j) {
    EXPECT_GE(w.parameters[j], study.spec->parameters[j].min);
    EXPECT_LE(w.parameters[j], study.spec->parameters[j].max);
  }
  const RobustnessSample& worst = e.samples[static_cast<size_t>(e.worst)];
  ASSERT_TRUE(w.settling_time && worst.settling_time);
  if (w.success) {
    EXPECT_GE(*w.settling_time, *worst.settling_time);
  }
  // By hand: the scenario with its plant replaced by the arm found.
  scenario::Scenario by_hand = s;
  by_hand.plant = SampledArm(s.plant, *study.spec, w.parameters);
  const std::vector<SimulationRun> run = RunSimulations(by_hand, designs, {"nonlinear"});
  ASSERT_TRUE(run[0].metrics.has_value());
  EXPECT_EQ(run[0].metrics->position_settling_time, w.settling_time);
  EXPECT_EQ(run[0].metrics->final_error_norm, *w.final_error_norm);
  // No search when asked for none.
  o.worst_case_runs = 0;
  EXPECT_FALSE(AnalyseRobustness(s, designs, o).entries[0].worst_case.has_value());
}

TEST(RobustnessTest, ResultsDoNotDependOnTheThreadCount) {
  const scenario::Scenario s = WithUncertainty(
      "m2 = { rel = 0.2 }\nd2 = { min = 0.0, max = 10.0 }\npayload = { min = 0.0, max = 5.0 }\n"
      "samples = 40\nseed = 3\n");
  const DesignSet designs = DesignAll(s);
  RobustnessOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.certify = two.certify = false;  // an LMI problem, not a sampled run: tested in roa/
  EXPECT_EQ(RobustnessCsv(AnalyseRobustness(s, designs, one)),
            RobustnessCsv(AnalyseRobustness(s, designs, two)));
}

TEST(RobustnessTest, RefusesWithoutUncertaintyOrWithBadOptions) {
  const scenario::Scenario plain = scenario::ParseScenario(kRuns, "r.toml");
  const DesignSet designs = DesignAll(plain);
  EXPECT_THROW(AnalyseRobustness(plain, designs, {}), std::invalid_argument);
  const scenario::Scenario s = WithUncertainty("m1 = { rel = 0.1 }\n");
  RobustnessOptions o;
  o.samples = 0;
  EXPECT_THROW(AnalyseRobustness(s, designs, o), std::invalid_argument);
  o.samples = 3;
  o.only = {"nosuch"};
  EXPECT_THROW(AnalyseRobustness(s, designs, o), std::invalid_argument);
}

}  // namespace
}  // namespace armctl::study
