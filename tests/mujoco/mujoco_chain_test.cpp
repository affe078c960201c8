// armctl's chain algorithms against MuJoCo, an independent implementation, on the same files:
// the Panda's URDF read by urdfdom (armctl) and by MuJoCo gives the same inverse dynamics
// (mj_rne) and mass matrix (mj_fullM) at 1000 random states; an MJCF arm with offset joint
// anchors, a slide joint and a welded body, read into a chain by MujocoChain, agrees with
// MuJoCo the same way; bad models are refused naming the body or joint.

#include "armctl/mujoco/mujoco_chain.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include "armctl/control/lqr.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "support/random_chain.hpp"
#include "support/test_support.hpp"

namespace armctl::mujoco {
namespace {

using testing::RandomVector;
using testing::RelativeError;

// armctl's dynamics of `chain` against MuJoCo's of `reference` at `trials` random states, to
// `tolerance` relative.
void ExpectAgreement(const model::SerialChain& chain, MujocoChain& reference, int trials,
                     double tolerance = 1e-10) {
  model::SerialChain rigid = chain;  // mj_rne leaves the damping (a passive force) out
  for (auto& j : rigid.joints) j.damping = 0.0;
  model::ChainDynamics dyn(rigid);
  const int n = dyn.dof();
  std::mt19937 rng(37);
  double worst_id = 0.0, worst_m = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::VectorXd q = RandomVector(rng, n, 2.5), qd = RandomVector(rng, n, 3.0),
                          qdd = RandomVector(rng, n, 10.0);
    Eigen::VectorXd tau, tau_mj;
    dyn.InverseDynamics(q, qd, qdd, tau);
    reference.InverseDynamics(q, qd, qdd, tau_mj);
    Eigen::MatrixXd M, M_mj;
    dyn.MassMatrix(q, M);
    reference.MassMatrix(q, M_mj);
    worst_id = std::max(worst_id, RelativeError(tau, tau_mj));
    worst_m = std::max(worst_m, RelativeError(M, M_mj));
  }
  ::testing::Test::RecordProperty("worst_inverse_dynamics", fmt::format("{:.3g}", worst_id));
  ::testing::Test::RecordProperty("worst_mass_matrix", fmt::format("{:.3g}", worst_m));
  EXPECT_LT(worst_id, tolerance) << "inverse dynamics";
  EXPECT_LT(worst_m, tolerance) << "mass matrix";
}

using testing::ArmFile;

// The Panda as armctl reads it, given to MuJoCo as MJCF (ChainMjcf), at 1000 random states.
TEST(MujocoChainTest, PandaAgreesWithMujocosInverseDynamicsAndMassMatrix) {
  const model::SerialChain panda = model::LoadUrdf(ArmFile("panda.urdf"));
  MujocoChain mujoco(ChainMjcf(panda), "panda.xml");
  ASSERT_EQ(mujoco.dof(), 7);
  ExpectAgreement(panda, mujoco, 1000);
}

// MuJoCo reading the URDF itself: the same arm to its compiler's precision (it diagonalises a
// full inertia to about 1e-8), and its model read back as a chain is its own arm exactly.
TEST(MujocoChainTest, MujocoReadsThePandaUrdfAsTheSameArm) {
  MujocoChain mujoco(ArmFile("panda.urdf"));
  ASSERT_EQ(mujoco.dof(), 7);
  ExpectAgreement(model::LoadUrdf(ArmFile("panda.urdf")), mujoco, 200, 1e-6);
  ExpectAgreement(mujoco.chain(), mujoco, 200);
}

TEST(MujocoChainTest, ThesisArmUrdfAgreesWithMujoco) {
  MujocoChain mujoco(ArmFile("thesis_arm.urdf"));
  ExpectAgreement(model::LoadUrdf(ArmFile("thesis_arm.urdf")), mujoco, 200);
  // Forward dynamics with the damping: MuJoCo's passive force is armctl's D qd.
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("thesis_arm.urdf")));
  const Eigen::VectorXd q = Eigen::Vector2d(0.4, -1.2), qd = Eigen::Vector2d(1.5, -2.0),
                        tau = Eigen::Vector2d(20.0, -3.0);
  Eigen::VectorXd qdd, qdd_mj;
  dyn.ForwardDynamics(q, qd, tau, qdd);
  mujoco.ForwardDynamics(q, qd, tau, qdd_mj);
  EXPECT_LT(RelativeError(qdd, qdd_mj), 1e-10) << qdd.transpose() << " vs " << qdd_mj.transpose();
}

