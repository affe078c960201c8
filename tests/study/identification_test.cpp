// Identification in the loop against the truth it is run on: a test on MuJoCo arms (16-bit
// encoders, angle noise, a 1 kHz computed-torque controller) identified to within 3 standard
// deviations of each arm's base parameters, deviations that shrink as the test grows; and the
// designs made on the identified arm behave on the true arm as those made on the true arm. On a
// robot (planar3 in MuJoCo, the same encoders and law), the chain's numerical base parameters
// identified to within 3 standard deviations of its file's.

#include "armctl/study/identification.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "armctl/model/base_parameters.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "support/robot_scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::study {
namespace {

scenario::IdentificationSpec TestOf(int periods) {
  scenario::IdentificationSpec spec;
  spec.plant = scenario::PlantKind::kMujoco;
  spec.duration = 8.0;
  spec.harmonics = 5;
  spec.periods = periods;
  spec.sampling.sensor.noise_std << 3e-5, 3e-5, 0.0, 0.0;  // beside the encoders' rounding
  spec.sampling.sensor.seed = 11;
  return spec;
}

model::ArmParameters HeavyTip() {
  model::ArmParameters p;
  p.m2 = 5.08;
  p.I1 = 1.1;
  p.d1 = 6.0;
  p.d2 = 4.0;
  return p;
}

model::ArmParameters ShortLight() {
  model::ArmParameters p;
  p.m1 = 12.0;
  p.m2 = 2.5;
  p.l1 = 0.35;
  p.lc1 = 0.12;
  p.lc2 = 0.1;
  p.I1 = 0.6;
  p.I2 = 0.05;
  p.d1 = 2.0;
  p.d2 = 1.5;
  return p;
}

class IdentificationLoopTest : public ::testing::TestWithParam<model::ArmParameters> {};

TEST_P(IdentificationLoopTest, MujocoTestWithinThreeSigmasAndSigmasShrink) {
  const model::ArmParameters model_arm;  // the designs' model: Table 2.2
  const model::ArmParameters truth_arm = GetParam();
  const model::BaseParameters truth = model::BaseOf(truth_arm);
  ident::ExcitationOptions options;
  options.duration = 8.0;
  options.starts = 2;
  options.evaluations = 1500;
  const ident::Excitation excitation = ident::DesignExcitation(model_arm, {}, options);
  model::BaseParameters previous_std;
  for (const int periods : {1, 4}) {
    SCOPED_TRACE(periods);
    const scenario::IdentificationSpec spec = TestOf(periods);
    Eigen::Vector2d tracking;
    const ident::MotionData data = RecordTest(spec, model_arm, truth_arm, excitation, &tracking);
    ASSERT_EQ(data.t.size(), periods * 8000);
    // It follows the reference (loosely: the feedforward is the model's, not this arm's).
    EXPECT_LT(tracking.maxCoeff(), 0.3) << "the arm did not follow the reference";
    const ident::Identification id = ident::Identify({data}, model_arm);
    EXPECT_FALSE(id.ill_conditioned);
    for (int i = 0; i < model::kBaseParameterCount; ++i) {
      const auto name = model::BaseParameterInfos()[static_cast<size_t>(i)].name;
      EXPECT_LE(std::abs(id.value(i) - truth(i)), 3.0 * id.std(i))
          << name << " = " << id.value(i) << " +- " << id.std(i) << ", truth " << truth(i);
      // Not the model's value: the test saw the true arm.
      if (std::abs(truth(i) - model::BaseOf(model_arm)(i)) > 0.01 * std::abs(truth(i))) {
        EXPECT_LT(std::abs(id.value(i) - truth(i)),
                  0.2 * std::abs(truth(i) - model::BaseOf(model_arm)(i)))
            << name;
      }
    }
    if (periods == 4) {
      for (int i = 0; i < model::kBaseParameterCount; ++i) {
        EXPECT_LT(id.std(i), 0.7 * previous_std(i))
            << model::BaseParameterInfos()[static_cast<size_t>(i)].name;
      }
    }
    previous_std = id.std;
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, IdentificationLoopTest, ::testing::Values(HeavyTip(), ShortLight()));

// The shipped scenario end to end: the designs on the identified arm run on the true arm as
// those on the true arm do (settling within 2 %), where the model's own designs do not (the
// tilted LQR is left away from its target: its gravity torque is the model's).
TEST(IdentificationStudyTest, DesignsOnTheIdentifiedArmBehaveAsOnTheTrueArm) {
  const scenario::Scenario s =
      scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/identification.toml");
  const IdentificationStudy st = RunIdentificationStudy(s, 2);
  ASSERT_FALSE(st.skipped) << *st.skipped;
  EXPECT_LE(st.error_in_std.cwiseAbs().maxCoeff(), 3.0) << st.error_in_std.transpose();
  ASSERT_EQ(st.runs.size(), s.simulations.size());
  for (const auto& c : st.runs) {
    SCOPED_TRACE(c.simulation);
    ASSERT_TRUE(Finished(c.identified) && Finished(c.truth) && Finished(c.nominal));
    EXPECT_TRUE(RunSucceeded(c.identified));
    EXPECT_TRUE(RunSucceeded(c.truth));
    const double identified = *c.identified.metrics->norm_settling_time;
    const double truth = *c.truth.metrics->norm_settling_time;
    EXPECT_NEAR(identified, truth, 0.02 * truth);
  }
  const IdentifiedRunComparison& tilted = st.runs.front();
  ASSERT_EQ(tilted.simulation, "lqr_tilted_run");
  EXPECT_FALSE(RunSucceeded(tilted.nominal));
  EXPECT_GT(tilted.nominal.metrics->final_error_norm,
            10.0 * tilted.identified.metrics->final_error_norm);
}

// planar3 in MuJoCo, its excitation within its motors and travel, 16-bit encoders and
// differenced velocities under the chain's computed-torque law at 1 kHz: the 12 base
// parameters within 3 standard deviations of the file's, and the recorded rows those of the
// test (angles on the encoders' grid, torques that track the reference).
TEST(IdentificationStudyTest, ARobotsTestIdentifiesItsBaseParameters) {
  const scenario::Scenario s = testing::RobotScenario("planar3.urdf", R"(
[identification]
plant = "mujoco"
duration = 6.0
harmonics = 4
periods = 2
starts = 1
evaluations = 300
limits = { u2 = 20 }
)");
  ASSERT_TRUE(s.identification);
  EXPECT_EQ(s.identification->limits.u_max(1), 20.0);
  EXPECT_EQ(s.identification->limits.u_max(0), *s.robot->chain.joints[0].limits.effort);
  const RobotIdentificationStudy st = RunRobotIdentificationStudy(s);
  ASSERT_EQ(st.truth.size(), st.base.rank);
  EXPECT_EQ(st.truth, st.base.Of(model::ChainDynamicParameters(s.robot->chain)));
  ASSERT_EQ(st.data.t.size(), 12000);
  ASSERT_EQ(st.data.q.cols(), 3);
  const double resolution = s.identification->sampling.sensor.q_resolution;
  for (Eigen::Index k = 0; k < st.data.q.size(); k += 97) {
    const double counts = st.data.q.data()[k] / resolution;
    EXPECT_NEAR(counts, std::round(counts), 1e-6) << k;
  }
  EXPECT_LT(st.tracking_error.maxCoeff(), 0.01) << st.tracking_error.transpose();
  EXPECT_FALSE(st.identification.ill_conditioned);
  EXPECT_LE(st.error_in_std.cwiseAbs().maxCoeff(), 3.0) << st.error_in_std.transpose();
  // The excitation's limits held on the test: the peak torque applied within the motors'.
  for (int j = 0; j < 3; ++j) {
    EXPECT_LE(st.excitation.u_peak(j), s.identification->limits.u_max(j) * (1 + 1e-12)) << j;
  }
}

}  // namespace
}  // namespace armctl::study
