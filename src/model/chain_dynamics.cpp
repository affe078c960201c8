#include "armctl/model/chain_dynamics.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <stdexcept>
#include <vector>

#include "armctl/linalg/decompositions.hpp"
#include "model/spatial_algebra.hpp"

namespace armctl::model {

using spatial::RigidInertia;
using spatial::Transform;

struct ChainDynamics::Impl {
  // A joint in the compiled form: its axis is z of its own (compiled) frame.
  struct Joint {
    JointType type = JointType::kRevolute;
    Eigen::Matrix3d placement_E;  // parent -> joint coordinates, at q = 0
    Eigen::Vector3d origin;       // the joint's origin in the parent's (compiled) frame
    Eigen::Matrix3d to_chain;     // the chain's joint frame <- the compiled frame
    double damping = 0.0;
    RigidInertia inertia;  // the link's, about the joint's origin, in the compiled frame
    int axis_index = 2;    // of S in a spatial vector: 2 (revolute, angular z), 5 (prismatic)
  };

  explicit Impl(const SerialChain& c);
  void RequireSize(const Eigen::VectorXd& x) const;
  void LinkTransforms(const Eigen::VectorXd& q);
  void Rnea(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
            const Eigen::Vector3d& gravity, Eigen::VectorXd& tau);
  void Crba(const Eigen::VectorXd& q, Eigen::MatrixXd& M);
  void FactorMassMatrix(const Eigen::VectorXd& q);
  void BaseFramePass(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                     const Eigen::VectorXd& qdd, const Eigen::Vector3d& gravity);
  void VelocityDerivatives(Eigen::MatrixXd& dtau_dqd, double scale, bool with_damping) const;
  void PositionDerivatives(Eigen::MatrixXd& dtau_dq) const;
  void Regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd,
                 Eigen::MatrixXd& Y);

  SerialChain chain;
  std::vector<Joint> joints;
  int n = 0;

  // Working memory, one entry per link: the links' frames and spatial quantities.
  std::vector<Transform> X;             // parent -> link at q
  std::vector<Vector6d> v, a, f;        // in the links' frames (RNEA)
  std::vector<RigidInertia> composite;  // CRBA, and the base-frame composites Yc
  Eigen::MatrixXd M;
  Eigen::LLT<Eigen::MatrixXd> llt;
  Eigen::VectorXd bias, zero;
  // The base-frame pass (the derivatives and C): axes, their rates, velocities, accelerations,
  // the position-derivative term u (dv_k of the header is -Sdot_k), composite forces F, and the
  // composites of B.
  std::vector<Vector6d> S, Sdot, vb, ab, u, F;
  std::vector<Matrix6d> Bc;
  std::vector<Vector6d> rowY, rowB;  // Yc_j S_j and Bc_j' S_j
};

namespace {

// A rotation taking z to `axis` (unit).
Eigen::Matrix3d ZToAxis(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

}  // namespace

std::vector<CompiledJoint> CompileChain(const SerialChain& chain) {
  // Each joint's frame turned so that its axis is z; the previous turn carried into this
  // joint's placement, and this turn into the link's inertia.
  std::vector<CompiledJoint> out;
  Eigen::Matrix3d previous = Eigen::Matrix3d::Identity();
  for (const ChainJoint& cj : chain.joints) {
    const double length = cj.axis.norm();
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw std::invalid_argument("serial chain: joint '" + cj.name +
                                  "' has an axis of zero length");
    }
    CompiledJoint j;
    j.type = cj.type;
    j.to_chain = ZToAxis(cj.axis / length);
    j.placement_E = (previous.transpose() * cj.rotation * j.to_chain).transpose();
    j.origin = previous.transpose() * cj.origin;
    j.damping = cj.damping;
    LinkInertia link = cj.inertia;
    link.com = j.to_chain.transpose() * cj.inertia.com;
    link.inertia = j.to_chain.transpose() * cj.inertia.inertia * j.to_chain;
    const RigidInertia spatial_inertia = spatial::SpatialInertia(link);
    j.mass = spatial_inertia.m;
    j.first_moment = spatial_inertia.h;
    j.origin_inertia = spatial_inertia.Ibar;
    out.push_back(j);
    previous = j.to_chain;
  }
  return out;
}

