#pragma once

// The dynamics of a serial chain (model/serial_chain.hpp), fast: the chain is compiled once
// into the form the algorithms want, and each call works in memory held by the object, so
// that no call allocates (what a simulation's inner loop, a Monte Carlo study and a benchmark
// need; Pinocchio's Model and Data, in one class).
//
// The compiled form turns every joint about its own z axis (a joint's frame is rotated so that
// its axis is z; the link's inertia and the next joint's placement follow), which makes a
// joint's motion subspace a unit vector and its rotation a plane rotation. What the caller
// sees is in the chain's own frames.
//
// Algorithms (Featherstone 2008; Carpentier and Mansard, "Analytical derivatives of rigid body
// dynamics algorithms", RSS 2018, for the derivatives):
// - inverse dynamics by the recursive Newton-Euler algorithm, in the links' frames;
// - M(q) by the composite-rigid-body algorithm;
// - forward dynamics by a Cholesky factorisation of M;
// - the Coriolis matrix and the first derivatives of inverse dynamics by one pass in the base
//   frame: with S_j the joint axes, v_i, a_i, Y_i, f_i the links' velocities, accelerations,
//   inertias and forces, all in the base frame, and the composites Yc_m = sum_{i>=m} Y_i,
//   Bc_m = sum_{i>=m} B_i with B_i = v_i x* Y_i - Y_i v_i x + H(Y_i v_i) (H: spatial_algebra.hpp),
//     dtau_j/dqd_k = S_j' (Bc_m S_k + 2 Yc_m Sdot_k) + d_j [j = k],   m = max(j, k),
//     dtau_j/dq_k  = -S_j' (Yc_j u_k + Bc_j dv_k)                        (j >= k),
//                  =  S_j' (S_k x* F_k - Yc_k u_k - Bc_k dv_k)            (j < k),
//   where Sdot_k = v_{k-1} x S_k, dv_k = S_k x v_{k-1}, u_k = S_k x a_{k-1} - dv_k x v_{k-1}
//   and F_k = sum_{i>=k} f_i; and C_jk = S_j' (Yc_m Sdot_k + Bc_m S_k / 2), for which
//   dM/dt - 2 C is skew-symmetric and C qd is the velocity part of the bias torques.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "armctl/model/serial_chain.hpp"

namespace armctl::model {

/// The first derivatives of inverse dynamics, tau(q, qd, qdd): dtau/dqdd is M(q).
struct InverseDynamicsJacobians {
  Eigen::MatrixXd dtau_dq;   ///< n x n, N m/rad
  Eigen::MatrixXd dtau_dqd;  ///< n x n, N m s/rad
};

/// The first derivatives of forward dynamics, qdd(q, qd, tau).
struct ForwardDynamicsJacobians {
  Eigen::MatrixXd dqdd_dq;    ///< n x n, 1/s^2
  Eigen::MatrixXd dqdd_dqd;   ///< n x n, 1/s
  Eigen::MatrixXd dqdd_dtau;  ///< n x n, M(q)^-1
};

/// A link's dynamic parameters: m, the first moment h = m c (3), and the rotational inertia
/// about the joint's origin Ibar = I_c + m (|c|^2 1 - c c^T) as xx, xy, xz, yy, yz, zz (6),
/// all in the chain's joint frame.
inline constexpr int kParametersPerLink = 10;

/// theta: every link's kParametersPerLink parameters in joint order, then every joint's viscous
/// damping. Inverse dynamics is Y theta (ChainDynamics::InverseDynamicsRegressor).
Eigen::VectorXd ChainDynamicParameters(const SerialChain& chain);

/// A joint as ChainDynamics computes with it (the compiled form of this header's account):
/// turned so that its axis is z of its own frame. What the exported C of a model-based law
/// (codegen) runs its Newton-Euler passes on, so that it follows the library's arithmetic.
struct CompiledJoint {
  JointType type = JointType::kRevolute;
  Eigen::Matrix3d placement_E;  ///< parent -> joint coordinates at q = 0 (compiled frames)
  Eigen::Vector3d origin;       ///< the joint's origin in the parent's compiled frame
  Eigen::Matrix3d to_chain;     ///< the chain's joint frame <- the compiled frame
  double damping = 0.0;
  double mass = 0.0;               ///< kg
  Eigen::Vector3d first_moment;    ///< h = m c, in the compiled frame
  Eigen::Matrix3d origin_inertia;  ///< Ibar, about the joint's origin, compiled frame
  /// The spatial-vector index of the joint's motion: 2 (revolute, angular z), 5 (prismatic).
  int axis_index() const { return type == JointType::kRevolute ? 2 : 5; }
};

/// `chain` compiled (ChainDynamics does this once). @throws std::invalid_argument when a
/// joint's axis has zero length.
std::vector<CompiledJoint> CompileChain(const SerialChain& chain);

/// The smallest reciprocal condition number of M(q) ForwardDynamics accepts.
inline constexpr double kMinMassMatrixRcond = 1e-12;

/// The reason M(q) of `chain` is singular to working precision (reciprocal condition number
/// below kMinMassMatrixRcond) at q = 0 or at the middle or quarters of the joints' travel, or
/// an empty string. The readers of URDF and MJCF refuse such an arm.
std::string MassMatrixProblem(const SerialChain& chain);

/// One chain's algorithms and their working memory. Not for concurrent use: a thread makes its
/// own (copies are independent). Every vector argument has dof() entries (@throws
/// std::invalid_argument otherwise); outputs are resized when they are not of the right size,
/// and then no call allocates.
class ChainDynamics {
 public:
  /// @throws std::invalid_argument when a joint's axis has zero length.
  explicit ChainDynamics(const SerialChain& chain);
  ChainDynamics(const ChainDynamics& other);
  ChainDynamics& operator=(const ChainDynamics& other);
  ChainDynamics(ChainDynamics&&) noexcept;
  ChainDynamics& operator=(ChainDynamics&&) noexcept;
  ~ChainDynamics();

