// The n-joint simulation against independent references: energy conserved by the free Panda
// (no damping, no torque), the thesis arm's closed form integrated by the tests' own RK4, an
// LQR on the Panda's linearisation bringing it back within its motors' limits, a digital loop
// with an observer against its exact discretisation, and bad input.

#include "armctl/sim/chain_simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "armctl/control/lqr.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "support/random_chain.hpp"
#include "support/test_support.hpp"

namespace armctl::sim {
namespace {

using testing::ArmFile;

const ChainLaw kNoTorque = [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) { u.setZero(); };

TEST(ChainSimulatorTest, TheFreePandaConservesItsEnergy) {
  const model::SerialChain panda = model::LoadUrdf(ArmFile("panda.urdf"));  // no damping
  model::ChainDynamics dyn(panda);
  Eigen::VectorXd x0(14);
  x0 << 0.3, -0.5, 0.4, -2.0, 0.2, 1.6, 0.7, 1.0, -0.5, 0.8, 0.3, -1.2, 0.6, 2.0;
  ChainSimulationOptions o;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-12;
  const ChainSimulationResult r = SimulateChain(dyn, kNoTorque, x0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.t.size(), 301);
  const auto energy = [&](int k) {
    const Eigen::VectorXd q = r.x.row(k).head(7).transpose(), qd = r.x.row(k).tail(7).transpose();
    return model::KineticEnergy(panda, q, qd) + model::PotentialEnergy(panda, q);
  };
  const double e0 = energy(0);
  double drift = 0.0;
  for (int k = 0; k < r.t.size(); ++k) drift = std::max(drift, std::abs(energy(k) - e0));
  EXPECT_LT(drift, 1e-7 * std::max(1.0, std::abs(e0))) << "E(0) = " << e0;
}

TEST(ChainSimulatorTest, ThesisArmFollowsTheClosedFormModel) {
  model::SerialChain chain = model::LoadUrdf(ArmFile("thesis_arm.urdf"));
  chain.gravity.z() = -model::ArmParameters{}.g;
  model::ChainDynamics dyn(chain);
  // A torque that depends on the state: a weak PD about (0.3, -0.2).
  const ChainLaw law = [](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
    u = -20.0 * (x.head(2) - Eigen::Vector2d(0.3, -0.2)) - 2.0 * x.tail(2);
  };
  const Eigen::Vector4d x0(1.0, -0.5, 0.0, 0.5);
  ChainSimulationOptions o;
  o.t_end = 2.0;
  o.output_dt = 0.5;
  const ChainSimulationResult r = SimulateChain(dyn, law, x0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const model::ArmParameters p;
  const auto f = [&](const Eigen::VectorXd& x) {
    Eigen::VectorXd u(2);
    law(0.0, x, u);
    return Eigen::VectorXd(model::ForwardDynamics(p, model::Vector4d(x), Eigen::Vector2d(u)));
  };
  for (int k = 1; k < r.t.size(); ++k) {
    const Eigen::VectorXd ref = armctl::testing::Rk4(f, x0, r.t(k), 1e-4);
    EXPECT_LT((r.x.row(k).transpose() - ref).norm(), 1e-7) << "t = " << r.t(k);
  }
}

TEST(ChainSimulatorTest, PandaLqrReturnsToTheReadyPoseWithinItsMotorsLimits) {
  const model::SerialChain panda = model::LoadUrdf(ArmFile("panda.urdf"));
  model::ChainDynamics dyn(panda);
  Eigen::VectorXd ready(7), limit(7);
  ready << 0.0, -M_PI / 4, 0.0, -3 * M_PI / 4, 0.0, M_PI / 2, M_PI / 4;
  for (int i = 0; i < 7; ++i) limit(i) = *panda.joints[i].limits.effort;
  const linear::ChainLinearization lin = linear::LinearizeChain(dyn, ready);
  Eigen::VectorXd w(14);  // stiff: the first torques exceed the motors'
  w << Eigen::VectorXd::Constant(7, 1e4), Eigen::VectorXd::Constant(7, 1.0);
  const control::LqrResult lqr = control::Lqr(lin.sys.A, lin.sys.B, Eigen::MatrixXd(w.asDiagonal()),
                                              Eigen::MatrixXd::Identity(7, 7));
  ASSERT_TRUE(lqr.ok()) << lqr.message;
  const ChainLaw law = [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
    Eigen::VectorXd dx = x;
    dx.head(7) -= ready;
    u = lin.u0 - lqr.K * dx;
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head(7) = ready + Eigen::VectorXd::Constant(7, 0.2);
  ChainSimulationOptions o;
  o.torque_limit = limit;
  const ChainSimulationResult r = SimulateChain(dyn, law, x0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  // The law asks more than the motors give at the start: the run is held to the limits.
  Eigen::VectorXd demand(7);
  law(0.0, x0, demand);
  EXPECT_GT((demand.cwiseAbs() - limit).maxCoeff(), 0.0) << demand.transpose();
  const Eigen::VectorXd clamped = demand.cwiseMax(-limit).cwiseMin(limit);
  EXPECT_EQ(Eigen::VectorXd(r.u.row(0).transpose()), clamped);
  Eigen::VectorXd end = r.x.bottomRows(1).transpose();
  end.head(7) -= ready;
  EXPECT_LT(end.norm(), 1e-3);
  for (int i = 0; i < 7; ++i) EXPECT_LE(r.u.col(i).cwiseAbs().maxCoeff(), limit(i)) << i;
}

// A digital controller: the law is called at the instants only, on the state there, and its
// torque held between (the recorded torque is piecewise constant on the period).
TEST(ChainSimulatorTest, ADigitalControllerHoldsItsTorqueBetweenInstants) {
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("planar3.urdf")));
  std::vector<double> calls;
  const ChainLaw law = [&](double t, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
    calls.push_back(t);
    u = -30.0 * x.head(3) - 5.0 * x.tail(3);
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  x0.head(3) << 0.3, -0.2, 0.1;
  ChainSimulationOptions o;
  o.t_end = 0.1;
  o.output_dt = 0.002;
  o.sample_time = 0.01;
  const ChainSimulationResult r = SimulateChain(dyn, law, x0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(calls.size(), 11u);  // t = 0, 0.01, ..., 0.1
  // dopri5's six stages per step at least (its first-same-as-last saves one, not on restarts).
  EXPECT_GE(r.rhs_evaluations, 6 * r.steps) << r.steps;
  for (size_t k = 0; k < calls.size(); ++k) EXPECT_NEAR(calls[k], 0.01 * k, 1e-12);
  // Five output samples per period share their torque.
  for (int k = 0; k + 1 < r.t.size(); ++k) {
    if ((k + 1) % 5 != 0) {
      EXPECT_EQ(r.u.row(k), r.u.row(k + 1)) << "t = " << r.t(k);
    }
  }
  EXPECT_NE(r.u.row(4), r.u.row(5));
}

// A limit of +inf leaves its joint free while the others are clipped: the torque applied is
// the law's on that joint (beyond any finite bound) and the limit on the others; NaN and 0 are
// refused.
TEST(ChainSimulatorTest, AnInfiniteLimitLeavesItsJointFree) {
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("planar3.urdf")));
  const ChainLaw law = [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::Vector3d(50.0, -400.0, 30.0);
  };
  ChainSimulationOptions o;
  o.t_end = 0.02;
  o.output_dt = 0.01;
  o.sample_time = 0.01;
  o.torque_limit = Eigen::Vector3d(5.0, std::numeric_limits<double>::infinity(), 2.0);
  const ChainSimulationResult r = SimulateChain(dyn, law, Eigen::VectorXd::Zero(6), o);
  ASSERT_TRUE(r.ok()) << r.message;
  for (Eigen::Index k = 0; k < r.u.rows(); ++k) {
    EXPECT_EQ(r.u.row(k), Eigen::RowVector3d(5.0, -400.0, 2.0)) << "t = " << r.t(k);
  }
  std::string why;
  for (const double bad : {std::nan(""), 0.0, -std::numeric_limits<double>::infinity()}) {
    o.torque_limit = Eigen::Vector3d(5.0, bad, 2.0);
    EXPECT_FALSE(o.Validate(3, &why)) << bad;
    EXPECT_EQ(why.rfind("torque_limit: entry 2 must be > 0", 0), 0u) << why;
  }
}

// A digital LQR on planar3's linear plant with a continuous observer of the angles read at each
// sample: over a period the plant and the estimate obey one linear ODE with the torque and the
// reading held, whose exact map (the zero-order hold of the 4n-state system) gives the reference
// at every instant, to the integrator's tolerance.
TEST(ChainSimulatorTest, ADigitalLoopsObserverReadsTheHeldAngles) {
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("planar3.urdf")));
  const int n = 3;
  const Eigen::VectorXd up = Eigen::VectorXd::Zero(n);
  const linear::ArmLinearization lin = linear::AsArmLinearization(linear::LinearizeChain(dyn, up));
  const Eigen::MatrixXd& A = lin.sys.A;
  const Eigen::MatrixXd& B = lin.sys.B;
  const Eigen::MatrixXd C = Eigen::MatrixXd::Identity(n, 2 * n);
  const control::LqrResult lqr =
      control::Lqr(A, B, Eigen::MatrixXd::Identity(2 * n, 2 * n), Eigen::MatrixXd::Identity(n, n));
  const control::LqrResult dual =
      control::Lqr(A.transpose(), C.transpose(), 100.0 * Eigen::MatrixXd::Identity(2 * n, 2 * n),
                   Eigen::MatrixXd::Identity(n, n));
  ASSERT_TRUE(lqr.ok() && dual.ok());
  const Eigen::MatrixXd K = lqr.K, L = dual.K.transpose();
  const ChainLaw law = [&](double, const Eigen::VectorXd& xhat, Eigen::VectorXd& u) {
    u = lin.u0 - K * (xhat - lin.x0);
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n), xhat0 = Eigen::VectorXd::Zero(2 * n);
  x0.head(n) << 0.3, -0.2, 0.1;
  xhat0.tail(n) << 0.5, 0.0, -0.5;
  const double T = 0.02;
  ChainSimulationOptions o;
  o.t_end = 1.0;
  o.output_dt = T;
  o.sample_time = T;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-13;
  ChainLoopParts parts;
  parts.linear = &lin;
  parts.observer = ChainObserver{&lin, &L, xhat0};
  const ChainSimulationResult r = SimulateChain(dyn, law, x0, o, parts);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.t.size(), 51);
  // d/dt [x - x0; xhat - x0] = F [..] + G [u - u0; y - q0], the torque and the reading y held.
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(4 * n, 4 * n), G = Eigen::MatrixXd::Zero(4 * n, 2 * n);
  F.topLeftCorner(2 * n, 2 * n) = A;
  F.bottomRightCorner(2 * n, 2 * n) = A - L * C;
  G.topLeftCorner(2 * n, n) = B;
  G.bottomLeftCorner(2 * n, n) = B;
  G.bottomRightCorner(2 * n, n) = L;
  const linear::DiscreteModel period = linear::ZeroOrderHold(F, G, T);
  Eigen::VectorXd z(4 * n), w(2 * n);
  z << x0 - lin.x0, xhat0 - lin.x0;
  double moved = 0.0;
  for (int k = 0; k < r.t.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_LT((r.x.row(k).transpose() - lin.x0 - z.head(2 * n)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((r.xhat.row(k).transpose() - lin.x0 - z.tail(2 * n)).cwiseAbs().maxCoeff(), 1e-9);
    const Eigen::VectorXd u = -K * z.tail(2 * n);
    EXPECT_LT((r.u.row(k).transpose() - lin.u0 - u).cwiseAbs().maxCoeff(), 1e-8);
    w << u, z.head(n);
    z = period.Ad * z + period.Bd * w;
    moved = std::max(moved, z.head(2 * n).norm());
  }
  EXPECT_GT(moved, 0.3);
  // The estimate approached the state on the held readings (under a quarter of its first error;
  // the held reading lags the moving arm by up to a period).
  EXPECT_LT((r.x.bottomRows(1) - r.xhat.bottomRows(1)).norm(), 0.25 * (x0 - xhat0).norm());
}

// A delayed digital LQR on planar3's linear plant: the torque computed at t_k applies from
// t_k + d, so over a period x(t_k + d) = Ad(d) x_k + Bd(d) u_{k-1} and x_{k+1} = Ad(T - d)
// x(t_k + d) + Bd(T - d) u_k (zero-order holds of the linear plant), the reference at every
// sample; with encoders of 1e-3 rad the law reads each angle on their grid.
TEST(ChainSimulatorTest, ADelayedDigitalLoopIsItsExactDiscretisation) {
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("planar3.urdf")));
  const int n = 3;
  const linear::ArmLinearization lin =
      linear::AsArmLinearization(linear::LinearizeChain(dyn, Eigen::VectorXd::Zero(n)));
  const control::LqrResult lqr =
      control::Lqr(lin.sys.A, lin.sys.B, Eigen::MatrixXd::Identity(2 * n, 2 * n) * 10.0,
                   Eigen::MatrixXd::Identity(n, n));
  ASSERT_TRUE(lqr.ok());
  std::vector<Eigen::VectorXd> read;
  const ChainLaw law = [&](double, const Eigen::VectorXd& x, Eigen::VectorXd& u) {
    read.push_back(x);
    u = lin.u0 - lqr.K * (x - lin.x0);
  };
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(2 * n);
  x0.head(n) << 0.3, -0.2, 0.1;
  const double T = 0.005, d = 0.002;  // T* = 6.9 ms without the delay
  ChainSimulationOptions o;
  o.t_end = 1.0;
  o.output_dt = T;
  o.sample_time = T;
  o.delay = d;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-13;
  ChainLoopParts parts;
  parts.linear = &lin;
  const ChainSimulationResult r = SimulateChain(dyn, law, x0, o, parts);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.t.size(), 201);
  const linear::DiscreteModel first = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, d);
  const linear::DiscreteModel rest = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, T - d);
  Eigen::VectorXd x = x0 - lin.x0, previous = -lin.u0;  // no torque before the first arrives
  for (int k = 0; k < r.t.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_LT((r.x.row(k).transpose() - lin.x0 - x).cwiseAbs().maxCoeff(), 1e-9);
    // The torque recorded at t_k is the one applied there: u_{k-1}, not yet u_k.
    EXPECT_LT((r.u.row(k).transpose() - lin.u0 - previous).cwiseAbs().maxCoeff(), 1e-8);
    const Eigen::VectorXd u = -lqr.K * x;
    x = rest.Ad * (first.Ad * x + first.Bd * previous) + rest.Bd * u;
    previous = u;
  }
  // Quantised encoders: every angle the law read is a whole number of counts.
  o.delay = 0.0;
  const ChainSimulationResult exact = SimulateChain(dyn, law, x0, o, parts);
  read.clear();
  o.sensor.q_resolution = 1e-3;
  const ChainSimulationResult q = SimulateChain(dyn, law, x0, o, parts);
  ASSERT_TRUE(q.ok()) << q.message;
  ASSERT_EQ(read.size(), 201u);
  for (const Eigen::VectorXd& y : read) {
    for (int i = 0; i < n; ++i) EXPECT_NEAR(y(i) / 1e-3, std::round(y(i) / 1e-3), 1e-9);
  }
  ASSERT_TRUE(exact.ok()) << exact.message;
  EXPECT_GT((q.x - exact.x).cwiseAbs().maxCoeff(), 1e-6);  // and the loop felt it
  o.delay = 2.0 * T;
  std::string why;
  EXPECT_FALSE(o.Validate(n, &why));
  EXPECT_EQ(why.rfind("delay:", 0), 0u) << why;
  o.delay = 0.0;
  o.sensor.noise_std = Eigen::VectorXd::Constant(4, 1e-3);
  EXPECT_FALSE(o.Validate(n, &why));
  EXPECT_EQ(why.rfind("sensor.noise_std:", 0), 0u) << why;
}

