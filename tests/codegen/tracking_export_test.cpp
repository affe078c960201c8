// The exported C of the model-based tracking kinds (computed-torque, sliding-mode, passivity,
// adaptive) and of pd-gravity on a [robot]: the arm's dynamics generated into the unit, compiled by
// gcc and clang with the strict C99 flags, against the library's laws in its sampled simulator.
// Each law follows a sinusoid as a 1 kHz digital controller under the arm's effort limits; at every
// sample the C is given the reading and the desired motion the library's law saw, and must give its
// torque (then clamped) to 1e-12 relative, and, for a law with a state of its own (the adaptive
// estimates, the computed torque's integral), that state; the float build (by gcc) within its
// stated bound of the double's torques. Arms: the thesis arm (manipulators.toml), a spatial 3-joint
// arm with a prismatic joint and Coulomb friction, and the 7-axis Panda.

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "armctl/codegen/c_export.hpp"
#include "armctl/control/reference.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/tracking_controller.hpp"
#include "codegen/compiled_unit.hpp"
#include "support/robot_scenario.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::CompiledUnit;

// What the library's law computed at one sample.
struct LawSample {
  double t = 0.0;
  Eigen::VectorXd x, w, u;
};

// The library's tracking controller, recording each sample (a digital loop asks once a sample).
class RecordingLaw final : public sim::ChainController {
 public:
  explicit RecordingLaw(study::TrackingController* inner) : inner_(inner) {}
  Eigen::Index state_size() const override { return inner_->state_size(); }
  Eigen::VectorXd InitialState() const override { return inner_->InitialState(); }
  void Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override {
    inner_->Torque(t, x, w, u);
    samples.push_back({t, x, w, u});
  }
  void Rate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
            Eigen::VectorXd& wdot) override {
    inner_->Rate(t, x, w, wdot);
  }
  std::vector<LawSample> samples;

 private:
  study::TrackingController* inner_;
};

struct TrackingUnits {
  scenario::Scenario scenario;
  study::DesignSet designs;
  std::vector<codegen::ExportUnit> units;
  std::filesystem::path dir;
};

TrackingUnits ExportTracking(scenario::Scenario s, const char* label,
                             std::optional<double> torque_limit = std::nullopt) {
  TrackingUnits e;
  e.scenario = std::move(s);
  e.designs = study::DesignAll(e.scenario);
  codegen::ExportRequest request;
  if (torque_limit) {
    request.torque_limit = Eigen::VectorXd::Constant(e.scenario.robot->chain.dof(), *torque_limit);
  }
  e.units = codegen::PlanExport(e.scenario, request);
  e.dir = testing::MakeTempDir(label);
  for (const auto& unit : e.units) {
    const study::ControllerDesign& c = *e.designs.FindController(unit.controller);
    EXPECT_TRUE(c.ok()) << unit.name << ": " << c.message();
    testing::WriteUnit(e.dir, unit.name,
                       codegen::ExportC(unit, e.scenario, c, nullptr, {"armctl (test)", label}));
  }
  return e;
}

// The largest |a - b| relative to max(1, |b|) over the run.
struct LawAgreement {
  double torque = 0.0, law_state = 0.0;
  /// The float build's largest excess over its stated bound (negative: within it), N m.
  double float_excess = -1.0;
  size_t samples = 0;
  int saturated = 0;  // samples at which the limit clamped a torque
};

