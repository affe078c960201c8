// The robustness study on a [robot] (issue 37): [uncertainty] keyed by link and quantity. The
// thesis arm as a robot must sample the arms and give the runs of the 2-link [plant] with the
// same intervals (two implementations of the arm and of the sampled changes); the sampled chain
// is checked by its own properties (the nominal values give the nominal arm, a mass scales the
// inertia, a payload at the tip is the thesis arm's payload).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/simulate.hpp"
#include "support/random_chain.hpp"
#include "support/robot_scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::study {
namespace {

using testing::ArmFile;
using testing::RelativeError;
using testing::RobotScenario;

// The thesis's lqr1 from the thesis's initial state on the nonlinear model and on the
// linearisation; PARAMS is the uncertainty's keys.
std::string ThesisTables(const std::string& params) {
  return R"(
[[controller]]
name = "lqr1"
type = "lqr"
Q = [1e9, 1e9, 1e3, 1e3]
R = [1, 1]

[[simulation]]
name = "nonlinear"
plant = "nonlinear"
controller = "lqr1"
x0 = [0.5, 0.5, 0, 0]
t_end = 1.5
output_dt = 0.01
torque_limit = "none"

[[simulation]]
name = "linear"
plant = "linear"
controller = "lqr1"
x0 = [0.5, 0.5, 0, 0]
t_end = 1.5
output_dt = 0.01
torque_limit = "none"

[uncertainty]
samples = 6
)" + params;
}

TEST(RobotRobustness, TheThesisArmAsARobotSamplesTheArmsThePlantDoes) {
  // Joint 2's damping and a payload at link 2's tip mean the same on both forms of the arm; in
  // the same order, the same seed draws the same values.
  const scenario::Scenario plant = scenario::ParseScenario(
      ThesisTables("d2 = { min = 0.01, max = 0.4 }\npayload = { min = 0, max = 0.5 }\n"),
      "plant.toml");
  const scenario::Scenario robot = RobotScenario(
      "thesis_arm.urdf",
      ThesisTables(
          "joint2.damping = { min = 0.01, max = 0.4 }\npayload = { min = 0, max = 0.5 }\n"));
  RobustnessOptions o;
  o.worst_case_runs = 0;
  o.certify = false;
  const RobustnessStudy a = AnalyseRobustness(plant, DesignAll(plant), o);
  const RobustnessStudy b = AnalyseRobustness(robot, DesignAll(robot), o);
  ASSERT_EQ(a.parameters, b.parameters);
  ASSERT_EQ(a.entries.size(), b.entries.size());
  for (size_t k = 0; k < a.entries.size(); ++k) {
    SCOPED_TRACE(a.entries[k].simulation);
    for (size_t i = 0; i < a.entries[k].samples.size(); ++i) {
      const RobustnessSample &x = a.entries[k].samples[i], &y = b.entries[k].samples[i];
      ASSERT_TRUE(x.final_error_norm && y.final_error_norm);
      EXPECT_EQ(x.success, y.success);
      // Two integrations of two implementations of one arm, each to rel_tol 1e-8.
      EXPECT_NEAR(*x.iae, *y.iae, 1e-5 * *x.iae);
      EXPECT_NEAR(*x.peak_torque, *y.peak_torque, 1e-5 * *x.peak_torque);
      EXPECT_NEAR(*x.final_error_norm, *y.final_error_norm, 1e-6);
    }
  }
}

TEST(RobotRobustness, APayloadAtTheTipIsTheThesisArmsPayload) {
  const model::ArmParameters p;
  const model::SerialChain loaded = model::WithPayload(model::ThesisChain(p), 0.7);
  const model::SerialChain thesis = model::ThesisChain(model::WithPayload(p, 0.7));
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = testing::RandomVector(rng, 2, 3.0);
    EXPECT_LT(RelativeError(model::MassMatrix(loaded, q), model::MassMatrix(thesis, q)), 1e-12);
    EXPECT_LT(RelativeError(model::GravityTorques(loaded, q), model::GravityTorques(thesis, q)),
              1e-12);
  }
  EXPECT_EQ(model::WithPayload(model::ThesisChain(p), 0.0).joints[1].inertia.mass, p.m2);
}