// A turntable (one link turning about the vertical: gravity loads nothing) with Coulomb friction
// F = 1 N m and inertia 0.5 kg m^2 about its axis: under a constant torque its speed obeys
// I w' = tau - F tanh(w / v), integrated here by the tests' own RK4. Above F it accelerates at
// (tau - F) / I; below F it creeps at v atanh(tau / F), where a stuck joint would not move.
TEST(ChainSimulatorTest, CoulombFrictionOpposesTheJointsMotion) {
  const model::SerialChain turntable = model::ParseUrdf(R"(<robot name="turntable">
  <link name="base"/>
  <link name="table">
    <inertial><origin xyz="0 0 0"/><mass value="2"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.5"/></inertial>
  </link>
  <joint name="spin" type="continuous">
    <parent link="base"/><child link="table"/><axis xyz="0 0 1"/>
    <dynamics damping="0" friction="1"/><limit effort="10" velocity="10"/>
  </joint>
</robot>)");
  ASSERT_EQ(turntable.joints[0].friction, 1.0);
  model::ChainDynamics dyn(turntable);
  const double inertia = 0.5, friction = 1.0, v = model::kCoulombVelocityScale;
  for (const double tau : {3.0, 0.5, -0.5}) {
    SCOPED_TRACE(tau);
    const ChainLaw law = [tau](double, const Eigen::VectorXd&, Eigen::VectorXd& u) {
      u = Eigen::VectorXd::Constant(1, tau);
    };
    ChainSimulationOptions o;
    o.t_end = 1.0;
    o.output_dt = 0.25;
    o.rel_tol = 1e-10;
    o.abs_tol = 1e-12;
    const ChainSimulationResult r = SimulateChain(dyn, law, Eigen::VectorXd::Zero(2), o);
    ASSERT_TRUE(r.ok()) << r.message;
    const auto f = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd dx(2);
      dx << x(1), (tau - friction * std::tanh(x(1) / v)) / inertia;
      return dx;
    };
    for (int k = 1; k < r.t.size(); ++k) {
      const Eigen::VectorXd ref = armctl::testing::Rk4(f, Eigen::VectorXd::Zero(2), r.t(k), 1e-5);
      EXPECT_NEAR(r.x(k, 1), ref(1), 1e-8 * (1.0 + std::abs(ref(1)))) << "t = " << r.t(k);
      EXPECT_NEAR(r.x(k, 0), ref(0), 1e-8 * (1.0 + std::abs(ref(0)))) << "t = " << r.t(k);
    }
    const double end_speed = r.x(r.t.size() - 1, 1);
    if (std::abs(tau) > friction) {
      EXPECT_NEAR(end_speed, (tau - friction) / inertia * 1.0, 1e-3);
    } else {
      EXPECT_NEAR(end_speed, v * std::atanh(tau / friction), 1e-9);
    }
  }
  // A friction of 1e5 N m would make the equations stiff (F / (I v) = 2e8 1/s): its velocity
  // scale is raised to F / (1e4 I), so the table barely creeps and the run takes few steps.
  model::SerialChain stiff = turntable;
  stiff.joints[0].friction = 1e5;
  model::ChainDynamics stiff_dyn(stiff);
  const double scale = model::CoulombVelocityScales(stiff_dyn)(0);
  EXPECT_NEAR(scale, 1e5 / (model::kCoulombMaxRate * inertia), 1e-9);
  EXPECT_EQ(model::CoulombVelocityScales(dyn)(0), v);  // the light friction keeps 1e-3
  const ChainLaw push = [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Constant(1, 3.0);
  };
  ChainSimulationOptions o;
  o.t_end = 1.0;
  const ChainSimulationResult r = SimulateChain(stiff_dyn, push, Eigen::VectorXd::Zero(2), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(r.steps, 20000);
  EXPECT_NEAR(r.x(r.t.size() - 1, 1), scale * std::atanh(3.0 / 1e5), 1e-9);
}

