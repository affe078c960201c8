#include "armctl/model/serial_chain.hpp"

#include <Eigen/Geometry>
#include <initializer_list>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::model {

namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v(2), v(1), v(2), 0.0, -v(0), -v(1), v(0), 0.0;
  return s;
}

// A spatial transform from frame A to frame B: E rotates A's coordinates into B's, r is B's
// origin in A. Motion vectors map by X = [E, 0; -E r x, E], forces by X^-T.
struct Transform {
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();

  Vector6d Motion(const Vector6d& m) const {  // X m
    Vector6d out;
    out.head<3>() = E * m.head<3>();
    out.tail<3>() = E * (m.tail<3>() - r.cross(m.head<3>()));
    return out;
  }
  Vector6d ForceBack(const Vector6d& f) const {  // X^T f: a force in B expressed in A
    Vector6d out;
    const Eigen::Vector3d n = E.transpose() * f.head<3>();
    const Eigen::Vector3d force = E.transpose() * f.tail<3>();
    out.head<3>() = n + r.cross(force);
    out.tail<3>() = force;
    return out;
  }
  // this then `next` (A -> B -> C).
  Transform Then(const Transform& next) const { return {next.E * E, r + E.transpose() * next.r}; }
};

// v x m (crm) and v x* f (crf).
Vector6d CrossMotion(const Vector6d& v, const Vector6d& m) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}
Vector6d CrossForce(const Vector6d& v, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

// A rigid body's spatial inertia about its frame's origin, by its 10 numbers: the mass, the
// first moment h = m c and the rotational inertia about the origin, Ibar = I_c + m c x c x^T.
// As a matrix it is [Ibar, h x; h x^T, m 1].
struct RigidInertia {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Ibar = Eigen::Matrix3d::Zero();

  Vector6d Times(const Vector6d& motion) const {  // I [w; v] = [Ibar w + h x v; m v + w x h]
    const Eigen::Vector3d w = motion.head<3>(), v = motion.tail<3>();
    Vector6d f;
    f.head<3>() = Ibar * w + h.cross(v);
    f.tail<3>() = m * v + w.cross(h);
    return f;
  }
  // X^T I X: this inertia, given in B, expressed in A (X: A -> B, E and r):
  // h_A = E^T h + m r, Ibar_A = E^T Ibar E - h' x r x - r x h' x - m r x r x with h' = E^T h.
  RigidInertia InParent(const Transform& X) const {
    const Eigen::Vector3d hr = X.E.transpose() * h;
    const Eigen::Matrix3d rx = Skew(X.r), hx = Skew(hr);
    return {m, hr + m * X.r, X.E.transpose() * Ibar * X.E - hx * rx - rx * hx - m * rx * rx};
  }
  RigidInertia& operator+=(const RigidInertia& o) {
    m += o.m;
    h += o.h;
    Ibar += o.Ibar;
    return *this;
  }
};

RigidInertia SpatialInertia(const LinkInertia& l) {
  const Eigen::Matrix3d c = Skew(l.com);
  return {l.mass, l.mass * l.com, l.inertia + l.mass * c * c.transpose()};
}

Vector6d MotionSubspace(const ChainJoint& j) {
  Vector6d s = Vector6d::Zero();
  if (j.type == JointType::kRevolute) {
    s.head<3>() = j.axis;
  } else {
    s.tail<3>() = j.axis;
  }
  return s;
}

// Parent -> link i at q_i: the fixed placement, then the joint's motion.
Transform LinkTransform(const ChainJoint& j, double q) {
  const Transform placement{j.rotation.transpose(), j.origin};
  Transform motion;
  if (j.type == JointType::kRevolute) {
    motion.E = Eigen::AngleAxisd(q, j.axis).toRotationMatrix().transpose();
  } else {
    motion.r = q * j.axis;
  }
  return placement.Then(motion);
}

void RequireSizes(const SerialChain& chain, std::initializer_list<const Eigen::VectorXd*> v) {
  for (const Eigen::VectorXd* x : v) {
    if (x->size() != chain.dof()) {
      throw std::invalid_argument("serial chain: a joint vector is not of the chain's size");
    }
  }
}

}  // namespace

SerialChain ThesisChain(const ArmParameters& p) {
  SerialChain chain;
  chain.gravity = Eigen::Vector3d(0.0, -p.g, 0.0);
  const auto joint = [](const char* name, double at, double mass, double com, double inertia,
                        double damping) {
    ChainJoint j;
    j.name = name;
    j.origin = Eigen::Vector3d(0.0, at, 0.0);
    j.damping = damping;
    j.link.mass = mass;
    j.link.com = Eigen::Vector3d(0.0, com, 0.0);
    // A planar link: only its inertia about z moves the dynamics; the others make it physical.
    j.link.inertia = Eigen::Vector3d(inertia, inertia, inertia).asDiagonal();
    return j;
  };
  chain.joints.push_back(joint("joint1", 0.0, p.m1, p.lc1, p.I1, p.d1));
  chain.joints.push_back(joint("joint2", p.l1, p.m2, p.lc2, p.I2, p.d2));
  return chain;
}

