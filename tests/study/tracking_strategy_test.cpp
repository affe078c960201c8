// The model-based tracking kinds in the studies (issue 38), on scenarios/manipulators.toml (the
// thesis arm as a [robot], 1 kHz digital controllers within its motors): a run's reference rows
// are the reference's own values, MuJoCo and the chain agree under one adaptive loop (two
// engines), the adaptive estimates are the run's CSV columns, and the digital loop's torques
// are the law's own at the samples.

#include <gtest/gtest.h>

#include <filesystem>

#include "armctl/control/reference.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "support/test_support.hpp"

namespace armctl::study {
namespace {

class TrackingStrategyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new scenario::Scenario(scenario::LoadScenarioFile(
        std::filesystem::path(testing::SourceDir()) / "scenarios/manipulators.toml"));
    designs_ = new DesignSet(DesignAll(*scenario_));
    runs_ = new std::vector<SimulationRun>(RunSimulations(*scenario_, *designs_));
  }
  static void TearDownTestSuite() {
    delete runs_;
    delete designs_;
    delete scenario_;
  }
  static const SimulationRun& Run(const std::string& name) {
    for (const SimulationRun& r : *runs_) {
      if (r.spec->name == name) return r;
    }
    throw std::invalid_argument(name);
  }
  static scenario::Scenario* scenario_;
  static DesignSet* designs_;
  static std::vector<SimulationRun>* runs_;
};
scenario::Scenario* TrackingStrategyTest::scenario_ = nullptr;
DesignSet* TrackingStrategyTest::designs_ = nullptr;
std::vector<SimulationRun>* TrackingStrategyTest::runs_ = nullptr;

TEST_F(TrackingStrategyTest, EveryDesignSucceedsAndEveryRunFinishes) {
  for (const ControllerDesign& d : designs_->controllers) {
    EXPECT_TRUE(d.ok()) << d.name << ": " << d.message();
    EXPECT_TRUE(d.stable) << d.name;
  }
  for (const SimulationRun& r : *runs_) {
    EXPECT_TRUE(Finished(r)) << r.spec->name << ": " << r.result.message;
    ASSERT_TRUE(r.metrics) << r.spec->name;
    EXPECT_TRUE(r.metrics->rms_tracking_error.allFinite()) << r.spec->name;
    EXPECT_GE(r.metrics->saturation_fraction, 0.0);
    EXPECT_LE(r.metrics->saturation_fraction, 1.0);
  }
}

TEST_F(TrackingStrategyTest, ReferenceRowsAreTheReferencesValuesAndTheMetricsTheirErrors) {
  const SimulationRun& r = Run("ct_quintic");
  ASSERT_TRUE(r.spec->reference);
  ASSERT_EQ(r.result.reference.rows(), r.result.t.size());
  double peak = 0.0;
  for (Eigen::Index k = 0; k < r.result.t.size(); ++k) {
    const control::DesiredMotion d = control::DesiredAt(*r.spec->reference, r.result.t(k));
    EXPECT_EQ(r.result.reference.row(k).transpose(), d.q);
    peak = std::max(peak, std::abs(r.result.x(k, 1) - d.q(1)));
  }
  EXPECT_DOUBLE_EQ(r.metrics->peak_tracking_error(1), peak);
  // The quintic ends at rest at `to`: the run's target.
  EXPECT_EQ(r.target.head(2), std::get<control::QuinticReference>(*r.spec->reference).to);
}

TEST_F(TrackingStrategyTest, MujocoAndTheChainAgreeUnderTheAdaptiveLaw) {
  const SimulationRun& chain = Run("adaptive_sinusoid");
  const SimulationRun& mujoco = Run("adaptive_sinusoid_mujoco");
  ASSERT_EQ(chain.result.t.size(), mujoco.result.t.size());
  EXPECT_LT((chain.result.x - mujoco.result.x).cwiseAbs().maxCoeff(), 1e-5);
  ASSERT_GT(chain.result.law_state.cols(), 0);
  EXPECT_EQ(chain.result.law_state_name, "theta");
  EXPECT_LT((chain.result.law_state - mujoco.result.law_state).cwiseAbs().maxCoeff(), 1e-4);
  const std::string csv = ToCsv(chain.result);
  EXPECT_NE(csv.substr(0, csv.find('\n')).find(",qd1,qd2,theta1,"), std::string::npos)
      << csv.substr(0, csv.find('\n'));
}

TEST_F(TrackingStrategyTest, ADigitalLoopsTorquesAreTheLawsAtTheSamples) {
  // Output grid and samples coincide (1 ms): each recorded torque is the law's on the recorded
  // state at that instant (no delay, exact sensors), clamped to the motors.
  const SimulationRun& r = Run("passivity_sinusoid");
  const ControllerDesign* d = designs_->FindController("passivity");
  ASSERT_NE(d, nullptr);
  const auto law = std::get<TrackingLawOf>(d->law()).make();
  const Eigen::VectorXd limit = *r.spec->joint_torque_limit;
  double worst = 0.0;
  Eigen::VectorXd u;
  for (Eigen::Index k = 0; k < r.result.t.size(); k += 7) {
    law->Torque(control::DesiredAt(*r.spec->reference, r.result.t(k)),
                r.result.x.row(k).transpose(), Eigen::VectorXd(), u);
    u = u.cwiseMax(-limit).cwiseMin(limit);
    worst = std::max(worst, (u - r.result.u.row(k).transpose()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-9);
}

}  // namespace
}  // namespace armctl::study