TEST(ChainSimulatorTest, BadInputIsRefusedNamingTheField) {
  model::ChainDynamics dyn(model::LoadUrdf(ArmFile("thesis_arm.urdf")));
  EXPECT_THROW(SimulateChain(dyn, kNoTorque, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  ChainSimulationOptions o;
  o.torque_limit = Eigen::VectorXd::Ones(3);
  std::string why;
  EXPECT_FALSE(o.Validate(2, &why));
  EXPECT_EQ(why.rfind("torque_limit:", 0), 0u) << why;
  o = {};
  o.state_bound = std::nan("");
  EXPECT_FALSE(o.Validate(2, &why));
  EXPECT_EQ(why.rfind("state_bound:", 0), 0u) << why;
  const ChainLaw too_many = [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) {
    u = Eigen::VectorXd::Zero(3);
  };
  EXPECT_THROW(SimulateChain(dyn, too_many, Eigen::VectorXd::Zero(4)), std::invalid_argument);
  o = {};
  o.t_end = std::nan("");
  EXPECT_FALSE(o.Validate(2, &why));
  EXPECT_EQ(why.rfind("t_end:", 0), 0u) << why;
}

}  // namespace
}  // namespace armctl::sim

namespace armctl::sim {
namespace {

// One joint about z with gravity along -z (no gravity torque) and its mass on the axis: inertia J,
// damping b. Under a torque tau its rate obeys J w' = tau - b w.
model::SerialChain Flywheel(double J, double b) {
  model::SerialChain c;
  model::ChainJoint j;
  j.name = "spin";
  j.damping = b;
  j.inertia.mass = 1.0;
  j.inertia.inertia = Eigen::Vector3d(J, J, J).asDiagonal();
  c.joints.push_back(j);
  return c;
}

// w(t) from w0 under a constant tau for a time s: tau / b + (w0 - tau / b) exp(-b s / J).
double Rate(double w0, double tau, double J, double b, double s) {
  return tau / b + (w0 - tau / b) * std::exp(-b * s / J);
}

TEST(ChainDisturbanceTest, APulseAndAPayloadChangeFollowTheirClosedForms) {
  const double J = 0.5, b = 2.0, J2 = 2.0;
  model::ChainDynamics dyn(Flywheel(J, b));
  ChainSimulationOptions o;
  o.t_end = 3.0;
  o.output_dt = 1e-2;
  o.rel_tol = 1e-11;
  o.abs_tol = 1e-12;
  // A pulse of 3 N m from 0.5 s for 0.3 s; a step of -1 N m from 1.5 s on; from 2 s on the
  // inertia is J2 (a payload on the axis).
  o.disturbances = {{0, 0.5, 0.3, 3.0}, {0, 1.5, std::numeric_limits<double>::infinity(), -1.0}};
  o.plant_change = PlantChange{2.0, Flywheel(J2, b)};
  const ChainSimulationResult r = SimulateChain(
      dyn, [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) { u.setZero(1); },
      Eigen::Vector2d::Zero(), o);
  ASSERT_TRUE(r.ok()) << r.message;
  const double w_08 = Rate(0.0, 3.0, J, b, 0.3), w_15 = Rate(w_08, 0.0, J, b, 0.7),
               w_20 = Rate(w_15, -1.0, J, b, 0.5);
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const double t = r.t(k);
    const double w = t < 0.5   ? 0.0
                     : t < 0.8 ? Rate(0.0, 3.0, J, b, t - 0.5)
                     : t < 1.5 ? Rate(w_08, 0.0, J, b, t - 0.8)
                     : t < 2.0 ? Rate(w_15, -1.0, J, b, t - 1.5)
                               : Rate(w_20, -1.0, J2, b, t - 2.0);
    worst = std::max(worst, std::abs(r.x(k, 1) - w));
  }
  EXPECT_LT(worst, 1e-8);
  // The motor's torque is what the run records: the disturbance is the plant's.
  EXPECT_EQ(r.u.cwiseAbs().maxCoeff(), 0.0);
  // Refused, naming the field: a joint the arm does not have, a change to another arm's size.
  std::string why;
  o.disturbances = {{1, 0.5, 0.3, 3.0}};
  EXPECT_FALSE(o.Validate(1, &why));
  EXPECT_EQ(why, "disturbance[1]: joint 2 is not one of the arm's 1 joints");
  o.disturbances.clear();
  model::SerialChain two = Flywheel(J, b);
  two.joints.push_back(two.joints[0]);
  o.plant_change = PlantChange{1.0, two};
  EXPECT_FALSE(o.Validate(1, &why));
  EXPECT_EQ(why, "plant_change: the arm has 2 joints, the plant 1");
  // Many edges on an arm at rest (a hostile scenario's 600 pulses of zero torque): every
  // restart's first step stays within the run, where it once grew to infinity and the run
  // failed with a NaN mass matrix.
  o.plant_change.reset();
  o.t_end = 1.0;
  o.rel_tol = 1e-8;
  o.abs_tol = 1e-10;
  o.disturbances.clear();
  for (int k = 0; k < 600; ++k) o.disturbances.push_back({0, 1.5e-3 * k, 1e-4, 0.0});
  model::ChainDynamics thesis(model::ThesisChain(model::ArmParameters{}));  // upright, at rest
  const ChainSimulationResult rest = SimulateChain(
      thesis, [](double, const Eigen::VectorXd&, Eigen::VectorXd& u) { u.setZero(2); },
      Eigen::Vector4d::Zero(), o);
  ASSERT_TRUE(rest.ok()) << rest.message;
  EXPECT_EQ(rest.x.cwiseAbs().maxCoeff(), 0.0);
}

// A controller whose every solve takes `seconds` (as measured): a constant torque of 1.
class TimedController final : public ChainController {
 public:
  explicit TimedController(double seconds) : seconds_(seconds) {}
  void Torque(double /*t*/, const Eigen::VectorXd& /*x*/, const Eigen::VectorXd& /*w*/,
              Eigen::VectorXd& u) override {
    u = Eigen::VectorXd::Ones(1);
  }
  std::optional<double> last_solve_seconds() const override { return seconds_; }

