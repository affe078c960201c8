// The exported C of a [robot]'s units (issue 37: n-state units), compiled by gcc with the strict
// C99 flags and run as the digital controller of the planar 3-link arm's chain: a controller
// alone against the library's own affine law in the same loop; a controller with its observer
// against a second implementation of the observer's discrete form, the continuous observer
// integrated over each period by fine RK4 steps with its torque and reading held; the float
// build within its stated bound of the double's torques on the same readings.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "armctl/codegen/c_export.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/study/design.hpp"
#include "codegen/compiled_unit.hpp"
#include "support/robot_scenario.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::CompiledUnit;

struct ExportedRobot {
  scenario::Scenario scenario;
  study::DesignSet designs;
  std::vector<codegen::ExportUnit> units;
  std::filesystem::path dir;
};

const ExportedRobot& Planar3() {
  static const ExportedRobot e = [] {
    ExportedRobot r;
    r.scenario = scenario::LoadScenarioFile(testing::SourceDir() + "/scenarios/planar3.toml");
    r.designs = study::DesignAll(r.scenario);
    r.units = codegen::PlanExport(r.scenario, {});
    r.dir = testing::MakeTempDir("codegen-robot");
    for (const auto& unit : r.units) {
      const study::ObserverDesign* o =
          unit.observer ? r.designs.FindObserver(*unit.observer) : nullptr;
      testing::WriteUnit(
          r.dir, unit.name,
          codegen::ExportC(unit, r.scenario, *r.designs.FindController(unit.controller), o,
                           {"armctl (test)", "planar3.toml"}));
    }
    return r;
  }();
  return e;
}

sim::ChainSimulationOptions DigitalOptions(const codegen::ExportUnit& unit) {
  sim::ChainSimulationOptions o;
  o.t_end = 3.0;
  o.output_dt = 1e-3;
  o.sample_time = unit.sample_time;
  o.torque_limit = unit.torque_limit;
  return o;
}

// A start off the controller's operating point, inside the joints' travel.
Eigen::VectorXd RobotStartOf(const study::ControllerDesign& c) {
  Eigen::VectorXd x0 = c.operating_point();
  x0.head(3) += Eigen::Vector3d(0.2, -0.1, 0.1);
  return x0;
}

TEST(ExportedRobotTest, UnitsHaveTheArmsSizesAndLimits) {
  const ExportedRobot& e = Planar3();
  ASSERT_EQ(e.units.size(), 3u);  // lqr, place, lqr_luenberger
  for (const auto& unit : e.units) {
    SCOPED_TRACE(unit.name);
    EXPECT_EQ(unit.joints, 3);
    EXPECT_EQ(unit.readings, unit.observer ? 3 : 6);
    ASSERT_TRUE(unit.torque_limit);
    EXPECT_EQ(*unit.torque_limit, *e.scenario.robot->efforts());
    CompiledUnit compiled(e.dir, unit.name, ARMCTL_TEST_GCC, false);
    EXPECT_EQ(compiled.states(), 6);
    EXPECT_EQ(compiled.torques(), 3);
    EXPECT_EQ(compiled.readings(), unit.readings);
  }
  // A controller no simulation runs: the arm file's efforts, saying so.
  const scenario::Scenario solo = testing::RobotScenario(
      "planar3.urdf",
      "[[controller]]\nname = \"solo\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n");
  const std::vector<codegen::ExportUnit> alone = codegen::PlanExport(solo, {});
  ASSERT_EQ(alone.size(), 1u);
  ASSERT_TRUE(alone[0].torque_limit);
  EXPECT_EQ(*alone[0].torque_limit, *solo.robot->efforts());
  EXPECT_EQ(alone[0].torque_limit_from, "the arm file's efforts");
  // A controller a simulation runs with torque_limit = "none": unlimited, as on the 2-link arm.
  const scenario::Scenario free = testing::RobotScenario(
      "planar3.urdf",
      "[[controller]]\nname = \"free\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n"
      "[[simulation]]\nname = \"r\"\ncontroller = \"free\"\ntorque_limit = \"none\"\n");
  const std::vector<codegen::ExportUnit> unlimited = codegen::PlanExport(free, {});
  ASSERT_EQ(unlimited.size(), 1u);
  EXPECT_FALSE(unlimited[0].torque_limit);
  // A torque limit of the wrong length is refused naming the field.
  codegen::ExportRequest request;
  request.torque_limit = Eigen::Vector2d(10, 10);
  try {
    codegen::PlanExport(e.scenario, request);
    ADD_FAILURE() << "two limits accepted for three joints";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("torque_limit: 2 entries for an arm of 3 joints"),
              std::string::npos)
        << error.what();
  }
}