Eigen::VectorXd InverseDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  RequireSizes(chain, {&q, &qd, &qdd});
  const int n = chain.dof();
  std::vector<Transform> up(n);
  std::vector<Vector6d> s(n), v(n), f(n);
  // Outward: velocities and accelerations, the base accelerating up against gravity.
  Vector6d v_parent = Vector6d::Zero(), a_parent = Vector6d::Zero();
  a_parent.tail<3>() = -chain.gravity;
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joints[i];
    up[i] = LinkTransform(j, q(i));
    s[i] = MotionSubspace(j);
    v[i] = up[i].Motion(v_parent) + s[i] * qd(i);
    const Vector6d a = up[i].Motion(a_parent) + s[i] * qdd(i) + CrossMotion(v[i], s[i]) * qd(i);
    const RigidInertia I = SpatialInertia(j.link);
    f[i] = I.Times(a) + CrossForce(v[i], I.Times(v[i]));
    v_parent = v[i];
    a_parent = a;
  }
  // Inward: each joint's torque, its link's force passed to the parent.
  Eigen::VectorXd tau(n);
  for (int i = n - 1; i >= 0; --i) {
    tau(i) = s[i].dot(f[i]) + chain.joints[i].damping * qd(i);
    if (i > 0) f[i - 1] += up[i].ForceBack(f[i]);
  }
  return tau;
}

Eigen::MatrixXd MassMatrix(const SerialChain& chain, const Eigen::VectorXd& q) {
  RequireSizes(chain, {&q});
  const int n = chain.dof();
  std::vector<Transform> X(n);
  std::vector<RigidInertia> Ic(n);
  std::vector<Vector6d> s(n);
  for (int i = 0; i < n; ++i) {
    X[i] = LinkTransform(chain.joints[i], q(i));
    Ic[i] = SpatialInertia(chain.joints[i].link);
    s[i] = MotionSubspace(chain.joints[i]);
  }
  // Composite inertias, outermost first.
  for (int i = n - 1; i > 0; --i) Ic[i - 1] += Ic[i].InParent(X[i]);
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i) {
    Vector6d F = Ic[i].Times(s[i]);
    M(i, i) = s[i].dot(F);
    for (int j = i; j > 0; --j) {
      F = X[j].ForceBack(F);
      M(i, j - 1) = M(j - 1, i) = s[j - 1].dot(F);
    }
  }
  return M;
}

Eigen::VectorXd BiasTorques(const SerialChain& chain, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& qd) {
  return InverseDynamics(chain, q, qd, Eigen::VectorXd::Zero(chain.dof()));
}

Eigen::VectorXd GravityTorques(const SerialChain& chain, const Eigen::VectorXd& q) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(chain.dof());
  return InverseDynamics(chain, q, zero, zero);
}

Eigen::VectorXd ForwardDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& tau) {
  RequireSizes(chain, {&q, &qd, &tau});
  const Eigen::LLT<Eigen::MatrixXd> llt(MassMatrix(chain, q));
  if (llt.info() != Eigen::Success) {
    throw std::domain_error("serial chain: the mass matrix is not positive definite");
  }
  return llt.solve(tau - BiasTorques(chain, q, qd));
}

ChainPoses ForwardKinematics(const SerialChain& chain, const Eigen::VectorXd& q) {
  RequireSizes(chain, {&q});
  ChainPoses out;
  Transform base_to_link;  // identity
  for (int i = 0; i < chain.dof(); ++i) {
    base_to_link = base_to_link.Then(LinkTransform(chain.joints[i], q(i)));
    out.rotation.push_back(base_to_link.E.transpose());
    out.origin.push_back(base_to_link.r);
  }
  return out;
}

double KineticEnergy(const SerialChain& chain, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& qd) {
  return 0.5 * qd.dot(MassMatrix(chain, q) * qd);
}

double PotentialEnergy(const SerialChain& chain, const Eigen::VectorXd& q) {
  const ChainPoses poses = ForwardKinematics(chain, q);
  double u = 0.0;
  for (int i = 0; i < chain.dof(); ++i) {
    const Eigen::Vector3d c = poses.origin[i] + poses.rotation[i] * chain.joints[i].link.com;
    u -= chain.joints[i].link.mass * chain.gravity.dot(c);
  }
  return u;
}

}  // namespace armctl::model
