#include "armctl/model/arm_dynamics.hpp"

#include <cmath>

namespace armctl::model {

namespace {

Eigen::Matrix2d MassFromConstants(const InertiaConstants& k, double c2) {
  Eigen::Matrix2d M;
  M << k.a + 2.0 * k.b * c2, k.d + k.b * c2, k.d + k.b * c2, k.d;
  return M;
}

Eigen::Matrix2d InverseFromConstants(const InertiaConstants& k, double c2) {
  const double m11 = k.a + 2.0 * k.b * c2;
  const double m12 = k.d + k.b * c2;
  const double inv_det = 1.0 / (m11 * k.d - m12 * m12);
  Eigen::Matrix2d Minv;
  Minv << k.d * inv_det, -m12 * inv_det, -m12 * inv_det, m11 * inv_det;
  return Minv;
}

// Cr(q, qd) qd = b sin(q2) [-(2 q1dot q2dot + q2dot^2), q1dot^2].
Eigen::Vector2d CoriolisVector(double b, double s2, const Eigen::Vector2d& qd) {
  return b * s2 * Eigen::Vector2d(-(2.0 * qd(0) * qd(1) + qd(1) * qd(1)), qd(0) * qd(0));
}

}  // namespace

InertiaConstants Inertia(const ArmParameters& p) {
  return {p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2) + p.I1 + p.I2,
          p.m2 * p.l1 * p.lc2, p.m2 * p.lc2 * p.lc2 + p.I2};
}

Eigen::Matrix2d MassMatrix(const ArmParameters& p, const Eigen::Vector2d& q) {
  return MassFromConstants(Inertia(p), std::cos(q(1)));
}

Eigen::Matrix2d MassMatrixInverse(const ArmParameters& p, const Eigen::Vector2d& q) {
  return InverseFromConstants(Inertia(p), std::cos(q(1)));
}

Eigen::Matrix2d CoriolisMatrix(const ArmParameters& p, const Eigen::Vector2d& q,
                               const Eigen::Vector2d& qd) {
  const double h = p.m2 * p.l1 * p.lc2 * std::sin(q(1));
  Eigen::Matrix2d Cr;
  Cr << -2.0 * h * qd(1), -h * qd(1), h * qd(0), 0.0;
  return Cr;
}

Eigen::Matrix2d ChristoffelCoriolisMatrix(const ArmParameters& p, const Eigen::Vector2d& q,
                                          const Eigen::Vector2d& qd) {
  const double h = p.m2 * p.l1 * p.lc2 * std::sin(q(1));
  Eigen::Matrix2d C;
  C << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
  return C;
}

Eigen::Vector2d GravityCoefficients(const ArmParameters& p) {
  return {(p.m1 * p.lc1 + p.m2 * p.l1) * p.g, p.m2 * p.lc2 * p.g};
}

Eigen::Vector2d GravityVector(const ArmParameters& p, const Eigen::Vector2d& q) {
  const Eigen::Vector2d gc = GravityCoefficients(p);
  const double g1 = gc(0), g2 = gc(1);
  const double s12 = std::sin(q(0) + q(1));
  return {-g1 * std::sin(q(0)) - g2 * s12, -g2 * s12};
}

Eigen::Matrix2d DampingMatrix(const ArmParameters& p) {
  return Eigen::Vector2d(p.d1, p.d2).asDiagonal();
}

Vector4d ForwardDynamics(const ArmParameters& p, const Vector4d& x, const Eigen::Vector2d& u) {
  const InertiaConstants k = Inertia(p);
  const Eigen::Vector2d q = x.head<2>();
  const Eigen::Vector2d qd = x.tail<2>();
  const double s1 = std::sin(q(0)), c1 = std::cos(q(0));
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  // Gravity from the same four values (sin(q1 + q2) by its addition formula: two sincos per
  // evaluation instead of three sines; libm was a quarter of a simulation's time).
  const Eigen::Vector2d gc = GravityCoefficients(p);
  const double g1 = gc(0), g2 = gc(1);
  const double s12 = s1 * c2 + c1 * s2;
  const Eigen::Vector2d gravity(-g1 * s1 - g2 * s12, -g2 * s12);
  // Generalised force left after Coriolis, damping and gravity; then qdd = M^-1 r.
  const Eigen::Vector2d r =
      u - CoriolisVector(k.b, s2, qd) - Eigen::Vector2d(p.d1 * qd(0), p.d2 * qd(1)) - gravity;
  Vector4d xdot;
  xdot << qd, InverseFromConstants(k, c2) * r;
  return xdot;
}