ChainDynamics::Impl::Impl(const SerialChain& c) : chain(c), n(c.dof()) {
  for (const CompiledJoint& cj : CompileChain(chain)) {
    Joint j;
    j.type = cj.type;
    j.axis_index = cj.axis_index();
    j.to_chain = cj.to_chain;
    j.placement_E = cj.placement_E;
    j.origin = cj.origin;
    j.damping = cj.damping;
    j.inertia = {cj.mass, cj.first_moment, cj.origin_inertia};
    joints.push_back(j);
  }
  X.resize(n);
  v.resize(n);
  a.resize(n);
  f.resize(n);
  composite.resize(n);
  M.resize(n, n);
  // Factorised once, so that its state is defined before any use (copies read it).
  llt.compute(Eigen::MatrixXd::Identity(n, n));
  bias.resize(n);
  zero = Eigen::VectorXd::Zero(n);
  for (auto* w : {&S, &Sdot, &vb, &ab, &u, &F, &rowY, &rowB}) w->resize(n);
  Bc.resize(n);
}

void ChainDynamics::Impl::RequireSize(const Eigen::VectorXd& x) const {
  if (x.size() != n) {
    throw std::invalid_argument("serial chain: a joint vector has " + std::to_string(x.size()) +
                                " entries, the chain " + std::to_string(n) + " joints");
  }
}

// X_i(q_i): the placement, then the joint's motion about (along) z.
void ChainDynamics::Impl::LinkTransforms(const Eigen::VectorXd& q) {
  for (int i = 0; i < n; ++i) {
    const Joint& j = joints[i];
    Transform& x = X[i];
    if (j.type == JointType::kRevolute) {
      const double c = std::cos(q(i)), s = std::sin(q(i));
      x.E.row(0) = c * j.placement_E.row(0) + s * j.placement_E.row(1);
      x.E.row(1) = c * j.placement_E.row(1) - s * j.placement_E.row(0);
      x.E.row(2) = j.placement_E.row(2);
      x.r = j.origin;
    } else {
      x.E = j.placement_E;
      x.r = j.origin + q(i) * j.placement_E.row(2).transpose();
    }
  }
}

// The recursive Newton-Euler algorithm (Featherstone 2008, table 5.1), in the links' frames.
void ChainDynamics::Impl::Rnea(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                               const Eigen::VectorXd& qdd, const Eigen::Vector3d& gravity,
                               Eigen::VectorXd& tau) {
  LinkTransforms(q);
  // Outward: velocities and accelerations, the base accelerating up against gravity.
  Vector6d v_parent = Vector6d::Zero(), a_parent = Vector6d::Zero();
  a_parent.tail<3>() = -gravity;
  for (int i = 0; i < n; ++i) {
    const Joint& j = joints[i];
    const int k = j.axis_index;
    v[i] = X[i].Motion(v_parent);
    v[i](k) += qd(i);
    a[i] = X[i].Motion(a_parent);
    a[i](k) += qdd(i);
    // + (v x S) qd, with S the unit z (angular or linear): z x w = (-w_y, w_x, 0).
    const Vector6d& vi = v[i];
    if (k == 2) {
      a[i](0) += vi(1) * qd(i), a[i](1) -= vi(0) * qd(i);
      a[i](3) += vi(4) * qd(i), a[i](4) -= vi(3) * qd(i);
    } else {
      a[i](3) += vi(1) * qd(i), a[i](4) -= vi(0) * qd(i);
    }
    f[i] = j.inertia.Times(a[i]) + spatial::CrossForce(vi, j.inertia.Times(vi));
    v_parent = vi;
    a_parent = a[i];
  }
  // Inward: each joint's torque, its link's force passed to the parent.
  if (tau.size() != n) tau.resize(n);
  for (int i = n - 1; i >= 0; --i) {
    tau(i) = f[i](joints[i].axis_index) + joints[i].damping * qd(i);
    if (i > 0) f[i - 1] += X[i].ForceBack(f[i]);
  }
}