// The unit replayed on the library's samples of `reference`, run for t_end from x0.
LawAgreement ReplayOnUnit(const TrackingUnits& e, const codegen::ExportUnit& unit,
                          const control::JointReference& reference, const Eigen::VectorXd& x0,
                          double t_end, const std::string& compiler, bool with_float) {
  const study::ControllerDesign& c = *e.designs.FindController(unit.controller);
  study::TrackingController law(std::get<study::TrackingLawOf>(c.law()).make(), reference,
                                c.operating_point().head(unit.joints));
  RecordingLaw recording(&law);
  model::ChainDynamics dynamics(e.scenario.robot->chain);
  sim::ChainSimulationOptions o;
  o.t_end = t_end;
  o.output_dt = unit.sample_time;
  o.sample_time = unit.sample_time;
  o.torque_limit = unit.torque_limit;
  const sim::ChainSimulationResult run = sim::SimulateChain(dynamics, recording, x0, o);
  EXPECT_TRUE(run.ok()) << unit.name << ": " << run.message;
  CompiledUnit compiled(e.dir, unit.name, compiler, false);
  std::optional<CompiledUnit> single;
  if (with_float) single.emplace(e.dir, unit.name, compiler, true);
  compiled.Init();
  if (single) single->Init();
  LawAgreement a;
  const Eigen::VectorXd limit = *unit.torque_limit;
  for (const LawSample& s : recording.samples) {
    const control::DesiredMotion d = law.DesiredAt(s.t);
    compiled.SetDesired(d.q, d.qd, d.qdd);
    const Eigen::VectorXd u = compiled.Step(s.x);
    if (single) {
      single->SetDesired(d.q, d.qd, d.qdd);
      const Eigen::ArrayXd bound =
          codegen::kFloatTorqueAbs + codegen::kFloatTorqueRel * u.array().abs();
      a.float_excess =
          std::max(a.float_excess, ((single->Step(s.x) - u).array().abs() - bound).maxCoeff());
    }
    const Eigen::VectorXd w = compiled.LawState();  // w_k, the state this torque used
    const Eigen::VectorXd clamped = s.u.cwiseMax(-limit).cwiseMin(limit);
    if (clamped != s.u) ++a.saturated;
    a.torque = std::max(a.torque, (u - clamped).cwiseAbs().maxCoeff() /
                                      std::max(1.0, clamped.cwiseAbs().maxCoeff()));
    EXPECT_EQ(w.size(), s.w.size());
    if (w.size() > 0 && w.size() == s.w.size()) {
      a.law_state = std::max(
          a.law_state, (w - s.w).cwiseAbs().maxCoeff() / std::max(1.0, s.w.cwiseAbs().maxCoeff()));
    }
  }
  a.samples = recording.samples.size();
  return a;
}

void ExpectEveryUnitAgrees(const TrackingUnits& e, const control::JointReference& reference,
                           const Eigen::VectorXd& x0, double t_end, size_t units) {
  ASSERT_EQ(e.units.size(), units);
  for (const auto& unit : e.units) {
    for (const char* compiler : {ARMCTL_TEST_GCC, ARMCTL_TEST_CLANG}) {
      SCOPED_TRACE(unit.name + " by " + compiler);
      // The float build (by one compiler): within its stated bound of the double's torques.
      const bool with_float = std::string(compiler) == ARMCTL_TEST_GCC;
      const LawAgreement a = ReplayOnUnit(e, unit, reference, x0, t_end, compiler, with_float);
      EXPECT_GE(a.samples, static_cast<size_t>(t_end / unit.sample_time));
      EXPECT_LE(a.torque, 1e-12);
      EXPECT_LE(a.law_state, 1e-12);
      EXPECT_LT(a.float_excess, 0.0) << "the float build beyond its bound";
      // Some samples at the limit and most not, so that the clamp hides no difference.
      EXPECT_LT(a.saturated, static_cast<int>(a.samples / 2));
    }
  }
}

TEST(ExportedTrackingTest, TheThesisArmsLawsAreTheLibrarysToRounding) {
  TrackingUnits e = ExportTracking(
      scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/manipulators.toml"),
      "codegen-tracking-thesis");
  // The lqr unit is another test's; the model-based laws and PD plus gravity here.
  std::erase_if(e.units, [](const codegen::ExportUnit& u) { return u.controller == "lqr"; });
  const control::SinusoidReference sinusoid{Eigen::Vector2d(0.1, -0.2), Eigen::Vector2d(0.3, 0.2),
                                            Eigen::Vector2d(0.5, 0.8)};
  // Off the reference at the start, so that the first samples saturate joint 2's 15 N m.
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(4);
  x0.head(2) << 0.4, -0.6;
  ExpectEveryUnitAgrees(e, sinusoid, x0, 3.0, 5);
  // The clamp is exercised: the start saturates joint 2's 15 N m under some of the laws.
  int saturating = 0;
  for (const auto& unit : e.units) {
    saturating += ReplayOnUnit(e, unit, sinusoid, x0, 0.2, ARMCTL_TEST_GCC, false).saturated > 0;
  }
  EXPECT_GT(saturating, 0);
}