Eigen::Vector2d InverseDynamics(const ArmParameters& p, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& qd, const Eigen::Vector2d& qdd) {
  return MassMatrix(p, q) * qdd + CoriolisMatrix(p, q, qd) * qd + DampingMatrix(p) * qd +
         GravityVector(p, q);
}

DynamicsJacobian ForwardDynamicsJacobian(const ArmParameters& p, const Vector4d& x,
                                         const Eigen::Vector2d& u) {
  const InertiaConstants k = Inertia(p);
  const Eigen::Vector2d q = x.head<2>();
  const Eigen::Vector2d qd = x.tail<2>();
  const double s2 = std::sin(q(1));
  const double c2 = std::cos(q(1));
  const double c1 = std::cos(q(0));
  const double c12 = std::cos(q(0) + q(1));
  const Eigen::Vector2d gc = GravityCoefficients(p);
  const double g1 = gc(0), g2 = gc(1);
  const Eigen::Matrix2d Minv = InverseFromConstants(k, c2);
  const Eigen::Vector2d qdd = ForwardDynamics(p, x, u).tail<2>();

  // qdd = M^-1 r(q, qd, u), so d qdd = M^-1 (dr - dM qdd).
  // d/dq1: M does not depend on q1; only gravity does.
  const Eigen::Vector2d dr_dq1(g1 * c1 + g2 * c12, g2 * c12);
  // d/dq2: M, the Coriolis vector and gravity all depend on q2.
  Eigen::Matrix2d dM_dq2;
  dM_dq2 << -2.0 * k.b * s2, -k.b * s2, -k.b * s2, 0.0;
  const Eigen::Vector2d dcor_dq2 =
      k.b * c2 * Eigen::Vector2d(-(2.0 * qd(0) * qd(1) + qd(1) * qd(1)), qd(0) * qd(0));
  const Eigen::Vector2d dr_dq2 = -dcor_dq2 + Eigen::Vector2d(g2 * c12, g2 * c12);
  // d/dqd: Coriolis vector and damping.
  Eigen::Matrix2d dcor_dqd;
  dcor_dqd << -2.0 * qd(1), -2.0 * (qd(0) + qd(1)), 2.0 * qd(0), 0.0;
  dcor_dqd *= k.b * s2;
  const Eigen::Matrix2d dr_dqd = -dcor_dqd - DampingMatrix(p);

  DynamicsJacobian J;
  J.A.setZero();
  J.A.block<2, 2>(0, 2).setIdentity();
  J.A.block<2, 1>(2, 0) = Minv * dr_dq1;
  J.A.block<2, 1>(2, 1) = Minv * (dr_dq2 - dM_dq2 * qdd);
  J.A.block<2, 2>(2, 2) = Minv * dr_dqd;
  J.B.setZero();
  J.B.block<2, 2>(2, 0) = Minv;
  return J;
}

double KineticEnergy(const ArmParameters& p, const Vector4d& x) {
  const Eigen::Vector2d qd = x.tail<2>();
  return 0.5 * qd.dot(MassMatrix(p, x.head<2>()) * qd);
}

double PotentialEnergy(const ArmParameters& p, const Eigen::Vector2d& q) {
  return (p.m1 * p.lc1 + p.m2 * p.l1) * p.g * std::cos(q(0)) +
         p.m2 * p.g * p.lc2 * std::cos(q(0) + q(1));
}

ArmKinematics ForwardKinematics(const ArmParameters& p, const Eigen::Vector2d& q) {
  const Eigen::Vector2d dir1(-std::sin(q(0)), std::cos(q(0)));
  const Eigen::Vector2d dir2(-std::sin(q(0) + q(1)), std::cos(q(0) + q(1)));
  ArmKinematics k;
  k.com1 = p.lc1 * dir1;
  k.elbow = p.l1 * dir1;
  k.com2 = k.elbow + p.lc2 * dir2;
  k.tip = k.elbow + p.l2 * dir2;
  return k;
}

}  // namespace armctl::model
