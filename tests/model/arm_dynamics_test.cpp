#include "armctl/model/arm_dynamics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "armctl/linalg/decompositions.hpp"
#include "support/test_support.hpp"

namespace armctl::model {
namespace {

using testing::NumericJacobian;
using testing::OtherArm;

class ArmDynamicsTest : public ::testing::TestWithParam<ArmParameters> {};

Vector4d RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-4.0, 4.0);
  return Vector4d(angle(rng), angle(rng), rate(rng), rate(rng));
}

TEST_P(ArmDynamicsTest, MassMatrixIsSymmetricPositiveDefiniteOverQ2) {
  const ArmParameters p = GetParam();
  for (int k = 0; k <= 720; ++k) {
    const double q2 = -2.0 * std::numbers::pi + k * std::numbers::pi / 180.0;
    const Eigen::Matrix2d M = MassMatrix(p, Eigen::Vector2d(0.3, q2));
    EXPECT_EQ(M(0, 1), M(1, 0)) << "q2 = " << q2;
    const Eigen::Vector2d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(M).eigenvalues();
    EXPECT_GT(eig.minCoeff(), 0.0) << "q2 = " << q2;
    EXPECT_TRUE((MassMatrixInverse(p, Eigen::Vector2d(0.3, q2)) * M)
                    .isApprox(Eigen::Matrix2d::Identity(), 1e-12));
  }
}

// Kinetic and potential energy recomputed from the kinematics alone (velocities of the centres
// of mass by finite differences): an independent check of M(q) and U(q).
TEST_P(ArmDynamicsTest, EnergiesAgreeWithKinematics) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector4d x = RandomState(rng);
    const Eigen::Vector2d q = x.head<2>(), qd = x.tail<2>();
    const double h = 1e-6;
    const ArmKinematics kp = ForwardKinematics(p, q + h * qd);
    const ArmKinematics km = ForwardKinematics(p, q - h * qd);
    const Eigen::Vector2d v1 = (kp.com1 - km.com1) / (2 * h);
    const Eigen::Vector2d v2 = (kp.com2 - km.com2) / (2 * h);
    const double kinetic = 0.5 * p.m1 * v1.squaredNorm() + 0.5 * p.I1 * qd(0) * qd(0) +
                           0.5 * p.m2 * v2.squaredNorm() +
                           0.5 * p.I2 * (qd(0) + qd(1)) * (qd(0) + qd(1));
    EXPECT_NEAR(KineticEnergy(p, x), kinetic, 1e-7 * (1.0 + kinetic));
    const ArmKinematics k = ForwardKinematics(p, q);
    const double potential = p.g * (p.m1 * k.com1.y() + p.m2 * k.com2.y());
    EXPECT_NEAR(PotentialEnergy(p, q), potential, 1e-12 * (1.0 + std::abs(potential)));
  }
}

TEST_P(ArmDynamicsTest, GravityIsTheGradientOfPotentialEnergy) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d q = RandomState(rng).head<2>();
    const Eigen::MatrixXd grad = NumericJacobian(
        [&](const Eigen::VectorXd& qq) {
          return Eigen::VectorXd::Constant(1, PotentialEnergy(p, qq.head<2>()));
        },
        q);
    EXPECT_NEAR((GravityVector(p, q) - grad.transpose()).norm(), 0.0, 1e-7);
  }
}

TEST_P(ArmDynamicsTest, InverseDynamicsUndoesForwardDynamics) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> torque(-50.0, 50.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector4d x = RandomState(rng);
    const Eigen::Vector2d u(torque(rng), torque(rng));
    const Vector4d xdot = ForwardDynamics(p, x, u);
    EXPECT_EQ(xdot.head<2>(), x.tail<2>());
    const Eigen::Vector2d tau = InverseDynamics(p, x.head<2>(), x.tail<2>(), xdot.tail<2>());
    EXPECT_NEAR((tau - u).norm(), 0.0, 1e-10 * (1.0 + u.norm())) << "state " << x.transpose();
  }
}