TEST(ExportedTrackingTest, ASpatialArmWithAPrismaticJointAndFriction) {
  // Joint b slides along (0, 1, 1) with damping and Coulomb friction; the arm's frames turn.
  const std::filesystem::path source =
      std::filesystem::path(testing::SourceDir()) / "tests/data/robot.toml";
  const scenario::Scenario s = scenario::ParseScenario(R"(
[robot]
urdf = "urdf/three_joints.urdf"

[[controller]]
name = "ct_pid"
type = "computed-torque"
at = [0.3, 0.05, 0.2]
natural_frequency = 10
damping_ratio = 1
Ki = [50, 50, 50]

[[controller]]
name = "pdg"
type = "pd-gravity"
at = [0.3, 0.05, 0.2]
kp = [60, 60, 2]
kd = [8, 8, 0.05]

[[controller]]
name = "smc"
type = "sliding-mode"
at = [0.3, 0.05, 0.2]
lambda = 6
eta = 3
boundary_layer = 0.05

[[controller]]
name = "passivity"
type = "passivity"
at = [0.3, 0.05, 0.2]
lambda = 6
Kd = [2, 2, 0.05]

[[controller]]
name = "adaptive"
type = "adaptive"
at = [0.3, 0.05, 0.2]
lambda = 6
Kd = [2, 2, 0.05]
gamma = 0.05
)",
                                                       source.string());
  // Its 10 N m efforts hold the arm's 4 kg by saturating at every sample: a wider limit here,
  // so that the torques are compared unclamped. The last link's 0.001 kg m^2 takes a small Kd
  // (Kd T / M < 2 at 1 kHz) and the adaptation a small gamma: at gamma 0.5 the estimates'
  // forward-Euler update at 1 kHz drives this arm out of its travel, which the continuous law
  // does not (docs/tracking.md).
  const TrackingUnits e = ExportTracking(s, "codegen-tracking-spatial", 200.0);
  const control::SinusoidReference sinusoid{Eigen::Vector3d(0.3, 0.05, 0.2),
                                            Eigen::Vector3d(0.4, 0.1, 0.8),
                                            Eigen::Vector3d(0.5, 0.7, 0.9)};
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  x0.head(3) << 0.1, 0.0, -0.3;
  ExpectEveryUnitAgrees(e, sinusoid, x0, 2.0, 5);
}

TEST(ExportedTrackingTest, ThePandasSevenJoints) {
  const scenario::Scenario s = testing::RobotScenario("panda.urdf", R"(
[[controller]]
name = "ct"
type = "computed-torque"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
natural_frequency = 15
damping_ratio = 1

[[controller]]
name = "passivity"
type = "passivity"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
lambda = 10
Kd = 5

[[controller]]
name = "adaptive"
type = "adaptive"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
lambda = 10
Kd = 5
gamma = 1
)");
  const TrackingUnits e = ExportTracking(s, "codegen-tracking-panda");
  Eigen::VectorXd ready(7);
  ready << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  const control::SinusoidReference sinusoid{ready, Eigen::VectorXd::Constant(7, 0.2),
                                            Eigen::VectorXd::LinSpaced(7, 0.3, 0.9)};
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head(7) = ready + Eigen::VectorXd::Constant(7, 0.05);
  ExpectEveryUnitAgrees(e, sinusoid, x0, 1.0, 3);
}

}  // namespace
}  // namespace armctl
