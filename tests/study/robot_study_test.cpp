// A scenario's [robot] (issue 37): the arm read from its URDF, designed on and simulated on as
// the 2-link [plant] is. The thesis arm as a robot must give the thesis scenario's designs and
// runs (the closed form and the chain's algorithms are independent implementations); on the
// 7-axis Panda the designs are checked by their own properties (poles of A - B K, the Riccati
// equation), MuJoCo against the chain under one digital controller, and the observer's
// estimate against the true state.

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/simulate.hpp"
#include "support/random_chain.hpp"
#include "support/robot_scenario.hpp"

namespace armctl::study {
namespace {

using testing::ArmFile;
using testing::RelativeError;
using testing::RobotScenario;

// The tables both forms of the thesis arm share: the thesis's lqr1, pp1 and its observer, and
// runs from its initial state on the nonlinear model, the linearisation, with the observer.
constexpr const char* kThesisTables = R"(
[[controller]]
name = "lqr1"
type = "lqr"
Q = [1e9, 1e9, 1e3, 1e3]
R = [1, 1]

[[controller]]
name = "pp1"
type = "place"
at = [0.1, -0.2]
poles = [-50, -50, -5, -5]

[[observer]]
name = "obs"
type = "lqr"
Q = [1e6, 1e6, 1e6, 1e6]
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
name = "placed"
plant = "nonlinear"
controller = "pp1"
x0 = [0.3, -0.1, 0, 0]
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

[[simulation]]
name = "observed"
plant = "nonlinear"
controller = "lqr1"
observer = "obs"
x0 = [0.2, 0.1, 0, 0]
xhat0 = [0, 0, 0, 0]
t_end = 1.5
output_dt = 0.01
torque_limit = "none"

# A digital controller with a delay and noisy sensors (one noise stream, draw for draw), and
# the pair on the held noisy readings with a full period's delay.
[[simulation]]
name = "sensed"
plant = "nonlinear"
controller = "pp1"
x0 = [0.3, -0.1, 0, 0]
t_end = 1.5
output_dt = 0.01
torque_limit = "none"
sample_time = 5e-3
delay = 2e-3
sensor = { noise_std = [1e-4, 1e-4, 1e-3, 1e-3], velocity = "measured", seed = 5 }

[[simulation]]
name = "observed_sensed"
plant = "nonlinear"
controller = "pp1"
observer = "obs"
x0 = [0.3, -0.1, 0, 0]
xhat0 = [0.1, -0.2, 0, 0]
t_end = 1.5
output_dt = 0.01
torque_limit = "none"
sample_time = 5e-3
delay = 5e-3
sensor = { noise_std = [1e-4, 1e-4, 0, 0], velocity = "difference", seed = 6 }
)";

TEST(RobotScenario, AnArmFromItsUrdfOrItsMjcfIsOneArm) {
  // urdfdom and MuJoCo's compiler read the two files; the designs on them agree.
  constexpr const char* kTables = R"(
[[controller]]
name = "lqr"
type = "lqr"
at = [0.3, -0.2, 0.1]
Q = [100, 100, 100, 1, 1, 1]
R = [1, 1, 1]
)";
  const scenario::Scenario urdf = RobotScenario("planar3.urdf", kTables);
  const scenario::Scenario mjcf = RobotScenario("planar3.xml", kTables, "mjcf");
  EXPECT_EQ(mjcf.robot->format, "mjcf");
  const ControllerDesign a = DesignController(urdf, urdf.controllers[0]);
  const ControllerDesign b = DesignController(mjcf, mjcf.controllers[0]);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(RelativeError(*a.K(), *b.K()), 1e-9);
  EXPECT_LT(RelativeError(a.linearization.u0, b.linearization.u0), 1e-12);
}

