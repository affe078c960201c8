#pragma once

// Rigid-body dynamics of a serial chain with a fixed base and n revolute or prismatic joints
// (issue 37: any serial arm, planar or spatial), in spatial-vector algebra (Featherstone,
// "Rigid Body Dynamics Algorithms", 2008): the recursive Newton-Euler algorithm for inverse
// dynamics, the composite-rigid-body algorithm for M(q), and forward dynamics by a Cholesky
// factorisation of M (model/chain_dynamics.hpp has the fast, allocation-free form of the same
// algorithms, and their derivatives, which these functions call). The closed-form model of the
// thesis arm (model/arm_dynamics.hpp) is one instance: ThesisChain builds it, and the two agree
// to rounding.
//
// Conventions: a spatial motion vector is [angular; linear], a force [moment; force], both in
// the link's own frame. Joint i moves link i relative to link i-1 (link 0 is the fixed base).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armctl/model/arm_parameters.hpp"

namespace armctl::model {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class JointType { kRevolute, kPrismatic };

/// A link's mass properties, in its own frame.
struct LinkInertia {
  double mass = 0.0;                                  ///< kg, > 0
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< m, the centre of mass
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< kg m^2, about the centre of mass
};

/// a and b (both in one frame) as one body: masses added, the centre of mass their mean, the
/// inertia about it by parallel axes. A zero total mass gives zero properties.
LinkInertia CombinedInertia(const LinkInertia& a, const LinkInertia& b);

/// l seen from a frame in which l's own frame has rotation R and origin p.
LinkInertia MovedInertia(const LinkInertia& l, const Eigen::Matrix3d& R, const Eigen::Vector3d& p);

/// A joint's actuator and travel, where the description gives them (URDF <limit>): nullopt is
/// "not stated".
struct JointLimits {
  std::optional<double> effort;    ///< N m (N), > 0: the actuator's peak torque (force)
  std::optional<double> velocity;  ///< rad/s (m/s), > 0
  std::optional<double> lower;     ///< rad (m): the travel, lower < upper
  std::optional<double> upper;
};

/// Joint i with the link it moves.
struct ChainJoint {
  std::string name;
  std::string link;  ///< the name of the link it moves
  JointType type = JointType::kRevolute;
  /// The joint frame in the parent link's frame at q = 0: the rotation of its axes
  /// (parent <- joint) and its origin.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit, in the joint frame
  double damping = 0.0;                             ///< viscous, N m s/rad (N s/m)
  /// Coulomb, N m (N), >= 0: kept for the plants that model it; the algorithms here (and M, C,
  /// G) are those of the rigid chain with viscous damping only.
  double friction = 0.0;
  JointLimits limits;
  LinkInertia inertia;  ///< of the link it moves, in the joint frame
};

/// A serial chain on a fixed base.
struct SerialChain {
  std::string name;  ///< the robot's, e.g. from URDF <robot name>
  std::vector<ChainJoint> joints;
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};  ///< m/s^2, in the base frame
  /// The end of the arm, in the last link's (the last joint's) frame: the origin of the farthest
  /// frame fixed to that link (URDF: the deepest link below it held by fixed joints, such as a
  /// flange or a tool; the thesis arm: link 2's tip), or nullopt where the file gives none.
  std::optional<Eigen::Vector3d> tip;

  int dof() const { return static_cast<int>(joints.size()); }
};

/// The most joints a chain may have (M alone is n^2 numbers).
inline constexpr int kMaxChainJoints = 64;

/// The first reason `chain` is not an arm armctl models, naming the joint or link, or an empty
/// string: at most kMaxChainJoints joints; placements finite (origins within 1e3 m) with proper
/// rotations; axes finite and not zero; masses in [1e-6, 1e6] kg; centres of mass within 1e3 m;
/// inertias physical (InertiaProblem) with entries within 1e6 kg m^2 and principal moments of
/// at least 1e-12 kg m^2; damping and friction in
/// [0, 1e6]; limits positive (efforts up to 1e9, velocities up to 1e6) and lower < upper;
/// gravity finite, at most 1e3 m/s^2. The readers of URDF and MJCF refuse what this names.
std::string ChainProblem(const SerialChain& chain);