TEST_P(ArmDynamicsTest, ChristoffelCoriolisGivesSameVectorAndSkewSymmetry) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Vector4d x = RandomState(rng);
    const Eigen::Vector2d q = x.head<2>(), qd = x.tail<2>();
    const Eigen::Matrix2d C = ChristoffelCoriolisMatrix(p, q, qd);
    const Eigen::Matrix2d Cr = CoriolisMatrix(p, q, qd);
    EXPECT_NEAR((C * qd - Cr * qd).norm(), 0.0, 1e-12);
    // Mdot = dM/dt along the motion, by central differences.
    const double h = 1e-6;
    const Eigen::Matrix2d Mdot = (MassMatrix(p, q + h * qd) - MassMatrix(p, q - h * qd)) / (2 * h);
    const Eigen::Matrix2d N = Mdot - 2.0 * C;
    EXPECT_NEAR((N + N.transpose()).norm(), 0.0, 1e-7) << "Mdot - 2C not skew";
  }
  // The thesis's Cr does not have the property: a failing check here would mean the two
  // matrices got mixed up.
  const Eigen::Vector2d q(0.2, 0.9), qd(1.0, -2.0);
  const double h = 1e-6;
  const Eigen::Matrix2d Mdot = (MassMatrix(p, q + h * qd) - MassMatrix(p, q - h * qd)) / (2 * h);
  const Eigen::Matrix2d Nr = Mdot - 2.0 * CoriolisMatrix(p, q, qd);
  EXPECT_GT((Nr + Nr.transpose()).norm(), 1e-3);
}

// With d = 0 and u = 0 the total energy is a constant of motion.
TEST_P(ArmDynamicsTest, UndampedArmConservesEnergy) {
  ArmParameters p = GetParam();
  p.d1 = p.d2 = 0.0;
  const Vector4d x0(1.2, -0.7, 0.5, -1.0);
  const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return ForwardDynamics(p, x, Eigen::Vector2d::Zero());
  };
  const auto energy = [&](const Eigen::VectorXd& x) {
    return KineticEnergy(p, x) + PotentialEnergy(p, x.head<2>());
  };
  const double e0 = energy(x0);
  Eigen::VectorXd x = x0;
  double worst = 0.0;
  for (int segment = 0; segment < 10; ++segment) {
    x = testing::Rk4(f, x, 0.5, 1e-4);
    worst = std::max(worst, std::abs(energy(x) - e0));
  }
  const double scale = std::abs(e0) + KineticEnergy(p, x0) + 1.0;
  EXPECT_LT(worst / scale, 1e-9) << "energy drift over 5 s";
  // The arm actually moved a lot (the test would be empty otherwise).
  EXPECT_GT((x - x0).norm(), 0.1);
}

// With damping and torque, dE/dt = qd' u - qd' Dc qd at every state.
TEST_P(ArmDynamicsTest, PowerBalance) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> torque(-20.0, 20.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector4d x = RandomState(rng);
    const Eigen::Vector2d u(torque(rng), torque(rng));
    const Vector4d xdot = ForwardDynamics(p, x, u);
    const auto energy = [&](const Vector4d& s) {
      return KineticEnergy(p, s) + PotentialEnergy(p, s.head<2>());
    };
    const double h = 1e-6;
    const double dEdt = (energy(x + h * xdot) - energy(x - h * xdot)) / (2 * h);
    const Eigen::Vector2d qd = x.tail<2>();
    const double power = qd.dot(u) - qd.dot(DampingMatrix(p) * qd);
    EXPECT_NEAR(dEdt, power, 1e-5 * (1.0 + std::abs(power)));
  }
}

