// The model-based tracking kinds in the studies (issue 38), on scenarios/manipulators.toml (the
// thesis arm as a [robot], 1 kHz digital controllers within its motors): a run's reference rows
// are the reference's own values, MuJoCo and the chain agree under one adaptive loop (two
// engines), the adaptive estimates are the run's CSV columns, and the digital loop's torques
// are the law's own at the samples.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "armctl/control/computed_torque.hpp"
#include "armctl/control/reference.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/sampling.hpp"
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

// From hanging down to upright with joint 1 at its 80 N m for part of the way: PD plus gravity
// (Takegaki-Arimoto, global on the exact model) and computed torque come up, and the digital
// loop's torques are the law's at the samples (pd-gravity's G(q) - Kp e - Kd qd, recomputed).
TEST_F(TrackingStrategyTest, PdPlusGravityAndComputedTorqueComeUpFromHangingDown) {
  for (const char* name : {"pdg_swing_up", "ct_swing_up"}) {
    SCOPED_TRACE(name);
    const SimulationRun& r = Run(name);
    ASSERT_TRUE(Finished(r)) << r.result.message;
    EXPECT_NEAR(r.result.x(0, 0), std::numbers::pi, 1e-9);
    EXPECT_LT(r.result.x.bottomRows(1).cwiseAbs().maxCoeff(), 1e-6);
    ASSERT_TRUE(r.metrics);
    EXPECT_GT(r.metrics->saturation_fraction, 0.0);  // the motor's limit bound on the way up
  }
  const SimulationRun& pdg = Run("pdg_swing_up");
  const ControllerDesign& d = *designs_->FindController("pdg");
  const auto* on = std::get_if<ChainPdGravityDesignOn>(&d.result);
  ASSERT_NE(on, nullptr);
  model::ChainDynamics dyn(scenario_->robot->chain);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2), limit = *pdg.spec->joint_torque_limit;
  Eigen::VectorXd G;
  int checked = 0;
  for (Eigen::Index k = 0; k + 1 < pdg.result.t.size(); k += 50) {
    // The row at a sample instant holds the torque computed from that row's state.
    const Eigen::VectorXd x = pdg.result.x.row(k).transpose();
    dyn.InverseDynamics(x.head(2), zero, zero, G);
    const Eigen::VectorXd u =
        (G - on->gains.kp.cwiseProduct(x.head(2)) - on->gains.kd.cwiseProduct(x.tail(2)))
            .cwiseMax(-limit)
            .cwiseMin(limit);
    EXPECT_LT((pdg.result.u.row(k).transpose() - u).cwiseAbs().maxCoeff(), 1e-9) << k;
    ++checked;
  }
  EXPECT_GT(checked, 100);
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

TEST_F(TrackingStrategyTest, ADigitalAdaptiveRunStartsFromItsInitialEstimate) {
  // The estimate is held between samples as the torque is: the first row is theta0.
  const SimulationRun& r = Run("adaptive_quintic");
  ASSERT_GT(r.result.law_state.rows(), 1);
  EXPECT_TRUE(r.result.law_state.row(0).isZero()) << r.result.law_state.row(0);
  EXPECT_FALSE(r.result.law_state.row(10).isZero());
}