 private:
  double seconds_;
};

// With the solve time as the delay, each sample's torque arrives that long after it: at 4 ms
// on the 1 ms grid for a 4 ms solve; a solve longer than the 10 ms period arrives at the next
// sample and is counted late, every sample of the run.
TEST(ChainSimulatorTest, TheSolveTimeIsEachSamplesDelay) {
  model::ChainDynamics wheel(Flywheel(0.1, 0.0));
  ChainSimulationOptions o;
  o.t_end = 0.05;
  o.output_dt = 1e-3;
  o.sample_time = 0.01;
  o.delay_is_solve_time = true;
  for (const double solve : {0.004, 0.02}) {
    SCOPED_TRACE(solve);
    TimedController controller(solve);
    const ChainSimulationResult r = SimulateChain(wheel, controller, Eigen::VectorXd::Zero(2), o);
    ASSERT_TRUE(r.ok()) << r.message;
    const Eigen::Index arrives = solve < 0.01 ? 4 : 10;  // output rows
    for (Eigen::Index k = 0; k < r.u.rows(); ++k) {
      EXPECT_EQ(r.u(k, 0), k < arrives ? 0.0 : 1.0) << "t = " << r.t(k);
    }
    if (solve < 0.01) {
      EXPECT_EQ(r.late_samples, 0);
    } else {
      EXPECT_GE(r.late_samples, 6);  // t = 0, 0.01, ..., 0.05
      EXPECT_LE(r.late_samples, 7);  // and one where the last rounds past t_end
    }
  }
  ChainSimulationOptions both = o;
  both.delay = 0.001;
  std::string why;
  EXPECT_FALSE(both.Validate(1, &why));
  EXPECT_NE(why.find("delay_is_solve_time"), std::string::npos) << why;
}

}  // namespace
}  // namespace armctl::sim