TEST_P(ArmDynamicsTest, JacobianMatchesCentralDifferences) {
  const ArmParameters p = GetParam();
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> torque(-30.0, 30.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector4d x = RandomState(rng);
    const Eigen::Vector2d u(torque(rng), torque(rng));
    const DynamicsJacobian J = ForwardDynamicsJacobian(p, x, u);
    const Eigen::MatrixXd Ax = NumericJacobian(
        [&](const Eigen::VectorXd& s) -> Eigen::VectorXd { return ForwardDynamics(p, s, u); }, x);
    const Eigen::MatrixXd Bu = NumericJacobian(
        [&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return ForwardDynamics(p, x, v); }, u);
    EXPECT_LT((J.A - Ax).norm(), 1e-6 * (1.0 + J.A.norm())) << "A at " << x.transpose();
    EXPECT_LT((J.B - Bu).norm(), 1e-6 * (1.0 + J.B.norm())) << "B at " << x.transpose();
  }
}

TEST_P(ArmDynamicsTest, KinematicsHasLinkLengths) {
  const ArmParameters p = GetParam();
  const ArmKinematics k = ForwardKinematics(p, Eigen::Vector2d(0.4, -1.1));
  EXPECT_NEAR(k.elbow.norm(), p.l1, 1e-12);
  EXPECT_NEAR((k.tip - k.elbow).norm(), p.l2, 1e-12);
  EXPECT_NEAR((k.com2 - k.elbow).norm(), p.lc2, 1e-12);
  // Upright: everything straight above joint 1.
  const ArmKinematics up = ForwardKinematics(p, Eigen::Vector2d::Zero());
  EXPECT_NEAR(up.tip.x(), 0.0, 1e-15);
  EXPECT_NEAR(up.tip.y(), p.l1 + p.l2, 1e-15);
}

INSTANTIATE_TEST_SUITE_P(ThesisAndOtherArm, ArmDynamicsTest,
                         ::testing::Values(ArmParameters{}, OtherArm()),
                         [](const auto& info) { return info.index == 0 ? "Thesis" : "Other"; });

}  // namespace
}  // namespace armctl::model

namespace armctl::model {
namespace {

// A point mass mp at the tip of link 2 adds mp J' J to the mass matrix (J the tip's Jacobian)
// and the gradient of its potential mp g (l1 cos q1 + l2 cos(q1 + q2)) to gravity: an
// independent account of the payload from the tip's kinematics.
TEST(PayloadTest, AddsThePointMassKineticAndPotentialEnergy) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  for (const ArmParameters& p : {ArmParameters{}, testing::OtherArm()}) {
    for (const double mp : {0.5, 2.0, 15.0}) {
      const ArmParameters loaded = WithPayload(p, mp);
      EXPECT_TRUE(loaded.Validate());
      for (int k = 0; k < 50; ++k) {
        const Eigen::Vector2d q(angle(rng), angle(rng));
        const double c1 = std::cos(q(0)), c12 = std::cos(q(0) + q(1));
        const double s1 = std::sin(q(0)), s12 = std::sin(q(0) + q(1));
        Eigen::Matrix2d J;
        J << p.l1 * c1 + p.l2 * c12, p.l2 * c12, -p.l1 * s1 - p.l2 * s12, -p.l2 * s12;
        const Eigen::Matrix2d expected_M = MassMatrix(p, q) + mp * J.transpose() * J;
        EXPECT_LT((MassMatrix(loaded, q) - expected_M).norm(), 1e-12 * expected_M.norm());
        const Eigen::Vector2d expected_G =
            GravityVector(p, q) - mp * p.g * Eigen::Vector2d(p.l1 * s1 + p.l2 * s12, p.l2 * s12);
        EXPECT_LT((GravityVector(loaded, q) - expected_G).norm(),
                  1e-12 * std::max(1.0, expected_G.norm()));
      }
    }
  }
  EXPECT_EQ(WithPayload(ArmParameters{}, 0.0).I2, ArmParameters{}.I2);
}

}  // namespace
}  // namespace armctl::model