// The composite-rigid-body algorithm (Featherstone 2008, table 6.2).
void ChainDynamics::Impl::Crba(const Eigen::VectorXd& q, Eigen::MatrixXd& out) {
  LinkTransforms(q);
  for (int i = 0; i < n; ++i) composite[i] = joints[i].inertia;
  for (int i = n - 1; i > 0; --i) composite[i - 1] += composite[i].InParent(X[i]);
  if (out.rows() != n || out.cols() != n) out.resize(n, n);
  for (int i = 0; i < n; ++i) {
    Vector6d F_i = composite[i].Times(Vector6d::Unit(joints[i].axis_index));
    out(i, i) = F_i(joints[i].axis_index);
    for (int j = i; j > 0; --j) {
      F_i = X[j].ForceBack(F_i);
      out(i, j - 1) = out(j - 1, i) = F_i(joints[j - 1].axis_index);
    }
  }
}

void ChainDynamics::Impl::FactorMassMatrix(const Eigen::VectorXd& q) {
  Crba(q, M);
  llt.compute(M);
  if (llt.info() != Eigen::Success) {
    throw std::domain_error("serial chain: the mass matrix is not positive definite");
  }
  // Accelerations from a matrix singular to working precision would be noise. On this hot path
  // the factor's diagonal bounds the condition from below, cond(M) >= (max L_ii / min L_ii)^2,
  // in O(n); the readers' MassMatrixProblem has checked the full estimate (rcond) at load.
  const Eigen::VectorXd diagonal = llt.matrixLLT().diagonal().cwiseAbs();
  const double ratio = diagonal.minCoeff() / diagonal.maxCoeff();
  if (!(ratio * ratio >= kMinMassMatrixRcond)) {
    throw std::domain_error(fmt::format(
        "serial chain: the mass matrix is singular to working precision (its Cholesky factor's "
        "diagonal spans {:.2g}^-1 squared)",
        ratio));
  }
}

// One pass in the base frame: the axes S_i, their rates Sdot_i = v_{i-1} x S_i, the links'
// velocities, accelerations, inertias Y_i and forces f_i; then the composites Yc, Bc, F from
// the tip in, and the per-joint term u_k and the rows Yc_j S_j, Bc_j' S_j.
void ChainDynamics::Impl::BaseFramePass(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                        const Eigen::VectorXd& qdd,
                                        const Eigen::Vector3d& gravity) {
  LinkTransforms(q);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // base <- link
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Vector6d v_parent = Vector6d::Zero(), a_parent = Vector6d::Zero();
  a_parent.tail<3>() = -gravity;
  for (int i = 0; i < n; ++i) {
    const Joint& j = joints[i];
    p += R * X[i].r;
    R = R * X[i].E.transpose();
    const Eigen::Vector3d z = R.col(2);
    if (j.type == JointType::kRevolute) {
      S[i] << z, p.cross(z);
    } else {
      S[i] << Eigen::Vector3d::Zero(), z;
    }
    Sdot[i] = spatial::CrossMotion(v_parent, S[i]);
    u[i] = spatial::CrossMotion(S[i], a_parent) + spatial::CrossMotion(Sdot[i], v_parent);
    vb[i] = v_parent + S[i] * qd(i);
    ab[i] = a_parent + S[i] * qdd(i) + Sdot[i] * qd(i);
    // The link's inertia in the base frame; its force and B_i = P + P' + H(Y v), P = v x* Y.
    const RigidInertia Y = j.inertia.InParent(Transform{R.transpose(), p});
    const Vector6d Yv = Y.Times(vb[i]);
    F[i] = Y.Times(ab[i]) + spatial::CrossForce(vb[i], Yv);
    const Matrix6d P = spatial::CrossForceMatrix(vb[i]) * Y.Matrix();
    Bc[i] = P + P.transpose() + spatial::ForceCrossOperator(Yv);
    composite[i] = Y;
    v_parent = vb[i];
    a_parent = ab[i];
  }
  // Composites, from the tip in.
  for (int i = n - 1; i > 0; --i) {
    composite[i - 1] += composite[i];
    Bc[i - 1] += Bc[i];
    F[i - 1] += F[i];
  }
  for (int j = 0; j < n; ++j) {
    rowY[j] = composite[j].Times(S[j]);
    rowB[j] = Bc[j].transpose() * S[j];
  }
}