  int dof() const;
  const SerialChain& chain() const;

  /// tau = M(q) qdd + C(q, qd) qd + D qd + G(q), N m (N for a prismatic joint).
  void InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& qdd, Eigen::VectorXd& tau);
  /// M(q): symmetric positive definite (for physical inertias).
  void MassMatrix(const Eigen::VectorXd& q, Eigen::MatrixXd& M);
  /// qdd = M(q)^-1 (tau - C qd - D qd - G). @throws std::domain_error if M is not positive
  /// definite or is singular to working precision at q: the squared ratio of its Cholesky
  /// factor's smallest to largest diagonal entry below kMinMassMatrixRcond (a bound on the
  /// reciprocal condition number from above, in O(n); MassMatrixProblem estimates it fully).
  void ForwardDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& tau, Eigen::VectorXd& qdd);
  /// C(q, qd), n x n: C qd = the bias torques' velocity part, dM/dt - 2 C skew-symmetric.
  void CoriolisMatrix(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::MatrixXd& C);
  /// The exact first derivatives of InverseDynamics at (q, qd, qdd).
  void InverseDynamicsDerivatives(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd, InverseDynamicsJacobians& out);
  /// The exact first derivatives of ForwardDynamics at (q, qd, tau); qdd is its value.
  void ForwardDynamicsDerivatives(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& tau, Eigen::VectorXd& qdd,
                                  ForwardDynamicsJacobians& out);
  /// The pose of every link's frame (the chain's frames) in the base frame.
  ChainPoses ForwardKinematics(const Eigen::VectorXd& q);
  /// Y(q, qd, qdd), n x kParametersPerLink n + n: inverse dynamics is linear in the chain's
  /// dynamic parameters, tau = Y theta with theta = ChainDynamicParameters(chain()).
  void InverseDynamicsRegressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y);

 private:
  struct Impl;  // the compiled chain and the working memory (chain_dynamics.cpp)
  std::unique_ptr<Impl> impl_;
};

/// Coulomb friction as the nonlinear plant applies it (sim/chain_simulator.hpp): a joint with
/// friction F feels -F tanh(qd / v), the sign smoothed over a few v so that the integrator meets
/// a continuous right-hand side (a joint held below F creeps at about v atanh(|tau| / F) instead
/// of sticking). v is kCoulombVelocityScale, rad/s (m/s), raised to F / (kCoulombMaxRate M_jj)
/// where friction F on a joint of inertia M_jj (at q = 0) would make the equations stiffer than
/// kCoulombMaxRate 1/s near rest: a joint of large friction then barely creeps, and its run
/// stays fast instead of the integrator's steps shrinking to M_jj v / F.
inline constexpr double kCoulombVelocityScale = 1e-3;
inline constexpr double kCoulombMaxRate = 1e4;

/// The velocity scale v_j of each joint's Coulomb friction on `dynamics`' chain (see above).
Eigen::VectorXd CoulombVelocityScales(ChainDynamics& dynamics);

}  // namespace armctl::model
