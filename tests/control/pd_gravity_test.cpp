// PD plus gravity compensation: the linearised gain against the closed loop's own Jacobian,
// formed independently (finite differences of the nonlinear model under the law), and the
// gains a bandwidth gives against the second-order loop they are meant to make.

#include "armctl/control/pd_gravity.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXd;

// The law u = G(q) - Kp (q - q*) - Kd dq.
Eigen::Vector2d Law(const model::ArmParameters& p, const PdGains& g, const Eigen::Vector2d& target,
                    const model::Vector4d& x) {
  return model::GravityVector(p, x.head<2>()) -
         Eigen::Vector2d(g.kp.cwiseProduct(x.head<2>() - target)) - g.kd.cwiseProduct(x.tail<2>());
}

// d/dx of the closed loop x' = f(x, u(x)) at x*, by central differences.
MatrixXd ClosedLoopJacobian(const model::ArmParameters& p, const PdGains& g,
                            const Eigen::Vector2d& target) {
  model::Vector4d x_star;
  x_star << target, 0.0, 0.0;
  MatrixXd J(4, 4);
  const double h = 1e-6;
  for (int k = 0; k < 4; ++k) {
    model::Vector4d lo = x_star, hi = x_star;
    lo(k) -= h;
    hi(k) += h;
    J.col(k) = (model::ForwardDynamics(p, hi, Law(p, g, target, hi)) -
                model::ForwardDynamics(p, lo, Law(p, g, target, lo))) /
               (2.0 * h);
  }
  return J;
}

TEST(PdGravityTest, LinearisedGainIsTheClosedLoopJacobian) {
  const model::ArmParameters p;
  const PdGains g{{120.0, 30.0}, {25.0, 4.0}};
  for (const Eigen::Vector2d& target :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.7, -1.2), Eigen::Vector2d(3.0, 2.5)}) {
    const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, target);
    const PdGravityResult r = DesignPdGravity(lin, g);
    ASSERT_TRUE(r.ok()) << r.message;
    const MatrixXd Acl = lin.sys.A - lin.sys.B * r.linearised_K;
    const MatrixXd J = ClosedLoopJacobian(p, g, target);
    EXPECT_LT((Acl - J).norm(), 1e-6 * J.norm()) << "q* = " << target.transpose();
    // The structure the law gives: [0 I; -M^-1 Kp, -M^-1 (Kd + D)], gravity cancelled.
    const Eigen::Matrix2d Minv = model::MassMatrixInverse(p, target);
    EXPECT_LT((Acl.bottomLeftCorner(2, 2) - MatrixXd(-Minv * g.kp.asDiagonal())).norm(), 1e-9);
    const Eigen::Matrix2d damping = Eigen::Matrix2d(g.kd.asDiagonal()) + model::DampingMatrix(p);
    EXPECT_LT((Acl.bottomRightCorner(2, 2) - MatrixXd(-Minv * damping)).norm(), 1e-9);
    // The law's K is the PD gain itself, and every pole of the linearisation is stable.
    EXPECT_EQ(r.K(0, 0), g.kp(0));
    EXPECT_EQ(r.K(1, 3), g.kd(1));
    EXPECT_EQ(r.K(0, 1), 0.0);
    EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
  }
}

TEST(PdGravityTest, BandwidthGivesEachJointItsSecondOrderLoop) {
  // Kp_i = w^2 M_ii, Kd_i = 2 zeta w M_ii; the poles the design reports are those of
  // [0 I; -M^-1 Kp, -M^-1 Kd] at q* (no friction here), formed below on their own.
  model::ArmParameters p;
  p.d1 = p.d2 = 0.0;
  const Eigen::Vector2d target(0.3, -0.2);
  const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, target);
  const Eigen::Matrix2d M = model::MassMatrix(p, target);
  const double w = 8.0, zeta = 0.7;
  const PdGains g = PdGainsFromBandwidth(p, target, w, zeta);
  EXPECT_DOUBLE_EQ(g.kp(0), w * w * M(0, 0));
  EXPECT_DOUBLE_EQ(g.kd(1), 2.0 * zeta * w * M(1, 1));
  const PdGravityResult r = DesignPdGravity(lin, g);
  ASSERT_TRUE(r.ok());
  MatrixXd Acl = MatrixXd::Zero(4, 4);
  Acl.topRightCorner(2, 2).setIdentity();
  Acl.bottomLeftCorner(2, 2) = -M.inverse() * g.kp.asDiagonal();
  Acl.bottomRightCorner(2, 2) = -M.inverse() * g.kd.asDiagonal();
  Eigen::VectorXcd expected = Eigen::EigenSolver<MatrixXd>(Acl, false).eigenvalues();
  ASSERT_EQ(r.closed_loop_poles.size(), 4);
  for (Eigen::Index i = 0; i < 4; ++i) {
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < 4; ++j) {
      nearest = std::min(nearest, std::abs(r.closed_loop_poles(i) - expected(j)));
    }
    EXPECT_LT(nearest, 1e-9 * w) << r.closed_loop_poles(i);
  }
}

TEST(PdGravityTest, BandwidthCountsTheJointsFriction) {
  // The thesis arm: d2 = 5 N m s/rad on an inertia of about 0.1 kg m^2 damps joint 2 more than
  // a critically damped 6 rad/s loop asks (2 w M22 = 1.2): Kd2 <= 0 is refused, not clamped.
  const model::ArmParameters p;
  const PdGains g = PdGainsFromBandwidth(p, Eigen::Vector2d::Zero(), 6.0, 1.0);
  const Eigen::Matrix2d M = model::MassMatrix(p, Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(g.kd(0), 12.0 * M(0, 0) - p.d1);
  EXPECT_LT(g.kd(1), 0.0);
  const PdGravityResult r =
      DesignPdGravity(linear::LinearizeAtConfiguration(p, Eigen::Vector2d::Zero()), g);
  EXPECT_EQ(r.status, PdGravityStatus::kInvalidGains);
  EXPECT_NE(r.message.find("friction"), std::string::npos) << r.message;
}

TEST(PdGravityTest, RefusesGainsThatAreNotPositiveAndFinite) {
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(model::ArmParameters{}, Eigen::Vector2d::Zero());
  for (const PdGains& g : {PdGains{{1.0, 0.0}, {1.0, 1.0}}, PdGains{{1.0, 1.0}, {-1.0, 1.0}},
                           PdGains{{std::numeric_limits<double>::quiet_NaN(), 1.0}, {1.0, 1.0}},
                           PdGains{{1.0, 1.0}, {1.0, std::numeric_limits<double>::infinity()}}}) {
    const PdGravityResult r = DesignPdGravity(lin, g);
    EXPECT_EQ(r.status, PdGravityStatus::kInvalidGains);
    EXPECT_NE(r.message.find("finite and > 0"), std::string::npos) << r.message;
  }
}

}  // namespace
}  // namespace armctl::control