// dtau/dqd (scaled: 2 C = dtau/dqd - D) from the base-frame pass.
void ChainDynamics::Impl::VelocityDerivatives(Eigen::MatrixXd& out, double scale,
                                              bool with_damping) const {
  if (out.rows() != n || out.cols() != n) out.resize(n, n);
  for (int k = 0; k < n; ++k) {
    // m = max(j, k) = k for j < k: the column's vector, Bc_k S_k + 2 Yc_k Sdot_k.
    const Vector6d column = Bc[k] * S[k] + 2.0 * composite[k].Times(Sdot[k]);
    for (int j = 0; j < k; ++j) out(j, k) = scale * S[j].dot(column);
    for (int j = k; j < n; ++j) {
      out(j, k) = scale * (rowB[j].dot(S[k]) + 2.0 * rowY[j].dot(Sdot[k]));
    }
    if (with_damping) out(k, k) += joints[k].damping;
  }
}

void ChainDynamics::Impl::PositionDerivatives(Eigen::MatrixXd& out) const {
  if (out.rows() != n || out.cols() != n) out.resize(n, n);
  for (int k = 0; k < n; ++k) {
    const Vector6d column =
        spatial::CrossForce(S[k], F[k]) - composite[k].Times(u[k]) + Bc[k] * Sdot[k];
    for (int j = 0; j < k; ++j) out(j, k) = S[j].dot(column);
    for (int j = k; j < n; ++j) out(j, k) = rowB[j].dot(Sdot[k]) - rowY[j].dot(u[k]);
  }
}

namespace {

// L(x): Ibar x = L(x) [xx, xy, xz, yy, yz, zz].
Eigen::Matrix<double, 3, 6> InertiaTimes(const Eigen::Vector3d& x) {
  Eigen::Matrix<double, 3, 6> L;
  L << x(0), x(1), x(2), 0.0, 0.0, 0.0,  //
      0.0, x(0), 0.0, x(1), x(2), 0.0,   //
      0.0, 0.0, x(0), 0.0, x(1), x(2);
  return L;
}

// The link's force f = I a + v x* I v as a linear map of its 10 parameters (m, h, Ibar), all in
// one frame: with v = [w; u], a = [alpha; b],
//   f = [L(alpha) + w x L(w)] Ibar + [-b x - w x u x + u x w x] h      (moment)
//       m (b + w x u) + [alpha x + w x w x] h                          (force).
Eigen::Matrix<double, 6, 10> ForceRegressor(const Vector6d& v, const Vector6d& a) {
  const Eigen::Vector3d w = v.head<3>(), u = v.tail<3>(), alpha = a.head<3>(), b = a.tail<3>();
  const Eigen::Matrix3d wx = spatial::Skew(w), ux = spatial::Skew(u);
  Eigen::Matrix<double, 6, 10> A = Eigen::Matrix<double, 6, 10>::Zero();
  A.block<3, 1>(3, 0) = b + w.cross(u);
  A.block<3, 3>(0, 1) = -spatial::Skew(b) - wx * ux + ux * wx;
  A.block<3, 3>(3, 1) = spatial::Skew(alpha) + wx * wx;
  A.block<3, 6>(0, 4) = InertiaTimes(alpha) + wx * InertiaTimes(w);
  return A;
}

}  // namespace

