#include "armctl/mujoco/mujoco_plant.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <numbers>

#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/simulator.hpp"
#include "support/test_support.hpp"

namespace armctl::mujoco {
namespace {

constexpr double kPi = std::numbers::pi;

// The thesis's Kpp1 (poles -5 [10 10 1 1]) about the upright position.
sim::StateFeedbackController Kpp1Controller(const model::ArmParameters& p) {
  const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, {0.0, 0.0});
  Eigen::VectorXcd poles(4);
  poles << -50, -50, -5, -5;
  return sim::StateFeedbackController(control::PlacePoles(lin.sys.A, lin.sys.B, poles).K, lin.x0,
                                      lin.u0);
}

// MuJoCo knows nothing of our Euler-Lagrange derivation: agreement is evidence for both.
TEST(MujocoPlantTest, NaturalResponseAgreesWithTheModel) {
  for (const auto& p : {model::ArmParameters{}, testing::OtherArm()}) {
    auto m = std::make_shared<const MujocoModel>(p, 1e-4);
    MujocoPlant mj(m);
    sim::NonlinearPlant analytic(p);
    sim::SimulationOptions o;
    o.t_end = 1.0;
    o.rel_tol = o.abs_tol = 1e-12;
    for (const model::Vector4d& x0 :
         {model::Vector4d(0.1, 0, 0, 0), model::Vector4d(kPi / 2, kPi / 2, 0, 0),
          model::Vector4d(0.0, kPi / 2, 1.0, -2.0)}) {
      const sim::SimulationResult a = sim::Simulate({&mj, nullptr, nullptr, x0}, o);
      const sim::SimulationResult b = sim::Simulate({&analytic, nullptr, nullptr, x0}, o);
      ASSERT_TRUE(a.ok() && b.ok()) << a.message;
      EXPECT_LT((a.x.leftCols(2) - b.x.leftCols(2)).cwiseAbs().maxCoeff(), 1e-6) << x0.transpose();
      EXPECT_GT((a.x - a.x.row(0).replicate(a.x.rows(), 1)).cwiseAbs().maxCoeff(),
                0.1);  // it moved
    }
  }
}

// Closed loop: the input is held over each physics step (zero-order hold), a first-order
// error in the step h. The tolerance is justified by that convergence: the difference must
// shrink at least 5x from h = 1e-3 to 1e-4, and be below 1e-3 rad at 1e-4.
TEST(MujocoPlantTest, ClosedLoopConvergesToTheModelAsTheStepShrinks) {
  const model::ArmParameters p;
  const sim::StateFeedbackController ctrl = Kpp1Controller(p);
  sim::NonlinearPlant analytic(p);
  sim::SimulationOptions o;
  o.t_end = 2.0;
  const model::Vector4d x0(0.6, -0.4, 0, 0);
  const sim::SimulationResult ref = sim::Simulate({&analytic, &ctrl, nullptr, x0}, o);
  double previous = 1e300;
  for (double h : {1e-3, 1e-4}) {
    MujocoPlant mj(std::make_shared<const MujocoModel>(p, h));
    const sim::SimulationResult r = sim::Simulate({&mj, &ctrl, nullptr, x0}, o);
    ASSERT_TRUE(r.ok()) << r.message;
    const double err = (r.x.leftCols(2) - ref.x.leftCols(2)).cwiseAbs().maxCoeff();
    EXPECT_LT(err, previous / 5.0) << "h = " << h;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

// An absurd gain makes MuJoCo's integration blow up: the run ends as failed with MuJoCo's
// message, and the process is still here.
// The velocity limit on MuJoCo has the semantics of the ODE plants' saturated integrator
// (held joint: zero acceleration, the other joint its free one), so a run that rides the limit
// converges to the event-located analytic run as the physics step shrinks, never exceeds the
// limit, and spends the same time at it. (A clamp after each step instead was 8e-4 rad off on
// fig3_7a at 1e-4 s, and 0.95 rad on the thesis's LQR1 run fig3_6a; now 1.3e-4 and 2e-3.)
TEST(MujocoPlantTest, VelocityLimitConvergesToTheSaturatedIntegrator) {
  const model::ArmParameters p;
  const sim::StateFeedbackController ctrl = Kpp1Controller(p);
  sim::NonlinearPlant analytic(p);
  sim::SimulationOptions o;
  o.t_end = 1.0;
  o.velocity_limit = Eigen::Vector2d::Constant(5.0);
  const model::Vector4d x0(1.5707963267948966, 1.5707963267948966, 0, 0);
  const sim::SimulationResult ref = sim::Simulate({&analytic, &ctrl, nullptr, x0}, o);
  ASSERT_TRUE(ref.ok()) << ref.message;
  ASSERT_GT(ref.time_at_velocity_limit.maxCoeff(), 0.05);  // the run does ride the limit
  double previous = 1e300;
  for (double h : {1e-3, 1e-4}) {
    MujocoPlant mj(std::make_shared<const MujocoModel>(p, h));
    const sim::SimulationResult r = sim::Simulate({&mj, &ctrl, nullptr, x0}, o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LE(r.x.rightCols(2).cwiseAbs().maxCoeff(), 5.0);
    const double err = (r.x.leftCols(2) - ref.x.leftCols(2)).cwiseAbs().maxCoeff();
    EXPECT_LT(err, previous / 3.0) << "h = " << h;
    previous = err;
    if (h == 1e-4) {
      EXPECT_LT((r.time_at_velocity_limit - ref.time_at_velocity_limit).cwiseAbs().maxCoeff(),
                1e-3);
    }
  }
  EXPECT_LT(previous, 5e-4);
}

TEST(MujocoPlantTest, EngineFailureIsAStatusNotAnExit) {
  const model::ArmParameters p;
  const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, {0.0, 0.0});
  Eigen::Matrix<double, 2, 4> K = Eigen::Matrix<double, 2, 4>::Zero();
  K(0, 0) = K(1, 1) = 1e12;
  sim::StateFeedbackController ctrl(K, lin.x0, lin.u0);
  MujocoPlant mj(std::make_shared<const MujocoModel>(p, 1e-3));
  sim::SimulationOptions o;
  o.t_end = 1.0;
  const sim::SimulationResult r =
      sim::Simulate({&mj, &ctrl, nullptr, model::Vector4d(0.3, 0.3, 0, 0)}, o);
  EXPECT_EQ(r.status, sim::SimulationStatus::kFailed);
  EXPECT_NE(r.message.find("MuJoCo"), std::string::npos) << r.message;
  EXPECT_TRUE(r.x.allFinite());
}

TEST(MujocoCliTest, MjcfAndValidate) {
  const auto mjcf = testing::RunCli("mjcf");
  ASSERT_EQ(mjcf.exit_code, 0) << mjcf.err;
  EXPECT_NE(mjcf.out.find("<mujoco"), std::string::npos);
  EXPECT_NE(mjcf.out.find("name=\"q2\""), std::string::npos);
  EXPECT_NE(mjcf.out.find("mass=\"23.902\""), std::string::npos);
  EXPECT_EQ(testing::RunCli("mjcf --timestep -1").exit_code, 2);
}

// validate runs both plants under one sampled controller (ZOH at the MuJoCo step): on every
// thesis run whose velocity stays free (no velocity limit), the plants then agree to 1e-6 rad
// and 1e-4 rad/s, and the controlled runs show that sampling alone moves the model more than the
// plant does. (With the velocity limit MuJoCo's switches fall on step boundaries: first order
// in the step, reported, not bounded here.)
TEST(MujocoCliTest, ValidateSeparatesThePlantFromTheSampling) {
  const auto r = testing::RunCli("validate --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const scenario::Scenario thesis = scenario::ThesisScenario();
  int free_runs = 0;
  for (const auto& [name, entry] : j["validation"].items()) {
    ASSERT_EQ(entry["status"], "ok") << name << ": " << entry["message"];
    EXPECT_EQ(entry["sample_time"].get<double>(), 1e-4) << name;
    const auto plant = entry["max_abs_diff"].get<std::vector<double>>();
    const auto sampling = entry["sampling_diff"].get<std::vector<double>>();
    ASSERT_EQ(plant.size(), 4u);
    ASSERT_EQ(sampling.size(), 4u);
    const scenario::SimulationSpec* spec = thesis.FindSimulation(name);
    ASSERT_NE(spec, nullptr) << name;
    if (spec->options.velocity_limit) continue;
    ++free_runs;
    EXPECT_LT(std::max(plant[0], plant[1]), 1e-6) << name;
    EXPECT_LT(std::max(plant[2], plant[3]), 1e-4) << name;
    if (spec->controller) {
      EXPECT_GT(sampling[0] + sampling[1], plant[0] + plant[1]) << name;
    }
  }
  EXPECT_GE(free_runs, 5);
}

}  // namespace
}  // namespace armctl::mujoco