// An MJCF arm in MuJoCo's own idiom: joint anchors away from the body's origin, a slide joint,
// a welded tool body, inertias with their own frames, a motor per joint.
constexpr const char* kMjcfArm = R"(<mujoco model="mjcf arm">
  <compiler angle="radian"/>
  <option gravity="0.3 -0.2 -9.81"/>
  <worldbody>
    <body name="b1" pos="0 0 0.2" quat="0.9 0.1 0.2 0.3">
      <joint name="j1" type="hinge" axis="0 0 1" pos="0.01 0.02 0.03" damping="0.4"
             range="-2 2" limited="true"/>
      <inertial pos="0.02 0.01 0.1" quat="1 0.2 0 0.1" mass="3" diaginertia="0.05 0.04 0.02"/>
      <body name="b2" pos="0.1 0 0.3" quat="0.8 -0.3 0.1 0">
        <joint name="j2" type="hinge" axis="0 1 1" pos="0 0.05 0" damping="0.2"/>
        <inertial pos="0 0.05 0.1" mass="2" diaginertia="0.02 0.015 0.01"/>
        <body name="b3" pos="0 0.1 0.25">
          <joint name="j3" type="slide" axis="1 0.5 0" pos="0.02 0 0"/>
          <inertial pos="0.03 0 0.05" quat="0.7 0 0.7 0" mass="1" diaginertia="0.006 0.005 0.004"/>
          <body name="tool" pos="0 0 0.1" quat="0.9 0 0 0.4">
            <inertial pos="0 0.02 0.03" mass="0.5" diaginertia="0.002 0.0015 0.001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="j1" ctrllimited="true" ctrlrange="-1 1" gear="50"/>
    <motor joint="j2" forcelimited="true" forcerange="-0.3 0.3" gear="100"/>
    <motor joint="j3"/>
  </actuator>
</mujoco>
)";

std::filesystem::path WriteModel(const std::string& name, const std::string& xml) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "mujoco_chain_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << xml;
  return path;
}

TEST(MujocoChainTest, AnMjcfArmIsReadIntoTheChainMujocoSimulates) {
  MujocoChain mujoco(WriteModel("arm.xml", kMjcfArm));
  const model::SerialChain& chain = mujoco.chain();
  ASSERT_EQ(chain.dof(), 3);
  EXPECT_EQ(chain.joints[2].type, model::JointType::kPrismatic);
  EXPECT_EQ(chain.joints[0].limits.effort, 50.0);
  EXPECT_EQ(chain.joints[1].limits.effort, 30.0);
  EXPECT_FALSE(chain.joints[2].limits.effort.has_value());  // a motor without a range
  EXPECT_EQ(chain.joints[0].limits.lower, -2.0);
  EXPECT_EQ(chain.joints[0].damping, 0.4);
  ExpectAgreement(chain, mujoco, 300);
  // With damping, MuJoCo's forward dynamics.
  model::ChainDynamics dyn(chain);
  const Eigen::VectorXd q = Eigen::Vector3d(0.3, -0.7, 0.0), qd = Eigen::Vector3d(1, -2, 0.5),
                        tau = Eigen::Vector3d(5, -2, 1);
  Eigen::VectorXd qdd, qdd_mj;
  dyn.ForwardDynamics(q, qd, tau, qdd);
  mujoco.ForwardDynamics(q, qd, tau, qdd_mj);
  EXPECT_LT(RelativeError(qdd, qdd_mj), 1e-10);
}