// The RNEA's motion, each link's force regressor in its compiled frame (from the chain frame's
// parameters: rotate the motion in, the force back), carried inward to every joint it loads.
void ChainDynamics::Impl::Regressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y) {
  Rnea(q, qd, qdd, chain.gravity, bias);  // v and a of every link (the torques unused)
  const Eigen::Index p = kParametersPerLink;
  if (Y.rows() != n || Y.cols() != (p + 1) * n) Y.resize(n, (p + 1) * n);
  Y.setZero();
  for (int j = 0; j < n; ++j) {
    const Eigen::Matrix3d& R = joints[j].to_chain;  // chain <- compiled
    Vector6d vc, ac;
    vc << R * v[j].head<3>(), R * v[j].tail<3>();
    ac << R * a[j].head<3>(), R * a[j].tail<3>();
    const Eigen::Matrix<double, 6, 10> Ac = ForceRegressor(vc, ac);
    Eigen::Matrix<double, 6, 10> F;
    F.topRows<3>() = R.transpose() * Ac.topRows<3>();
    F.bottomRows<3>() = R.transpose() * Ac.bottomRows<3>();
    for (int i = j; i >= 0; --i) {
      Y.block(i, p * j, 1, p) = F.row(joints[i].axis_index);
      if (i > 0) {
        for (int c = 0; c < p; ++c) F.col(c) = X[i].ForceBack(F.col(c));
      }
    }
    Y(j, p * n + j) = qd(j);
  }
}

std::string MassMatrixProblem(const SerialChain& chain) {
  ChainDynamics dynamics(chain);
  const int n = dynamics.dof();
  // q = 0, and each joint at the middle and the quarters of its travel ([-pi, pi] without one),
  // the joints in and out of phase.
  Eigen::MatrixXd M;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
    for (int i = 0; k > 0 && i < n; ++i) {
      const JointLimits& l = chain.joints[i].limits;
      const double lo = l.lower.value_or(-M_PI), hi = l.upper.value_or(M_PI);
      const double at[] = {0.5, 0.25, 0.75, i % 2 == 0 ? 0.25 : 0.75};
      q(i) = lo + (hi - lo) * at[k - 1];
    }
    dynamics.MassMatrix(q, M);
    const Eigen::LLT<Eigen::MatrixXd> llt(M);
    const double rcond = llt.info() == Eigen::Success ? llt.rcond() : 0.0;
    if (!(rcond >= kMinMassMatrixRcond)) {
      return fmt::format(
          "the mass matrix is singular to working precision at q = [{:.3g}] "
          "(reciprocal condition number {:.2g}): masses and inertias too far apart",
          fmt::join(q, ", "), rcond);
    }
  }
  return "";
}

Eigen::VectorXd ChainDynamicParameters(const SerialChain& chain) {
  const Eigen::Index n = chain.dof(), p = kParametersPerLink;
  Eigen::VectorXd theta(n * (p + 1));
  for (int j = 0; j < n; ++j) {
    const LinkInertia& l = chain.joints[j].inertia;
    const Eigen::Matrix3d Ibar =
        l.inertia +
        l.mass * (l.com.squaredNorm() * Eigen::Matrix3d::Identity() - l.com * l.com.transpose());
    theta.segment(p * j, p) << l.mass, l.mass * l.com, Ibar(0, 0), Ibar(0, 1), Ibar(0, 2),
        Ibar(1, 1), Ibar(1, 2), Ibar(2, 2);
    theta(p * n + j) = chain.joints[j].damping;
  }
  return theta;
}

ChainDynamics::ChainDynamics(const SerialChain& chain) : impl_(std::make_unique<Impl>(chain)) {}
ChainDynamics::ChainDynamics(const ChainDynamics& other)
    : impl_(std::make_unique<Impl>(*other.impl_)) {}
ChainDynamics& ChainDynamics::operator=(const ChainDynamics& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
ChainDynamics::ChainDynamics(ChainDynamics&&) noexcept = default;
ChainDynamics& ChainDynamics::operator=(ChainDynamics&&) noexcept = default;
ChainDynamics::~ChainDynamics() = default;

int ChainDynamics::dof() const { return impl_->n; }
const SerialChain& ChainDynamics::chain() const { return impl_->chain; }

void ChainDynamics::InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) {
  for (const auto* x : {&q, &qd, &qdd}) impl_->RequireSize(*x);
  impl_->Rnea(q, qd, qdd, impl_->chain.gravity, tau);
}