// A run that frees a joint (torque_limit = [120, "none", 10]): the unit's limit is HUGE_VAL
// there, it compiles under the C99 flags, and its torque is the library's affine law clipped on
// the other joints only, ten times the file's effort on the free one.
TEST(ExportedRobotTest, AFreeJointIsUnlimitedInTheUnit) {
  const scenario::Scenario s = testing::RobotScenario(
      "planar3.urdf",
      "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1, 1, 1]\nR = [1, 1, 1]\n"
      "sample_time = 0.01\n[[simulation]]\nname = \"r\"\ncontroller = \"k\"\n"
      "sample_time = 0.01\ntorque_limit = [120, \"none\", 10]\n");
  const study::DesignSet designs = study::DesignAll(s);
  const std::vector<codegen::ExportUnit> units = codegen::PlanExport(s, {});
  ASSERT_EQ(units.size(), 1u);
  const codegen::ExportUnit& unit = units[0];
  ASSERT_TRUE(unit.torque_limit);
  EXPECT_TRUE(std::isinf((*unit.torque_limit)(1)));
  const study::ControllerDesign& c = *designs.FindController(unit.controller);
  const std::filesystem::path dir = testing::MakeTempDir("codegen-free-joint");
  const codegen::CFiles files =
      codegen::ExportC(unit, s, c, nullptr, {"armctl (test)", "free joint"});
  EXPECT_NE(files.header.find("_TORQUE_LIMIT {120.0, HUGE_VAL, 10.0}"), std::string::npos);
  testing::WriteUnit(dir, unit.name, files);
  // The header alone defines what its macro needs: a user's file of the limit compiles.
  {
    std::ofstream user(dir / "user.c");
    user << "#include \"" << unit.name << ".h\"\nconst double limit[" << unit.name
         << "_NU] = " << unit.name << "_TORQUE_LIMIT;\n";
  }
  std::vector<std::string> args = testing::kStrictC99;
  args.insert(args.end(), {"-c", "user.c", "-o", "user.o"});
  EXPECT_NO_THROW(testing::RunCompiler(ARMCTL_TEST_GCC, args, dir));
  CompiledUnit compiled(dir, unit.name, ARMCTL_TEST_GCC, false);
  compiled.Init();
  const linear::ArmLinearization& lin = c.linearization;
  Eigen::VectorXd x = lin.x0;
  x.head(3) += Eigen::Vector3d(40.0, -60.0, 30.0);  // far: every joint's law beyond its effort
  const Eigen::VectorXd law = lin.u0 - *c.K() * (x - lin.x0);
  const Eigen::VectorXd u = compiled.Step(x);
  ASSERT_GT(std::abs(law(1)), 10.0 * (*s.robot->efforts())(1));  // ten times the file's effort
  EXPECT_NEAR(u(1), law(1), 1e-9 * std::abs(law(1)));
  for (const Eigen::Index j : {0, 2}) {
    ASSERT_GT(std::abs(law(j)), (*unit.torque_limit)(j));
    EXPECT_EQ(u(j), std::copysign((*unit.torque_limit)(j), law(j)));
  }
}