TEST(RobotScenario, TheThesisArmAsARobotDesignsAndRunsAsThePlantDoes) {
  const scenario::Scenario plant = scenario::ParseScenario(kThesisTables, "plant.toml");
  const scenario::Scenario robot = RobotScenario("thesis_arm.urdf", kThesisTables);
  ASSERT_EQ(robot.joints(), 2);
  const DesignSet a = DesignAll(plant), b = DesignAll(robot);
  for (const char* name : {"lqr1", "pp1"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(a.FindController(name)->ok() && b.FindController(name)->ok());
    EXPECT_LT(RelativeError(*a.FindController(name)->K(), *b.FindController(name)->K()), 1e-9);
    EXPECT_LT(RelativeError(a.FindController(name)->linearization.u0,
                            b.FindController(name)->linearization.u0),
              1e-12);
  }
  EXPECT_LT(
      RelativeError(a.FindObserver("obs")->luenberger()->L, b.FindObserver("obs")->luenberger()->L),
      1e-9);
  const std::vector<SimulationRun> ra = RunSimulations(plant, a), rb = RunSimulations(robot, b);
  ASSERT_EQ(ra.size(), rb.size());
  for (size_t i = 0; i < ra.size(); ++i) {
    SCOPED_TRACE(ra[i].spec->name);
    ASSERT_TRUE(Finished(ra[i]) && Finished(rb[i])) << rb[i].result.message;
    ASSERT_EQ(ra[i].result.x.rows(), rb[i].result.x.rows());
    // Two integrations of two implementations of one arm, each to rel_tol 1e-8.
    EXPECT_LT((ra[i].result.x - rb[i].result.x).cwiseAbs().maxCoeff(), 1e-5);
    EXPECT_LT((ra[i].result.u - rb[i].result.u).cwiseAbs().maxCoeff(),
              1e-5 * std::max(1.0, ra[i].result.u.cwiseAbs().maxCoeff()));
    ASSERT_TRUE(ra[i].metrics && rb[i].metrics);
    ASSERT_TRUE(ra[i].metrics->position_settling_time && rb[i].metrics->position_settling_time);
    EXPECT_NEAR(*ra[i].metrics->position_settling_time, *rb[i].metrics->position_settling_time,
                1e-3);
    EXPECT_EQ(ToCsv(rb[i].result).substr(0, 20), ToCsv(ra[i].result).substr(0, 20));
  }
}

constexpr const char* kPandaTables = R"(
[[controller]]
name = "lqr"
type = "lqr"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
Q = [400, 400, 400, 400, 100, 100, 100, 1, 1, 1, 1, 0.1, 0.1, 0.1]
R = [1, 1, 1, 1, 1, 1, 1]

[[controller]]
name = "place"
type = "place"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
poles = [-8, -8.5, -9, -9.5, -10, -10.5, -11, -11.5, -12, -12.5, -13, -13.5, -14, -14.5]

[[observer]]
name = "luenberger"
type = "place"
at = [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
poles = [-40, -41, -42, -43, -44, -45, -46, -47, -48, -49, -50, -51, -52, -53]

[[simulation]]
name = "chain"
plant = "nonlinear"
controller = "lqr"
sample_time = 1e-3
x0 = [0.1, -0.685, 0.1, -2.256, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
t_end = 2
output_dt = 0.01

[[simulation]]
name = "mujoco"
plant = "mujoco"
mujoco_timestep = 1e-4
sample_time = 1e-3
controller = "lqr"
x0 = [0.1, -0.685, 0.1, -2.256, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
t_end = 2
output_dt = 0.01

[[simulation]]
name = "observed"
plant = "nonlinear"
controller = "place"
observer = "luenberger"
x0 = [0.1, -0.685, 0.1, -2.256, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
xhat0 = [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
t_end = 2
output_dt = 0.01
)";

TEST(RobotScenario, PandaDesignsHaveTheirPropertiesAndKIsNRowsOf2N) {
  const scenario::Scenario s = RobotScenario("panda.urdf", kPandaTables);
  const DesignSet d = DesignAll(s);
  for (const ControllerDesign& c : d.controllers) {
    SCOPED_TRACE(c.name);
    ASSERT_TRUE(c.ok()) << c.message();
    const Eigen::MatrixXd& K = *c.K();
    ASSERT_EQ(K.rows(), 7);
    ASSERT_EQ(K.cols(), 14);
    EXPECT_TRUE(c.stable);
    // The poles it reports are those of its loop, recomputed here.
    const linear::StateSpace& sys = c.linearization.sys;
    Eigen::VectorXcd poles = (sys.A - sys.B * K).eigenvalues();
    Eigen::VectorXcd reported = *c.closed_loop_poles();
    const auto by_value = [](std::complex<double> x, std::complex<double> y) {
      return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag();
    };
    std::sort(poles.begin(), poles.end(), by_value);
    std::sort(reported.begin(), reported.end(), by_value);
    EXPECT_LT((poles - reported).cwiseAbs().maxCoeff(), 1e-6 * reported.cwiseAbs().maxCoeff());
    EXPECT_LT(poles.real().maxCoeff(), 0.0);
  }
  // The LQR's P solves its Riccati equation.
  const ControllerDesign& lqr = *d.FindController("lqr");
  const Eigen::MatrixXd& P = *lqr.riccati_P();
  const linear::StateSpace& sys = lqr.linearization.sys;
  Eigen::VectorXd q(14);
  q << 400, 400, 400, 400, 100, 100, 100, 1, 1, 1, 1, 0.1, 0.1, 0.1;
  const Eigen::MatrixXd residual = sys.A.transpose() * P + P * sys.A -
                                   P * sys.B * sys.B.transpose() * P +
                                   Eigen::MatrixXd(q.asDiagonal());
  EXPECT_LT(residual.norm() / P.norm(), 1e-10);
  const control::ObserverDesign& obs = *d.FindObserver("luenberger")->luenberger();
  EXPECT_LT((sys.A - obs.L * sys.C).eigenvalues().real().maxCoeff(), -39.9);
}

TEST(RobotScenario, PandaRunsAgreeInMujocoAndTheObserverConverges) {
  const scenario::Scenario s = RobotScenario("panda.urdf", kPandaTables);
  const std::vector<SimulationRun> runs = RunSimulations(s, DesignAll(s));
  ASSERT_EQ(runs.size(), 3u);
  for (const SimulationRun& run : runs) {
    SCOPED_TRACE(run.spec->name);
    ASSERT_TRUE(Finished(run)) << run.result.message;
    ASSERT_EQ(run.result.x.cols(), 14);
    ASSERT_EQ(run.result.u.cols(), 7);
    EXPECT_TRUE(RunSucceeded(run));
    // The data sheet's torques bound every applied one.
    const Eigen::VectorXd& limit = *run.spec->joint_torque_limit;
    for (Eigen::Index i = 0; i < 7; ++i) {
      EXPECT_LE(run.result.u.col(i).cwiseAbs().maxCoeff(), limit(i) * (1 + 1e-12));
    }
  }
  // One digital controller on two engines of one arm: MuJoCo's RK4 at 0.1 ms against dopri5.
  EXPECT_LT((runs[0].result.x - runs[1].result.x).cwiseAbs().maxCoeff(), 1e-6);
  // The estimate meets the state: from 0.1 rad off to within 1e-6 rad by the end.
  const sim::SimulationResult& r = runs[2].result;
  ASSERT_EQ(r.xhat.cols(), 14);
  const Eigen::Index last = r.t.size() - 1;
  EXPECT_GT((r.x.row(0) - r.xhat.row(0)).cwiseAbs().maxCoeff(), 0.09);
  EXPECT_LT((r.x.row(last) - r.xhat.row(last)).cwiseAbs().maxCoeff(), 1e-6);
  const std::string csv = ToCsv(r);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,q1,q2,q3,q4,q5,q6,q7,dq1,dq2,dq3,dq4,dq5,dq6,dq7,u1,u2,u3,u4,u5,u6,u7,qh1,qh2,qh3,"
            "qh4,qh5,qh6,qh7,dqh1,dqh2,dqh3,dqh4,dqh5,dqh6,dqh7");
}

TEST(RobotScenario, WithoutEndStopsTheArmFallsAlikeOnBothEnginesAndSaysItLeftItsTravel) {
  // The Panda let go at its ready pose, no controller: gravity swings it out of its travel.
  constexpr const char* kFall = R"(
[[simulation]]
name = "chain"
plant = "nonlinear"
sample_time = 1e-3
x0 = [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
t_end = 0.8
output_dt = 0.01

[[simulation]]
name = "mujoco"
plant = "mujoco"
mujoco_timestep = 1e-4
sample_time = 1e-3
x0 = [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0, 0, 0, 0, 0, 0, 0]
t_end = 0.8
output_dt = 0.01
)";
  const scenario::Scenario s = RobotScenario("panda.urdf", kFall);
  const std::vector<SimulationRun> runs = RunSimulations(s, DesignAll(s));
  for (const SimulationRun& run : runs) {
    SCOPED_TRACE(run.spec->name);
    ASSERT_TRUE(Finished(run)) << run.result.message;
    ASSERT_TRUE(run.left_travel);
    EXPECT_NE(StatusText(run).find("leaves its travel"), std::string::npos) << StatusText(run);
  }
  EXPECT_EQ(runs[0].left_travel->first, runs[1].left_travel->first);
  // No end stop in MuJoCo either: the same fall.
  EXPECT_LT((runs[0].result.x - runs[1].result.x).cwiseAbs().maxCoeff(), 1e-6);
}

constexpr const char* kPlanar3Regions = R"(
[[controller]]
name = "lqr"
type = "lqr"
at = [0.1, -0.1, 0.05]
Q = [100, 100, 100, 1, 1, 1]
R = [1, 1, 1]

[[controller]]
name = "unstable"
type = "place"
poles = [1, 2, 3, 4, 5, 6]

[[simulation]]
name = "start"
controller = "lqr"
x0 = [0.6, -0.3, 0.2, 0, 0, 0]
)";

TEST(RobotScenario, SampledRegionsAreTheRunsFromTheirSamples) {
  const scenario::Scenario s = RobotScenario("planar3.urdf", kPlanar3Regions);
  const DesignSet designs = DesignAll(s);
  RoaOptions o;
  o.samples = 40;
  o.seed = 7;
  o.threads = 2;
  const std::vector<RobotRegion> regions = SampleRobotRegions(s, o, designs);
  ASSERT_EQ(regions.size(), 2u);
  const RobotRegion& lqr = regions[0];
  // The box: about the operating point, the start and half as far again, the floors.
  EXPECT_LT((lqr.center.head(3) - Eigen::Vector3d(0.1, -0.1, 0.05)).norm(), 1e-15);
  EXPECT_NEAR(lqr.box(0), 1.5 * 0.5, 1e-12);
  EXPECT_EQ(lqr.box(1), 0.5);
  EXPECT_EQ(lqr.box(3), 2.0);
  for (const RobotRegionSample& sample : lqr.samples) {
    EXPECT_TRUE(((sample.x0 - lqr.center).cwiseAbs().array() <= lqr.box.array() + 1e-12).all());
  }
  // An unstable placement brings nothing back; the LQR does, from states it was not designed at.
  EXPECT_EQ(regions[1].converged, 0);
  EXPECT_GT(lqr.converged, 0);
  // One sample again, as a simulation of its own: the same end.
  const RobotRegionSample& first = lqr.samples.front();
  const std::string again = fmt::format(
      "{}\n[[simulation]]\nname = \"again\"\ncontroller = \"lqr\"\nx0 = [{}]\nt_end = 3\n"
      "output_dt = 0.01\n",
      kPlanar3Regions, fmt::join(first.x0.data(), first.x0.data() + 6, ", "));
  const scenario::Scenario s2 = RobotScenario("planar3.urdf", again);
  const std::vector<SimulationRun> runs = RunSimulations(s2, DesignAll(s2), {"again"});
  const RunEnd end = ClassifyRun(runs[0].result, lqr.center, o.converged_radius);
  EXPECT_EQ(end.outcome, first.outcome);
  // Seeded and independent of the threads.
  o.threads = 1;
  const std::vector<RobotRegion> serial = SampleRobotRegions(s, o, designs);
  for (size_t k = 0; k < lqr.samples.size(); ++k) {
    EXPECT_EQ(serial[0].samples[k].x0, lqr.samples[k].x0);
    EXPECT_EQ(serial[0].samples[k].outcome, lqr.samples[k].outcome);
  }
  EXPECT_THROW(SampleRobotRegions(scenario::ThesisScenario(), o, designs), std::invalid_argument);
  o.plant = scenario::PlantKind::kMujoco;
  EXPECT_THROW(SampleRobotRegions(s, o, designs), std::invalid_argument);
}

// A controller+observer pair's region: the runs from its samples with the estimate starting at
// the operating point, each the run of a simulation of its own; the box is its controller's.
TEST(RobotScenario, APairsRegionIsItsRunsFromTheOperatingPointsEstimate) {
  const std::string tables = std::string(kPlanar3Regions) + R"(
[[observer]]
name = "obs"
type = "place"
poles = [-20, -21, -22, -23, -24, -25]

[[simulation]]
name = "pair_start"
controller = "lqr"
observer = "obs"
x0 = [0.6, -0.3, 0.2, 0, 0, 0]
xhat0 = [0.1, -0.1, 0.05, 0, 0, 0]
)";
  const scenario::Scenario s = RobotScenario("planar3.urdf", tables);
  const DesignSet designs = DesignAll(s);
  RoaOptions o;
  o.samples = 12;
  o.seed = 3;
  o.threads = 2;
  o.only = {"lqr", "lqr+obs"};
  const std::vector<RobotRegion> regions = SampleRobotRegions(s, o, designs);
  ASSERT_EQ(regions.size(), 2u);
  const RobotRegion& pair = regions[1];
  EXPECT_EQ(pair.name, "lqr+obs");
  EXPECT_EQ(pair.controller, "lqr");
  EXPECT_EQ(pair.observer, std::optional<std::string>("obs"));
  EXPECT_EQ(pair.box, regions[0].box);
  EXPECT_EQ(pair.samples.front().x0, regions[0].samples.front().x0);  // one seed, one draw
  EXPECT_GT(pair.converged, 0);
  for (const size_t k : {size_t{0}, pair.samples.size() - 1}) {
    const RobotRegionSample& sample = pair.samples[k];
    const std::string again = fmt::format(
        "{}\n[[simulation]]\nname = \"again\"\ncontroller = \"lqr\"\nobserver = \"obs\"\n"
        "x0 = [{}]\nxhat0 = [{}]\nt_end = 3\noutput_dt = 0.01\n",
        tables, fmt::join(sample.x0.data(), sample.x0.data() + 6, ", "),
        fmt::join(pair.center.data(), pair.center.data() + 6, ", "));
    const scenario::Scenario s2 = RobotScenario("planar3.urdf", again);
    const std::vector<SimulationRun> runs = RunSimulations(s2, DesignAll(s2), {"again"});
    EXPECT_EQ(ClassifyRun(runs[0].result, pair.center, o.converged_radius).outcome, sample.outcome)
        << k;
  }
  o.only = {"lqr+nothing"};
  EXPECT_THROW(SampleRobotRegions(s, o, designs), std::invalid_argument);
}

TEST(RobotScenario, ADesignWhereTheMotorsCannotHoldTheArmSaysSo) {
  const std::string tables = R"(gravity = [0, 0, -100]
[[controller]]
name = "lqr"
type = "lqr"
at = [1.5, 0, 0]
Q = [100, 100, 100, 1, 1, 1]
R = [1, 1, 1]
)";
  const scenario::Scenario s = RobotScenario("planar3.urdf", tables);
  const ControllerDesign d = DesignController(s, s.controllers[0]);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(std::any_of(d.warnings.begin(), d.warnings.end(), [](const std::string& w) {
    return w.find("joint 1 needs") != std::string::npos &&
           w.find("beyond its effort 120") != std::string::npos;
  })) << fmt::format("{}", fmt::join(d.warnings, "; "));
}

TEST(RobotScenario, TheResolvedTomlReadsBackToTheSameStudy) {
  const scenario::Scenario s = RobotScenario("panda.urdf", kPandaTables);
  const scenario::Scenario back = scenario::ParseScenario(scenario::ToToml(s), "elsewhere.toml");
  ASSERT_TRUE(back.robot);
  EXPECT_EQ(back.joints(), 7);
  EXPECT_EQ(back.controllers[0].at, s.controllers[0].at);
  EXPECT_EQ(back.simulations[2].xhat0, s.simulations[2].xhat0);
  EXPECT_EQ(*back.simulations[0].joint_torque_limit, *s.simulations[0].joint_torque_limit);
  EXPECT_EQ(back.simulations[1].options.sampling->sample_time, 1e-3);
  EXPECT_EQ(scenario::ToToml(back), scenario::ToToml(s));
  // A digital run's delay and sensors, and an [identification] test, read back as they were.
  const scenario::Scenario t = RobotScenario("thesis_arm.urdf", std::string(kThesisTables) + R"(
[identification]
plant = "nonlinear"
limits = { u2 = 12 }
sensor = { noise_std = [1e-4, 2e-4, 0, 0], velocity = "difference", seed = 9 }
)");
  const scenario::Scenario t2 = scenario::ParseScenario(scenario::ToToml(t), "elsewhere.toml");
  ASSERT_EQ(t2.simulations.size(), t.simulations.size());
  for (size_t k = 0; k < t.simulations.size(); ++k) {
    SCOPED_TRACE(t.simulations[k].name);
    const auto& a = t.simulations[k].options.sampling;
    const auto& b = t2.simulations[k].options.sampling;
    ASSERT_EQ(a.has_value(), b.has_value());
    if (!a) continue;
    EXPECT_EQ(a->delay, b->delay);
    EXPECT_EQ(a->sensor.noise_std, b->sensor.noise_std);
    EXPECT_EQ(a->sensor.velocity, b->sensor.velocity);
    EXPECT_EQ(a->sensor.seed, b->sensor.seed);
  }
  EXPECT_EQ(t.simulations[4].options.sampling->delay, 2e-3);
  ASSERT_TRUE(t2.identification);
  EXPECT_EQ(t2.identification->limits.u_max, t.identification->limits.u_max);
  EXPECT_EQ(t2.identification->sampling.sensor.noise_std,
            t.identification->sampling.sensor.noise_std);
  EXPECT_EQ(scenario::ToToml(t2), scenario::ToToml(t));
}

}  // namespace
}  // namespace armctl::study