void ChainDynamics::MassMatrix(const Eigen::VectorXd& q, Eigen::MatrixXd& M) {
  impl_->RequireSize(q);
  impl_->Crba(q, M);
}

void ChainDynamics::ForwardDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                    const Eigen::VectorXd& tau, Eigen::VectorXd& qdd) {
  for (const auto* x : {&q, &qd, &tau}) impl_->RequireSize(*x);
  Impl& m = *impl_;
  m.Rnea(q, qd, m.zero, m.chain.gravity, m.bias);
  m.FactorMassMatrix(q);
  qdd = tau - m.bias;
  m.llt.solveInPlace(qdd);
}

void ChainDynamics::CoriolisMatrix(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   Eigen::MatrixXd& C) {
  for (const auto* x : {&q, &qd}) impl_->RequireSize(*x);
  impl_->BaseFramePass(q, qd, impl_->zero, Eigen::Vector3d::Zero());
  impl_->VelocityDerivatives(C, 0.5, false);
}

void ChainDynamics::InverseDynamicsDerivatives(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                               const Eigen::VectorXd& qdd,
                                               InverseDynamicsJacobians& out) {
  for (const auto* x : {&q, &qd, &qdd}) impl_->RequireSize(*x);
  impl_->BaseFramePass(q, qd, qdd, impl_->chain.gravity);
  impl_->PositionDerivatives(out.dtau_dq);
  impl_->VelocityDerivatives(out.dtau_dqd, 1.0, true);
}

void ChainDynamics::ForwardDynamicsDerivatives(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                               const Eigen::VectorXd& tau, Eigen::VectorXd& qdd,
                                               ForwardDynamicsJacobians& out) {
  ForwardDynamics(q, qd, tau, qdd);
  Impl& m = *impl_;
  m.BaseFramePass(q, qd, qdd, m.chain.gravity);
  // d qdd = M^-1 (d tau - dtau/dq dq - dtau/dqd dqd).
  m.PositionDerivatives(out.dqdd_dq);
  m.VelocityDerivatives(out.dqdd_dqd, 1.0, true);
  m.llt.solveInPlace(out.dqdd_dq);
  m.llt.solveInPlace(out.dqdd_dqd);
  out.dqdd_dq = -out.dqdd_dq;
  out.dqdd_dqd = -out.dqdd_dqd;
  if (out.dqdd_dtau.rows() != m.n || out.dqdd_dtau.cols() != m.n) out.dqdd_dtau.resize(m.n, m.n);
  out.dqdd_dtau.setIdentity();
  m.llt.solveInPlace(out.dqdd_dtau);
}

void ChainDynamics::InverseDynamicsRegressor(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd, Eigen::MatrixXd& Y) {
  for (const auto* x : {&q, &qd, &qdd}) impl_->RequireSize(*x);
  impl_->Regressor(q, qd, qdd, Y);
}

ChainPoses ChainDynamics::ForwardKinematics(const Eigen::VectorXd& q) {
  impl_->RequireSize(q);
  Impl& m = *impl_;
  m.LinkTransforms(q);
  ChainPoses out;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < m.n; ++i) {
    p += R * m.X[i].r;
    R = R * m.X[i].E.transpose();
    out.rotation.push_back(R * m.joints[i].to_chain.transpose());
    out.origin.push_back(p);
  }
  return out;
}

Eigen::VectorXd CoulombVelocityScales(ChainDynamics& dynamics) {
  const Eigen::Index n = dynamics.dof();
  Eigen::MatrixXd M;
  dynamics.MassMatrix(Eigen::VectorXd::Zero(n), M);
  Eigen::VectorXd v(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double friction = dynamics.chain().joints[static_cast<size_t>(j)].friction;
    v(j) = std::max(kCoulombVelocityScale, friction / (kCoulombMaxRate * M(j, j)));
  }
  return v;
}

}  // namespace armctl::model