TEST(ExportedRobotTest, AControllerRunsAsTheLibrarysAffineLawOnTheChain) {
  const ExportedRobot& e = Planar3();
  for (const auto& unit : e.units) {
    if (unit.observer) continue;
    SCOPED_TRACE(unit.name);
    const study::ControllerDesign& c = *e.designs.FindController(unit.controller);
    const linear::ArmLinearization& lin = c.linearization;
    const Eigen::MatrixXd K = *c.K();
    model::ChainDynamics dynamics(e.scenario.robot->chain);
    const sim::ChainSimulationOptions o = DigitalOptions(unit);
    const sim::ChainSimulationResult library = sim::SimulateChain(
        dynamics,
        [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
          u = lin.u0 - K * (x - lin.x0);
        },
        RobotStartOf(c), o);
    CompiledUnit compiled(e.dir, unit.name, ARMCTL_TEST_GCC, false);
    compiled.Init();
    int calls = 0;
    std::vector<Eigen::VectorXd> readings, torques;
    const sim::ChainSimulationResult exported = sim::SimulateChain(
        dynamics,
        [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
          u = compiled.Step(x);
          readings.push_back(x);
          torques.push_back(u);
          ++calls;
        },
        RobotStartOf(c), o);
    ASSERT_TRUE(library.ok() && exported.ok()) << library.message << exported.message;
    // t = 0, T, ..., 3 s, and at most one instant past the end (the integrator's last step
    // may cross one: its torque applies to no recorded sample).
    EXPECT_GE(calls, 3001);
    EXPECT_LE(calls, 3002);
    ASSERT_EQ(library.u.rows(), exported.u.rows());
    // The same arithmetic in another order (C's row sums against Eigen's product): rounding.
    EXPECT_LT((library.u - exported.u).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((library.x - exported.x).cwiseAbs().maxCoeff(), 1e-9);
    // The run reaches the operating point, and the limits held (the start saturates joint 3).
    EXPECT_LT((exported.x.bottomRows(1).transpose() - lin.x0).norm(), 1e-3);
    for (Eigen::Index j = 0; j < 3; ++j) {
      EXPECT_LE(exported.u.col(j).cwiseAbs().maxCoeff(), (*unit.torque_limit)(j));
    }
    // The float build on the same readings: within its stated bound of the double's torques.
    CompiledUnit single(e.dir, unit.name, ARMCTL_TEST_GCC, true);
    single.Init();
    double excess = -1.0;
    for (size_t k = 0; k < readings.size(); ++k) {
      const Eigen::VectorXd u = single.Step(readings[k]);
      const Eigen::ArrayXd bound =
          codegen::kFloatTorqueAbs + codegen::kFloatTorqueRel * torques[k].array().abs();
      excess = std::max(excess, ((u - torques[k]).array().abs() - bound).maxCoeff());
    }
    EXPECT_LT(excess, 0.0) << "the float build beyond its bound by " << excess << " N m";
  }
}

// xhat' = A (xhat - x0) + B (u - u0) + L (y - C xhat) over one period, u and y held: RK4 with
// 200 steps (|lambda h| < 1e-3 for the observer's fastest pole).
Eigen::VectorXd ContinuousObserverOverPeriod(const linear::ArmLinearization& lin,
                                             const Eigen::MatrixXd& L, Eigen::VectorXd xhat,
                                             const Eigen::VectorXd& u, const Eigen::VectorXd& y,
                                             double T) {
  const auto f = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
    return lin.sys.A * (z - lin.x0) + lin.sys.B * (u - lin.u0) + L * (y - lin.sys.C * z);
  };
  const int steps = 200;
  const double h = T / steps;
  for (int k = 0; k < steps; ++k) {
    const Eigen::VectorXd k1 = f(xhat), k2 = f(xhat + 0.5 * h * k1), k3 = f(xhat + 0.5 * h * k2),
                          k4 = f(xhat + h * k3);
    xhat += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return xhat;
}

TEST(ExportedRobotTest, AnObserverPairIsItsContinuousObserverHeldOverEachPeriod) {
  const ExportedRobot& e = Planar3();
  const codegen::ExportUnit* pair = nullptr;
  for (const auto& unit : e.units) {
    if (unit.observer) pair = &unit;
  }
  ASSERT_NE(pair, nullptr);
  const study::ControllerDesign& c = *e.designs.FindController(pair->controller);
  const study::ObserverDesign& obs = *e.designs.FindObserver(*pair->observer);
  const Eigen::MatrixXd K = *c.K(), L = obs.luenberger()->L;
  const linear::ArmLinearization& lin = obs.linearization;
  // The unit in the loop, its readings the joint angles; every reading and torque recorded.
  model::ChainDynamics dynamics(e.scenario.robot->chain);
  CompiledUnit compiled(e.dir, pair->name, ARMCTL_TEST_GCC, false);
  compiled.Init();
  std::vector<Eigen::VectorXd> readings, torques;
  const sim::ChainSimulationResult run = sim::SimulateChain(
      dynamics,
      [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
        readings.push_back(x.head(3));
        u = compiled.Step(x.head(3));
        torques.push_back(u);
      },
      RobotStartOf(c), DigitalOptions(*pair));
  ASSERT_TRUE(run.ok()) << run.message;
  EXPECT_LT((run.x.bottomRows(1).transpose() - c.linearization.x0).norm(), 1e-3);
  // The reference: the estimate from the operating point (NAME_init), the continuous observer
  // over each period with the previous torque and reading held, the law on it, clamped.
  Eigen::VectorXd xhat = c.operating_point();
  double worst = 0.0;
  for (size_t k = 0; k < torques.size(); ++k) {
    if (k > 0) {
      xhat = ContinuousObserverOverPeriod(lin, L, xhat, torques[k - 1], readings[k - 1],
                                          pair->sample_time);
    }
    Eigen::VectorXd u = c.linearization.u0 - K * (xhat - c.linearization.x0);
    u = u.cwiseMax(-*pair->torque_limit).cwiseMin(*pair->torque_limit);
    worst = std::max(worst, (u - torques[k]).cwiseAbs().maxCoeff());
  }
  // The zero-order hold by the matrix exponential against RK4 to its truncation (h^4 lambda^5
  // T) and rounding, over 3000 samples.
  EXPECT_LT(worst, 1e-8);
}

}  // namespace
}  // namespace armctl