TEST(RobotRobustness, TheTipIsTheFilesLastFixedFrameElseTheLastCentreOfMass) {
  const model::SerialChain planar3 = model::LoadUrdf(ArmFile("planar3.urdf"));
  ASSERT_TRUE(planar3.tip);
  EXPECT_EQ(*planar3.tip, Eigen::Vector3d(0, 0, 0.25));
  const model::SerialChain panda = model::LoadUrdf(ArmFile("panda.urdf"));
  ASSERT_TRUE(panda.tip);
  EXPECT_LT((*panda.tip - Eigen::Vector3d(0, 0, 0.107)).norm(), 1e-15);
  model::SerialChain bare = planar3;
  bare.tip.reset();
  EXPECT_EQ(model::TipPoint(bare), planar3.joints[2].inertia.com);
}

TEST(RobotRobustness, TheSampledChainChangesWhatItNamesOnly) {
  const scenario::Scenario s = RobotScenario("planar3.urdf", R"(
[uncertainty]
link1.mass = { rel = 0.2 }
link2.com = { rel = 0.1 }
joint3.damping = { rel = 0.5 }
)");
  const model::SerialChain& nominal = s.robot->chain;
  const scenario::UncertaintySpec& u = *s.uncertainty;
  ASSERT_EQ(u.parameters.size(), 3u);
  EXPECT_EQ(u.parameters[0].name, "link1.mass");
  EXPECT_EQ(u.parameters[1].name, "link2.com");
  EXPECT_EQ(u.parameters[2].name, "joint3.damping");
  EXPECT_DOUBLE_EQ(u.parameters[0].min, 0.8 * nominal.joints[0].inertia.mass);
  EXPECT_DOUBLE_EQ(u.parameters[1].max, 1.1 * nominal.joints[1].inertia.com.norm());
  // The nominal values give the nominal arm.
  const model::SerialChain same =
      SampledChain(nominal, u,
                   {nominal.joints[0].inertia.mass, nominal.joints[1].inertia.com.norm(),
                    nominal.joints[2].damping});
  std::mt19937 rng(3);
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = testing::RandomVector(rng, 3, 3.0),
                          v = testing::RandomVector(rng, 3, 2.0);
    EXPECT_LT(RelativeError(model::MassMatrix(same, q), model::MassMatrix(nominal, q)), 1e-15);
    EXPECT_LT(RelativeError(model::BiasTorques(same, q, v), model::BiasTorques(nominal, q, v)),
              1e-15);
  }
  // Twice the mass is twice the inertia about the same centre of mass; the centre of mass keeps
  // its direction.
  const model::SerialChain changed =
      SampledChain(nominal, u, {2.0 * nominal.joints[0].inertia.mass, 0.2, 7.0});
  EXPECT_LT(
      RelativeError(changed.joints[0].inertia.inertia, 2.0 * nominal.joints[0].inertia.inertia),
      1e-15);
  EXPECT_EQ(changed.joints[0].inertia.com, nominal.joints[0].inertia.com);
  EXPECT_DOUBLE_EQ(changed.joints[1].inertia.com.norm(), 0.2);
  EXPECT_LT(changed.joints[1].inertia.com.normalized().cross(nominal.joints[1].inertia.com).norm(),
            1e-15);
  EXPECT_EQ(changed.joints[2].damping, 7.0);
  EXPECT_EQ(changed.joints[1].inertia.mass, nominal.joints[1].inertia.mass);
  EXPECT_EQ(model::ChainProblem(changed), "");
}

constexpr const char* kPlanar3Runs = R"(
[[controller]]
name = "lqr"
type = "lqr"
Q = [100, 100, 100, 1, 1, 1]
R = [1, 1, 1]

