#include "armctl/model/serial_chain.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/chain_dynamics.hpp"

namespace armctl::model {

std::string InertiaProblem(const Eigen::Matrix3d& inertia) {
  if (!inertia.allFinite()) return "an entry is not finite";
  if ((inertia - inertia.transpose()).norm() > 1e-12 * inertia.norm()) return "not symmetric";
  const Eigen::Vector3d moments =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  if (!(moments.minCoeff() > 0.0)) {
    return fmt::format("not positive definite (principal moments {}, {}, {})", moments(0),
                       moments(1), moments(2));
  }
  const double tolerance = 1e-9 * moments.sum();
  for (int i = 0; i < 3; ++i) {
    if (moments(i) > moments.sum() - moments(i) + tolerance) {
      return fmt::format("the principal moments {}, {}, {} violate the triangle inequality",
                         moments(0), moments(1), moments(2));
    }
  }
  return "";
}

namespace {

// The checks of ChainProblem, each returning its reason or "".
std::string PlacementProblem(const ChainJoint& j) {
  if (!j.rotation.allFinite() ||
      (j.rotation.transpose() * j.rotation - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      j.rotation.determinant() < 0.0) {
    return "its placement's rotation is not a proper rotation";
  }
  if (!j.origin.allFinite() || j.origin.cwiseAbs().maxCoeff() > 1e3) {
    return "its origin is not finite within 1e3 m";
  }
  if (!j.axis.allFinite() || !(j.axis.norm() > 0.0)) return "its axis has zero length";
  return "";
}

std::string LinkProblem(const LinkInertia& l) {
  if (!(std::isfinite(l.mass) && l.mass >= 1e-6 && l.mass <= 1e6)) {
    return fmt::format("mass must be in [1e-6, 1e6] kg (got {})", l.mass);
  }
  if (!l.com.allFinite() || l.com.cwiseAbs().maxCoeff() > 1e3) {
    return "its centre of mass is not finite within 1e3 m";
  }
  if (l.inertia.allFinite() && l.inertia.cwiseAbs().maxCoeff() > 1e6) {
    return "an inertia entry above 1e6 kg m^2";
  }
  if (const std::string why = InertiaProblem(l.inertia); !why.empty()) {
    return "not a physical inertia: " + why;
  }
  const double smallest =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.inertia).eigenvalues()(0);
  if (smallest < 1e-12) {
    return fmt::format("a principal moment of inertia below 1e-12 kg m^2 (got {})", smallest);
  }
  return "";
}

std::string LimitsProblem(const ChainJoint& j) {
  const auto in = [](double v, double low, double high) {
    return std::isfinite(v) && v >= low && v <= high;
  };
  if (!in(j.damping, 0.0, 1e6))
    return fmt::format("damping must be in [0, 1e6] (got {})", j.damping);
  if (!in(j.friction, 0.0, 1e6)) {
    return fmt::format("friction must be in [0, 1e6] (got {})", j.friction);
  }
  const JointLimits& l = j.limits;
  if (l.effort && !(in(*l.effort, 0.0, 1e9) && *l.effort > 0.0)) {
    return fmt::format("effort must be in (0, 1e9] (got {})", *l.effort);
  }
  if (l.velocity && !(in(*l.velocity, 0.0, 1e6) && *l.velocity > 0.0)) {
    return fmt::format("velocity must be in (0, 1e6] (got {})", *l.velocity);
  }
  if (l.lower.has_value() != l.upper.has_value()) return "a travel needs both lower and upper";
  if (l.lower && !(in(*l.lower, -1e6, 1e6) && in(*l.upper, -1e6, 1e6) && *l.lower < *l.upper)) {
    return fmt::format("travel needs finite lower < upper (got {}, {})", *l.lower, *l.upper);
  }
  return "";
}

}  // namespace

namespace {

// The length of the well-formed UTF-8 sequence at text[i] (RFC 3629: no overlong forms, no
// surrogates, at most U+10FFFF), or 0.
size_t Utf8Length(std::string_view text, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = byte(i);
  if (b < 0x80) return 1;
  size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // the second byte's range
  if (b >= 0xC2 && b <= 0xDF) {
    length = 2;
  } else if (b >= 0xE0 && b <= 0xEF) {
    length = 3;
    if (b == 0xE0) low = 0xA0;
    if (b == 0xED) high = 0x9F;
  } else if (b >= 0xF0 && b <= 0xF4) {
    length = 4;
    if (b == 0xF0) low = 0x90;
    if (b == 0xF4) high = 0x8F;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (size_t k = 2; k < length; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return length;
}

}  // namespace

std::string PrintableText(std::string_view text, size_t longest) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const size_t length = Utf8Length(text, i);
    if (out.size() + std::max<size_t>(length, 1) > longest) {
      out += "...";
      break;
    }
    const auto b = static_cast<unsigned char>(text[i]);
    const bool c0 = length == 1 && (b < 0x20 || b == 0x7F);
    const bool c1 = length == 2 && b == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0;
    if (length == 0 || c0 || c1) {
      out += '?';
      i += std::max<size_t>(length, 1);
    } else {
      out.append(text.substr(i, length));
      i += length;
    }
  }
  return out;
}

std::optional<size_t> FirstNonTextByte(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    const size_t length = Utf8Length(text, i);
    if (length == 0 || text[i] == '\0') return i;
    i += length;
  }
  return std::nullopt;
}

std::string OneLineMessage(std::string_view message) { return PrintableText(message, 400); }

