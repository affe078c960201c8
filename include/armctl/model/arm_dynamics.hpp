#pragma once

// Euler-Lagrange model of the planar two-link arm (thesis section 2.2, equation (2.11)):
//
//   tau = M(q) qdd + Cr(q, qd) qd + Dc qd + G(q)
//
// Conventions (docs/thesis-notes.md): q = [q1, q2] in rad, measured from the vertical upright
// position, q2 relative to link 1; state x = [q1, q2, q1dot, q2dot]; input u = [tau1, tau2] in
// N m. The plane is (horizontal, vertical) with gravity along -vertical.

#include <Eigen/Core>

#include "armctl/model/arm_parameters.hpp"

namespace armctl::model {

using Vector4d = Eigen::Matrix<double, 4, 1>;
using Matrix4d = Eigen::Matrix<double, 4, 4>;
using Matrix42d = Eigen::Matrix<double, 4, 2>;

/// The three constants the mass matrix is made of:
///   M(q) = [[a + 2 b cos q2, d + b cos q2], [d + b cos q2, d]],  kg m^2,
/// a = m1 lc1^2 + m2 (l1^2 + lc2^2) + I1 + I2, b = m2 l1 lc2, d = m2 lc2^2 + I2. b also scales the
/// Coriolis terms (Cr = b sin q2 [...]). Derived here once for every module that needs them.
struct InertiaConstants {
  double a;
  double b;
  double d;
};

InertiaConstants Inertia(const ArmParameters& p);

/// Mass (inertia) matrix M(q), 2x2, symmetric positive definite for admissible parameters.
/// Depends on q only through cos(q2). Units kg m^2.
Eigen::Matrix2d MassMatrix(const ArmParameters& p, const Eigen::Vector2d& q);

/// Inverse of the mass matrix, in closed form (2x2 adjugate over the determinant).
Eigen::Matrix2d MassMatrixInverse(const ArmParameters& p, const Eigen::Vector2d& q);

/// The thesis's Coriolis/centrifugal matrix Cr(q, qd) of (2.10):
///   Cr = m2 l1 lc2 sin(q2) [[-2 q2dot, -q2dot], [q1dot, 0]].
/// Cr qd is the true Coriolis vector, but Mdot - 2 Cr is not skew-symmetric.
Eigen::Matrix2d CoriolisMatrix(const ArmParameters& p, const Eigen::Vector2d& q,
                               const Eigen::Vector2d& qd);

/// The Coriolis matrix built from Christoffel symbols of the first kind:
///   C = m2 l1 lc2 sin(q2) [[-q2dot, -(q1dot + q2dot)], [q1dot, 0]].
/// C qd equals CoriolisMatrix(p, q, qd) qd, and Mdot - 2 C is skew-symmetric.
Eigen::Matrix2d ChristoffelCoriolisMatrix(const ArmParameters& p, const Eigen::Vector2d& q,
                                          const Eigen::Vector2d& qd);

/// The gravity coefficients [g1, g2], N m: G(q) = -[g1 sin q1 + g2 sin(q1 + q2);
/// g2 sin(q1 + q2)] with g1 = (m1 lc1 + m2 l1) g and g2 = m2 lc2 g.
Eigen::Vector2d GravityCoefficients(const ArmParameters& p);

/// Gravity vector G(q) = dU/dq, N m. Zero at the four equilibria q1, q2 in {0, pi}.
Eigen::Vector2d GravityVector(const ArmParameters& p, const Eigen::Vector2d& q);

/// Viscous damping matrix Dc = diag(d1, d2), N m s/rad.
Eigen::Matrix2d DampingMatrix(const ArmParameters& p);

/// State derivative xdot = f(x, u) = [qd; M^-1 (u - Cr qd - Dc qd - G)] of (2.12), (2.15).
Vector4d ForwardDynamics(const ArmParameters& p, const Vector4d& x, const Eigen::Vector2d& u);

/// Joint torques tau = M qdd + Cr qd + Dc qd + G (2.11), N m.
Eigen::Vector2d InverseDynamics(const ArmParameters& p, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& qd, const Eigen::Vector2d& qdd);

/// Analytic Jacobians of ForwardDynamics: A = df/dx (4x4), B = df/du (4x2), gravity included.
struct DynamicsJacobian {
  Matrix4d A;
  Matrix42d B;
};

/// Evaluates the Jacobians of f(x, u) at any state and input (not only at equilibria).
DynamicsJacobian ForwardDynamicsJacobian(const ArmParameters& p, const Vector4d& x,
                                         const Eigen::Vector2d& u);

/// Kinetic energy 0.5 qd' M(q) qd, J.
double KineticEnergy(const ArmParameters& p, const Vector4d& x);

/// Potential energy U(q) = (m1 lc1 + m2 l1) g cos(q1) + m2 g lc2 cos(q1 + q2), J, zero at the
/// height of joint 1.
double PotentialEnergy(const ArmParameters& p, const Eigen::Vector2d& q);

/// Points of the arm in the plane (horizontal, vertical), m, joint 1 at the origin.
struct ArmKinematics {
  Eigen::Vector2d com1;   ///< centre of mass of link 1
  Eigen::Vector2d elbow;  ///< joint 2
  Eigen::Vector2d com2;   ///< centre of mass of link 2
  Eigen::Vector2d tip;    ///< end of link 2
};

/// Forward kinematics of the centres of mass, the elbow and the tip (thesis section 2.2).
ArmKinematics ForwardKinematics(const ArmParameters& p, const Eigen::Vector2d& q);

}  // namespace armctl::model