// Under one digital controller (an LQR at 1 kHz, its torque held), the chain's simulation and
// MuJoCo's (RK4 at 0.1 ms on ChainMjcf of the same arm) agree: the MuJoCo check the thesis arm
// has (armctl validate), on the Panda.
TEST(MujocoChainTest, UnderOneDigitalControllerMujocoAndTheChainAgree) {
  const model::SerialChain panda = model::LoadUrdf(ArmFile("panda.urdf"));
  model::ChainDynamics dyn(panda);
  Eigen::VectorXd ready(7);
  ready << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  const linear::ChainLinearization lin = linear::LinearizeChain(dyn, ready);
  Eigen::VectorXd w(14);
  w << Eigen::VectorXd::Constant(7, 100.0), Eigen::VectorXd::Constant(7, 1.0);
  const control::LqrResult lqr = control::Lqr(lin.sys.A, lin.sys.B, Eigen::MatrixXd(w.asDiagonal()),
                                              Eigen::MatrixXd::Identity(7, 7));
  ASSERT_TRUE(lqr.ok()) << lqr.message;
  const sim::ChainLaw law = [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
    Eigen::VectorXd dx = x;
    dx.head(7) -= ready;
    u = lin.u0 - lqr.K * dx;
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head(7) = ready + Eigen::VectorXd::LinSpaced(7, 0.2, -0.2);
  sim::ChainSimulationOptions o;
  o.t_end = 1.0;
  o.output_dt = 0.01;
  o.sample_time = 1e-3;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-12;
  const sim::ChainSimulationResult chain = sim::SimulateChain(dyn, law, x0, o);
  MujocoChain mujoco(ChainMjcf(panda, 1e-4), "panda.xml");
  const sim::ChainSimulationResult mj = mujoco.Simulate(law, x0, o);
  ASSERT_TRUE(chain.ok()) << chain.message;
  ASSERT_TRUE(mj.ok()) << mj.message;
  ASSERT_EQ(chain.t.size(), mj.t.size());
  const double difference = (chain.x - mj.x).cwiseAbs().maxCoeff();
  ::testing::Test::RecordProperty("max_abs_diff", fmt::format("{:.3g}", difference));
  EXPECT_LT(difference, 1e-6);
  EXPECT_LT((chain.u - mj.u).cwiseAbs().maxCoeff(), 1e-4);
  // The law was sampled: between instants the torque is held.
  EXPECT_GT((chain.x.row(0) - chain.x.bottomRows(1)).norm(), 0.1);  // and the arm moved
  EXPECT_THROW(mujoco.Simulate(law, x0, sim::ChainSimulationOptions{}), std::invalid_argument);
}

// The same digital loop with an observer of the angles: the chain's simulator integrates the
// estimate with the plant (dopri5) on the held reading, MuJoCo advances it exactly over each
// physics step; the two loops agree as the state-feedback ones do.
TEST(MujocoChainTest, AnObserverRunsInMujocoAsOnTheChain) {
  const model::SerialChain chain = model::LoadUrdf(ArmFile("planar3.urdf"));
  model::ChainDynamics dyn(chain);
  const int n = 3;
  const linear::ArmLinearization lin =
      linear::AsArmLinearization(linear::LinearizeChain(dyn, Eigen::VectorXd::Zero(n)));
  const control::LqrResult lqr =
      control::Lqr(lin.sys.A, lin.sys.B, Eigen::MatrixXd::Identity(2 * n, 2 * n) * 10.0,
                   Eigen::MatrixXd::Identity(n, n));
  const control::LqrResult dual = control::Lqr(
      lin.sys.A.transpose(), Eigen::MatrixXd::Identity(n, 2 * n).transpose(),
      Eigen::MatrixXd::Identity(2 * n, 2 * n) * 100.0, Eigen::MatrixXd::Identity(n, n));
  ASSERT_TRUE(lqr.ok() && dual.ok());
  const Eigen::MatrixXd L = dual.K.transpose();
  const sim::ChainLaw law = [&](double, const Eigen::VectorXd& xhat, Eigen::VectorXd& u) {
    u = lin.u0 - lqr.K * (xhat - lin.x0);
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n), xhat0 = Eigen::VectorXd::Zero(2 * n);
  x0.head(n) << 0.3, -0.3, 0.2;
  sim::ChainSimulationOptions o;
  o.t_end = 2.0;
  o.output_dt = 0.01;
  o.sample_time = 2e-3;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-12;
  const sim::ChainObserver observer{&lin, &L, xhat0};
  sim::ChainLoopParts parts;
  parts.observer = observer;
  const sim::ChainSimulationResult ours = sim::SimulateChain(dyn, law, x0, o, parts);
  MujocoChain mujoco(ChainMjcf(chain, 1e-4, /*travel_limits=*/false), "planar3.xml");
  const sim::ChainSimulationResult mj = mujoco.Simulate(law, x0, o, &observer);
  ASSERT_TRUE(ours.ok()) << ours.message;
  ASSERT_TRUE(mj.ok()) << mj.message;
  ASSERT_EQ(ours.t.size(), mj.t.size());
  ASSERT_EQ(mj.xhat.rows(), mj.t.size());
  const double dx = (ours.x - mj.x).cwiseAbs().maxCoeff();
  const double dxhat = (ours.xhat - mj.xhat).cwiseAbs().maxCoeff();
  ::testing::Test::RecordProperty("max_abs_diff", fmt::format("{:.3g} {:.3g}", dx, dxhat));
  EXPECT_LT(dx, 1e-6);
  EXPECT_LT(dxhat, 1e-6);
  EXPECT_LT((ours.u - mj.u).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT(ours.x.row(0).norm(), 0.4);
  EXPECT_LT(ours.x.bottomRows(1).norm(), 0.2 * ours.x.row(0).norm());  // on the estimate's torque
  // The same loop with a delay of half a period and noisy angles, velocities differenced: one
  // noise stream on both engines, and with a full period's delay as well.
  for (const double delay : {1e-3, 2e-3}) {
    SCOPED_TRACE(delay);
    sim::ChainSimulationOptions d = o;
    d.delay = delay;
    d.sensor.noise_std = Eigen::VectorXd::Zero(2 * n);
    d.sensor.noise_std.head(n).setConstant(1e-4);
    d.sensor.velocity = sim::VelocitySource::kDifference;
    d.sensor.seed = 3;
    const sim::ChainSimulationResult a = sim::SimulateChain(dyn, law, x0, d, parts);
    const sim::ChainSimulationResult b = mujoco.Simulate(law, x0, d, &observer);
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    EXPECT_LT((a.x - b.x).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_LT((a.xhat - b.xhat).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_GT((a.x - ours.x).cwiseAbs().maxCoeff(), 1e-5);  // the delay and the noise tell
  }
  sim::ChainSimulationOptions off = o;
  off.delay = 1.5e-4;  // not a whole number of MuJoCo's steps
  EXPECT_THROW(mujoco.Simulate(law, x0, off, &observer), std::invalid_argument);
  Eigen::MatrixXd L2 = L.topRows(2);
  const sim::ChainObserver wrong{&lin, &L2, xhat0};
  EXPECT_THROW(mujoco.Simulate(law, x0, o, &wrong), std::invalid_argument);
}

// ChainMjcf carries each joint's Coulomb friction as MuJoCo's frictionloss (read back as the
// chain's friction), with its damping.
TEST(MujocoChainTest, ChainMjcfCarriesCoulombFriction) {
  model::SerialChain chain = model::LoadUrdf(ArmFile("planar3.urdf"));
  chain.joints[0].friction = 0.75;
  chain.joints[2].friction = 0.125;
  MujocoChain mujoco(ChainMjcf(chain), "friction.xml");
  for (size_t j = 0; j < chain.joints.size(); ++j) {
    EXPECT_EQ(mujoco.chain().joints[j].friction, chain.joints[j].friction) << j;
    EXPECT_EQ(mujoco.chain().joints[j].damping, chain.joints[j].damping) << j;
  }
}

// ChainMjcf writes names as XML: a joint named with markup still loads.
TEST(MujocoChainTest, ChainMjcfEscapesNames) {
  model::SerialChain chain = model::LoadUrdf(ArmFile("planar3.urdf"));
  chain.joints[1].name = R"(j&2"<x>')";
  chain.joints[1].link = "l&2";
  MujocoChain mujoco(ChainMjcf(chain), "escaped.xml");
  EXPECT_EQ(mujoco.chain().joints[1].name, chain.joints[1].name);
  ExpectAgreement(chain, mujoco, 20);
}

TEST(MujocoChainTest, ModelsThatAreNotOneSerialArmAreRefused) {
  const auto refusal = [](const std::string& name, const std::string& xml) {
    try {
      MujocoChain chain(WriteModel(name, xml));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const auto body = [](const char* inside) {
    return std::string(R"(<mujoco><worldbody><body name="b1">)") + inside +
           R"(<inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/></body></worldbody></mujoco>)";
  };
  EXPECT_NE(refusal("ball.xml", body(R"(<joint name="j" type="ball"/>)")).find("joint 'j'"),
            std::string::npos);
  EXPECT_NE(
      refusal("two.xml", body(R"(<joint name="a" axis="1 0 0"/><joint name="b" axis="0 1 0"/>)"))
          .find("2 joints"),
      std::string::npos);
  EXPECT_NE(refusal("armature.xml", body(R"(<joint name="j" armature="0.1"/>)")).find("armature"),
            std::string::npos);
  EXPECT_NE(refusal("free.xml", body(R"(<freejoint name="f"/>)")).find("ball or free"),
            std::string::npos);
  const std::string branched = R"(<mujoco><worldbody>
    <body name="a"><joint name="ja"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>
    <body name="b"><joint name="jb"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>
    </worldbody></mujoco>)";
  const std::string why = refusal("branched.xml", branched);
  EXPECT_NE(why.find("branches"), std::string::npos) << why;
  EXPECT_NE(refusal("broken.xml", "<mujoco><worldbody>").find("MuJoCo cannot load it"),
            std::string::npos);
  EXPECT_NE(refusal("missing.xml", "").find("MuJoCo"), std::string::npos);
  // What armctl cannot model of an actuated joint: a one-sided motor, a servo, two motors on a
  // joint (their torques add, in either order), coupled joints.
  const auto actuated = [](const char* actuators, const char* extra = "") {
    return std::string(R"(<mujoco><worldbody><body name="b1"><joint name="j1" axis="1 0 0"/>)"
                       R"(<inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/>)"
                       R"(<body name="b2" pos="0 0 0.3"><joint name="j2" axis="1 0 0"/>)"
                       R"(<inertial pos="0 0 0.1" mass="1" diaginertia="0.01 0.01 0.01"/>)"
                       R"(</body></body></worldbody><actuator>)") +
           actuators + "</actuator>" + extra + "</mujoco>";
  };
  const char* motors = R"(<motor joint="j1" ctrllimited="true" ctrlrange="-5 5"/>)"
                       R"(<motor joint="j2" ctrllimited="true" ctrlrange="-5 5"/>)";
  EXPECT_EQ(refusal("fine.xml", actuated(motors)), "accepted");
  for (const auto& [name, xml, expected] :
       {std::tuple{"onesided.xml",
                   actuated(R"(<motor joint="j1" ctrllimited="true" ctrlrange="5 40"/>)"
                            R"(<motor joint="j2"/>)"),
                   "ctrlrange [5, 40]: only symmetric ranges"},
        std::tuple{"asym_force.xml",
                   actuated(R"(<motor joint="j1" forcelimited="true" forcerange="-5 40"/>)"
                            R"(<motor joint="j2"/>)"),
                   "forcerange [-5, 40]"},
        std::tuple{"servo.xml", actuated(R"(<motor joint="j1"/><position joint="j2" kp="50"/>)"),
                   "the actuator of joint 'j2' is not a torque motor"},
        std::tuple{"two_motors.xml",
                   actuated(R"(<motor joint="j1"/><motor joint="j2" ctrllimited="true")"
                            R"( ctrlrange="-5 5"/><motor joint="j2"/>)"),
                   "joint 'j2' has more than one motor"},
        std::tuple{"coupled.xml",
                   actuated(motors, R"(<equality><joint joint1="j1" joint2="j2"/></equality>)"),
                   "equality constraints"}}) {
    const std::string why = refusal(name, xml);
    EXPECT_NE(why.find(expected), std::string::npos) << name << ": " << why;
  }
}

}  // namespace
}  // namespace armctl::mujoco