[[simulation]]
name = "nonlinear"
plant = "nonlinear"
controller = "lqr"
x0 = [0.2, -0.1, 0.1, 0, 0, 0]
t_end = 2

[[simulation]]
name = "linear"
plant = "linear"
controller = "lqr"
x0 = [0.2, -0.1, 0.1, 0, 0, 0]
t_end = 2

[uncertainty]
link3.mass = { rel = 0.3 }
link2.com = { rel = 0.2 }
joint1.damping = { min = 0, max = 5 }
payload = { min = 0.5, max = 2 }
samples = 8
)";

TEST(RobotRobustness, ResultsDoNotDependOnTheThreadCountAndTheLinearPlantIsTheSampledArms) {
  const scenario::Scenario s = RobotScenario("planar3.urdf", kPlanar3Runs);
  const DesignSet designs = DesignAll(s);
  RobustnessOptions one, two;
  one.threads = 1;
  two.threads = 2;
  one.worst_case_runs = two.worst_case_runs = 10;
  const RobustnessStudy a = AnalyseRobustness(s, designs, one);
  const RobustnessStudy b = AnalyseRobustness(s, designs, two);
  EXPECT_EQ(RobustnessCsv(a), RobustnessCsv(b));
  ASSERT_TRUE(a.entries[0].certificate);
  EXPECT_FALSE(a.entries[0].certificate->analysed);
  EXPECT_NE(a.entries[0].certificate->reason.find("2-link"), std::string::npos);
  // Every sampled arm carries a payload the design did not see: the linear runs differ from the
  // nominal one too (the design's own linearisation would not).
  const std::vector<SimulationRun> nominal = RunSimulations(s, designs, {"linear"});
  double nominal_iae = 0.0;
  for (int j = 0; j < 3; ++j) nominal_iae += nominal[0].metrics->states[static_cast<size_t>(j)].iae;
  for (const RobustnessSample& r : a.entries[1].samples) {
    ASSERT_TRUE(r.iae);
    EXPECT_GT(std::abs(*r.iae - nominal_iae), 1e-6);
  }
}

// A natural response's target is its own final sample: it would "settle" by construction, on
// a falling arm too. It is not counted as a success, nor sampled.
TEST(RobotRobustness, ANaturalResponseIsNotCountedAsASuccess) {
  const scenario::Scenario s = RobotScenario("planar3.urdf", std::string(kPlanar3Runs) + R"(
[[simulation]]
name = "falling"
x0 = [0.2, -0.1, 0.1, 0, 0, 0]
t_end = 0.5
)");
  RobustnessOptions o;
  o.only = {"falling"};
  o.worst_case_runs = 0;
  const RobustnessStudy study = AnalyseRobustness(s, DesignAll(s), o);
  ASSERT_EQ(study.entries.size(), 1u);
  ASSERT_TRUE(study.entries[0].skipped);
  EXPECT_NE(study.entries[0].skipped->find("natural response"), std::string::npos);
  EXPECT_EQ(study.entries[0].succeeded, 0);
  EXPECT_TRUE(study.entries[0].samples.empty());
}

TEST(RobotRobustness, TheUncertaintyIsWrittenBackAndReadAgain) {
  const scenario::Scenario s = RobotScenario("planar3.urdf", kPlanar3Runs);
  const scenario::Scenario again = scenario::ParseScenario(scenario::ToToml(s), "again.toml");
  ASSERT_TRUE(again.uncertainty);
  ASSERT_EQ(again.uncertainty->parameters.size(), s.uncertainty->parameters.size());
  for (size_t k = 0; k < s.uncertainty->parameters.size(); ++k) {
    const scenario::UncertainParameter &x = s.uncertainty->parameters[k],
                                       &y = again.uncertainty->parameters[k];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.min, y.min);
    EXPECT_EQ(x.max, y.max);
    EXPECT_EQ(x.index, y.index);
  }
  EXPECT_EQ(again.uncertainty->samples, 8);
}

}  // namespace
}  // namespace armctl::study