// A csv reference of a sinusoid's samples (positions only, every 20 ms) is the sinusoid to its
// spline's accuracy, and computed torque follows both alike.
TEST(CsvReferenceRunTest, ComputedTorqueFollowsTheSamplesOfASinusoidAsTheSinusoid) {
  const std::filesystem::path dir = testing::MakeTempDir("csv_run");
  {
    std::ofstream csv(dir / "wave.csv");
    csv.precision(17);
    csv << "t,q1,q2\n";
    for (int k = 0; k <= 300; ++k) {
      const double t = 0.02 * k;
      csv << t << "," << 0.3 * std::sin(std::numbers::pi * t) << ","
          << 0.2 * std::sin(1.6 * std::numbers::pi * t) << "\n";
    }
  }
  const std::string text = fmt::format(
      "[robot]\nurdf = \"{}\"\n[[controller]]\nname = \"ct\"\ntype = \"computed-torque\"\n"
      "natural_frequency = 8\ndamping_ratio = 1\n"
      "[[simulation]]\nname = \"wave\"\ncontroller = \"ct\"\nt_end = 6\n"
      "reference = {{ type = \"sinusoid\", amplitude = [0.3, 0.2], frequency = [0.5, 0.8] }}\n"
      "[[simulation]]\nname = \"samples\"\ncontroller = \"ct\"\nt_end = 6\n"
      "reference = {{ type = \"csv\", file = \"wave.csv\" }}\n",
      (std::filesystem::path(testing::SourceDir()) / "scenarios/arms/thesis_arm.urdf").string());
  const scenario::Scenario s = scenario::ParseScenario(text, (dir / "s.toml").string());
  const control::JointReference& wave = *s.simulations[0].reference;
  const control::JointReference& samples = *s.simulations[1].reference;
  for (double t = 0.0; t <= 6.0; t += 0.013) {
    const control::DesiredMotion a = control::DesiredAt(wave, t),
                                 b = control::DesiredAt(samples, t);
    EXPECT_LT((a.q - b.q).cwiseAbs().maxCoeff(), 2e-6) << t;
    EXPECT_LT((a.qd - b.qd).cwiseAbs().maxCoeff(), 2e-4) << t;
    // A cubic spline's curvature error is at most 3/8 h^2 max|q''''| (Hall and Meyer, 1976, for
    // known end slopes); the not-a-knot ends guess theirs: 3e-2 within 0.2 s of them.
    const double fourth = 0.2 * std::pow(1.6 * std::numbers::pi, 4);
    EXPECT_LT((a.qdd - b.qdd).cwiseAbs().maxCoeff(),
              t > 0.2 && t < 5.8 ? 3.0 / 8.0 * 0.02 * 0.02 * fourth : 3e-2)
        << t;
  }
  const DesignSet designs = DesignAll(s);
  const std::vector<SimulationRun> runs = RunSimulations(s, designs);
  ASSERT_EQ(runs.size(), 2u);
  ASSERT_TRUE(runs[0].metrics && runs[1].metrics);
  ASSERT_EQ(runs[0].result.t.size(), runs[1].result.t.size());
  // The end's acceleration error through the error dynamics (omega_n = 8 rad/s): 3e-2 / 64.
  EXPECT_LT((runs[0].result.x - runs[1].result.x).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((runs[0].metrics->rms_tracking_error - runs[1].metrics->rms_tracking_error)
                .cwiseAbs()
                .maxCoeff(),
            1e-5);
  // Held at the last sample after it: the run ends at rest at the file's last angles.
  EXPECT_EQ(runs[1].target.tail(2), Eigen::Vector2d::Zero());
  std::filesystem::remove_all(dir);
}

// Without eta a sliding-mode law derives it from [uncertainty]: the design reports its bound, and
// a wider uncertainty asks for a larger gain.
TEST(DerivedSwitchingGainTest, TheDesignDerivesEtaFromTheUncertaintyTable) {
  const auto design = [](double rel) {
    const std::string text = fmt::format(
        "[robot]\nurdf = \"{}\"\n[[controller]]\nname = \"smc\"\ntype = \"sliding-mode\"\n"
        "lambda = 8\nboundary_layer = 0.05\nacceleration = 20\n"
        "[uncertainty]\nlink1.mass = {{ rel = {} }}\nlink2.mass = {{ rel = {} }}\n",
        (std::filesystem::path(testing::SourceDir()) / "scenarios/arms/thesis_arm.urdf").string(),
        rel, rel);
    const scenario::Scenario s = scenario::ParseScenario(text, "derived.toml");
    return DesignController(s, s.controllers[0]);
  };
  const ControllerDesign narrow = design(0.1), wide = design(0.3);
  ASSERT_TRUE(narrow.ok()) << narrow.message();
  ASSERT_TRUE(wide.ok()) << wide.message();
  const auto& n = std::get<SlidingModeDesignOn>(narrow.result);
  const auto& w = std::get<SlidingModeDesignOn>(wide.result);
  ASSERT_TRUE(n.derived && w.derived);
  EXPECT_EQ(n.gains.eta, n.derived->eta);
  // Nominal arm and 4 vertices of the two masses, at every sampled state.
  EXPECT_EQ(n.derived->arms, 5);
  EXPECT_TRUE((w.derived->eta.array() > n.derived->eta.array()).all())
      << n.derived->eta.transpose() << " vs " << w.derived->eta.transpose();
  EXPECT_LT(n.derived->inertia_error, w.derived->inertia_error);
}

// Computed torque designed on an arm with Coulomb friction: its linearisation is of the arm the
// chain's linearisation models (no Coulomb term), so its poles are the error poles; a PID's
// include its integrators (3 per joint).
TEST(TrackingDesignTest, PolesAreTheErrorPolesWithFrictionAndIntegrators) {
  model::SerialChain arm = model::ThesisChain(model::ArmParameters{});
  for (model::ChainJoint& j : arm.joints) j.friction = 2.0;
  model::ChainDynamics robot(arm);
  scenario::ControllerSpec spec;
  spec.name = "ct";
  spec.at = Eigen::Vector2d(0.2, -0.1);
  scenario::ComputedTorqueSpec ct;
  ct.gains = control::ComputedTorqueGainsFrom(Eigen::Vector2d(6.0, 9.0), Eigen::Vector2d(0.8, 1.3));
  ct.gains.Ki = Eigen::Vector2d(20.0, 60.0);
  spec.kind = ct;
  const ControllerDesign d = DesignController(robot, spec);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_TRUE(d.stable);
  EXPECT_TRUE(d.has_own_state());
  Eigen::VectorXcd poles = *d.closed_loop_poles(),
                   expected = control::ComputedTorqueErrorPoles(ct.gains);
  ASSERT_EQ(poles.size(), 6);
  const auto by_real = [](std::complex<double> a, std::complex<double> b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(poles.begin(), poles.end(), by_real);
  std::sort(expected.begin(), expected.end(), by_real);
  EXPECT_LT((poles - expected).cwiseAbs().maxCoeff(), 1e-4)
      << poles.transpose() << "\nexpected " << expected.transpose();
}

TEST_F(TrackingStrategyTest, LawsWithAStateOfTheirOwnAreNotGivenAStaticGainsTStar) {
  const ControllerDesign* adaptive = designs_->FindController("adaptive");
  ASSERT_NE(adaptive, nullptr);
  EXPECT_TRUE(adaptive->has_own_state());
  // Upright the arm needs no holding torque, so a zero estimate holds q* = 0; away from it, it
  // does not, and the design says so.
  const auto holds_warning = [](const ControllerDesign& d) {
    bool warned = false;
    for (const std::string& w : d.warnings)
      warned |= w.find("does not hold q*") != std::string::npos;
    return warned;
  };
  EXPECT_FALSE(holds_warning(*adaptive));
  scenario::ControllerSpec tilted = *scenario_->FindController("adaptive");
  tilted.at = Eigen::Vector2d(0.3, 0.0);
  model::ChainDynamics robot(scenario_->robot->chain);
  const ControllerDesign away = DesignController(robot, tilted);
  ASSERT_TRUE(away.ok()) << away.message();
  EXPECT_TRUE(holds_warning(away));
  EXPECT_FALSE(designs_->FindController("ct")->has_own_state());
  const SamplingEntry e = AnalyseStability(*adaptive, nullptr);
  ASSERT_TRUE(e.skipped);
  EXPECT_NE(e.skipped->find("a state of its own"), std::string::npos) << *e.skipped;
}

TEST_F(TrackingStrategyTest, ARunsFigureDrawsItsReferenceFromTheRunsRows) {
  const SimulationRun& r = Run("smc_sinusoid");
  const report::Figure f = report::StateFigure(*r.spec, r.result, "angles", "label", std::nullopt);
  // Columns 3n + 2 .. 4n + 1 of the data are q_d, and the plot draws each.
  std::istringstream data(f.data);
  std::string line;
  std::getline(data, line);  // the header
  Eigen::Index k = 0;
  double worst = 0.0;
  while (std::getline(data, line) && k < r.result.t.size()) {
    std::istringstream row(line);
    std::vector<double> v;
    for (double x; row >> x;) v.push_back(x);
    ASSERT_EQ(v.size(), 9u) << line;
    worst = std::max({worst, std::abs(v[7] - r.result.reference(k, 0)),
                      std::abs(v[8] - r.result.reference(k, 1))});
    ++k;
  }
  EXPECT_EQ(k, r.result.t.size());
  EXPECT_LT(worst, 1e-12);
  EXPECT_NE(f.script.find("u 1:8 w l lw 1.5 dt 2 lt 1 t 'q1_d [rad]'"), std::string::npos);
  EXPECT_NE(f.script.find("u 1:9 w l lw 1.5 dt 2 lt 2 t 'q2_d [rad]'"), std::string::npos);
}

}  // namespace
}  // namespace armctl::study