std::string ChainProblem(const SerialChain& chain) {
  if (chain.dof() > kMaxChainJoints) {
    return fmt::format("{} moving joints: armctl models arms of at most {}", chain.dof(),
                       kMaxChainJoints);
  }
  if (!chain.gravity.allFinite() || chain.gravity.norm() > 1e3) {
    return "gravity is not finite within 1e3 m/s^2";
  }
  if (chain.tip && !(chain.tip->allFinite() && chain.tip->norm() <= 1e3)) {
    return "the tip is not finite within 1e3 m of the last joint";
  }
  for (const ChainJoint& j : chain.joints) {
    if (std::string why = PlacementProblem(j); !why.empty()) {
      return fmt::format("joint '{}': {}", j.name, why);
    }
    if (std::string why = LimitsProblem(j); !why.empty()) {
      return fmt::format("joint '{}': {}", j.name, why);
    }
    if (std::string why = LinkProblem(j.inertia); !why.empty()) {
      return fmt::format("link '{}' (moved by joint '{}'): {}", j.link, j.name, why);
    }
  }
  return "";
}

LinkInertia CombinedInertia(const LinkInertia& a, const LinkInertia& b) {
  LinkInertia out;
  out.mass = a.mass + b.mass;
  if (!(out.mass > 0.0)) return out;
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  const auto about_com = [&](const LinkInertia& l) {
    const Eigen::Vector3d d = l.com - out.com;
    return Eigen::Matrix3d(
        l.inertia + l.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  out.inertia = about_com(a) + about_com(b);
  return out;
}

LinkInertia MovedInertia(const LinkInertia& l, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  return {l.mass, R * l.com + p, R * l.inertia * R.transpose()};
}

Eigen::Vector3d TipPoint(const SerialChain& chain) {
  ARMCTL_DEMAND(!chain.joints.empty(), "a chain with a last link");
  return chain.tip.value_or(chain.joints.back().inertia.com);
}

SerialChain WithPayload(const SerialChain& chain, double mass) {
  ARMCTL_DEMAND(std::isfinite(mass) && mass >= 0.0, "a payload of a finite, non-negative mass");
  if (mass == 0.0) return chain;
  SerialChain out = chain;
  LinkInertia& last = out.joints.back().inertia;
  last = CombinedInertia(last, LinkInertia{mass, TipPoint(chain), Eigen::Matrix3d::Zero()});
  return out;
}

SerialChain ThesisChain(const ArmParameters& p) {
  SerialChain chain;
  chain.gravity = Eigen::Vector3d(0.0, -p.g, 0.0);
  const auto joint = [](const char* name, double at, double mass, double com, double inertia,
                        double damping) {
    ChainJoint j;
    j.name = name;
    j.origin = Eigen::Vector3d(0.0, at, 0.0);
    j.damping = damping;
    j.inertia.mass = mass;
    j.inertia.com = Eigen::Vector3d(0.0, com, 0.0);
    // A planar link: only its inertia about z moves the dynamics; the others make it physical.
    j.inertia.inertia = Eigen::Vector3d(inertia, inertia, inertia).asDiagonal();
    return j;
  };
  chain.joints.push_back(joint("joint1", 0.0, p.m1, p.lc1, p.I1, p.d1));
  chain.joints.push_back(joint("joint2", p.l1, p.m2, p.lc2, p.I2, p.d2));
  chain.tip = Eigen::Vector3d(0.0, p.l2, 0.0);
  return chain;
}

Eigen::VectorXd InverseDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
  Eigen::VectorXd tau;
  ChainDynamics(chain).InverseDynamics(q, qd, qdd, tau);
  return tau;
}

Eigen::MatrixXd MassMatrix(const SerialChain& chain, const Eigen::VectorXd& q) {
  Eigen::MatrixXd M;
  ChainDynamics(chain).MassMatrix(q, M);
  return M;
}

Eigen::MatrixXd CoriolisMatrix(const SerialChain& chain, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& qd) {
  Eigen::MatrixXd C;
  ChainDynamics(chain).CoriolisMatrix(q, qd, C);
  return C;
}

Eigen::VectorXd BiasTorques(const SerialChain& chain, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& qd) {
  return InverseDynamics(chain, q, qd, Eigen::VectorXd::Zero(q.size()));
}

Eigen::VectorXd GravityTorques(const SerialChain& chain, const Eigen::VectorXd& q) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  return InverseDynamics(chain, q, zero, zero);
}

Eigen::VectorXd ForwardDynamics(const SerialChain& chain, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& tau) {
  Eigen::VectorXd qdd;
  ChainDynamics(chain).ForwardDynamics(q, qd, tau, qdd);
  return qdd;
}

ChainPoses ForwardKinematics(const SerialChain& chain, const Eigen::VectorXd& q) {
  return ChainDynamics(chain).ForwardKinematics(q);
}

double KineticEnergy(const SerialChain& chain, const Eigen::VectorXd& q,
                     const Eigen::VectorXd& qd) {
  return 0.5 * qd.dot(MassMatrix(chain, q) * qd);
}

double PotentialEnergy(const SerialChain& chain, const Eigen::VectorXd& q) {
  const ChainPoses poses = ForwardKinematics(chain, q);
  double u = 0.0;
  for (int i = 0; i < chain.dof(); ++i) {
    const Eigen::Vector3d c = poses.origin[i] + poses.rotation[i] * chain.joints[i].inertia.com;
    u -= chain.joints[i].inertia.mass * chain.gravity.dot(c);
  }
  return u;
}

}  // namespace armctl::model