/// The reason `inertia` (kg m^2, about the centre of mass) is not a physical rigid body's,
/// or an empty string: symmetric, finite, positive definite, and its principal moments meet
/// the triangle inequality (each at most the sum of the other two, to rounding).
std::string InertiaProblem(const Eigen::Matrix3d& inertia);

/// `text` as printable UTF-8 of at most `longest` bytes: a control character (C0, DEL, C1) or a
/// byte that is not well-formed UTF-8 becomes '?', a longer text ends in "..." (after a whole
/// character). For the names a file gives and the messages that quote them.
std::string PrintableText(std::string_view text, size_t longest);

/// The offset of the first byte of `text` that is not well-formed UTF-8 text (RFC 3629), or
/// is a NUL; nullopt when there is none. A file's readers refuse such a text before a parser
/// sees it (TinyXML, under urdfdom, reads past the end of a truncated multi-byte character).
std::optional<size_t> FirstNonTextByte(std::string_view text);

/// PrintableText(message, 400): one line, for a refusal.
std::string OneLineMessage(std::string_view message);

/// The end of the arm in the last link's frame: `tip`, or the last link's centre of mass where
/// the file gives no frame beyond the last joint. Precondition: dof() >= 1.
Eigen::Vector3d TipPoint(const SerialChain& chain);

/// The chain carrying a point mass of `mass` kg at TipPoint (a payload): the last link's mass
/// properties become those of link and payload together (CombinedInertia). `mass` = 0 returns
/// `chain` unchanged. Preconditions: dof() >= 1, mass >= 0 and finite.
SerialChain WithPayload(const SerialChain& chain, double mass);

/// The thesis arm (model/arm_dynamics.hpp's conventions) as a chain: the plane of motion is the
/// base's (x, y) with gravity along -y, both joints about z, each link along its +y, so that
/// q = 0 is upright and a positive angle is counter-clockwise; its tip is link 2's end (l2 along
/// it), where model::WithPayload puts a payload.
SerialChain ThesisChain(const ArmParameters& p);

/// tau = M(q) qdd + C(q, qd) qd + D qd + G(q), by the recursive Newton-Euler algorithm, N m
/// (N for a prismatic joint). q, qd, qdd of size dof().
Eigen::VectorXd InverseDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);

/// M(q), dof x dof, symmetric positive definite, by the composite-rigid-body algorithm.
Eigen::MatrixXd MassMatrix(const SerialChain& chain, const Eigen::VectorXd& q);

/// C(q, qd), dof x dof: C qd is the velocity part of the bias torques and dM/dt - 2 C is
/// skew-symmetric (model/chain_dynamics.hpp).
Eigen::MatrixXd CoriolisMatrix(const SerialChain& chain, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& qd);

/// The bias torques C(q, qd) qd + D qd + G(q): InverseDynamics at qdd = 0.
Eigen::VectorXd BiasTorques(const SerialChain& chain, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& qd);

/// G(q): InverseDynamics at rest with no acceleration.
Eigen::VectorXd GravityTorques(const SerialChain& chain, const Eigen::VectorXd& q);

/// qdd = M(q)^-1 (tau - C qd - D qd - G), by a Cholesky factorisation of M.
Eigen::VectorXd ForwardDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& tau);

/// The pose of every link's frame in the base frame at q: rotations (base <- link) and origins.
struct ChainPoses {
  std::vector<Eigen::Matrix3d> rotation;
  std::vector<Eigen::Vector3d> origin;
};
ChainPoses ForwardKinematics(const SerialChain& chain, const Eigen::VectorXd& q);

/// Kinetic energy 0.5 qd' M qd and potential energy -sum m_i g . c_i (zero with every centre
/// of mass at the base's origin), J.
double KineticEnergy(const SerialChain& chain, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
double PotentialEnergy(const SerialChain& chain, const Eigen::VectorXd& q);

}  // namespace armctl::model
