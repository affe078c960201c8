#include "armctl/model/urdf.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "armctl/model/chain_dynamics.hpp"
namespace armctl::model {

namespace {

// urdfdom reports through console_bridge; while one parse runs, its errors are kept (they
// become the refusal's reason, innermost first) instead of printed. console_bridge's handler is
// global, hence the lock.
class MessageCapture : public console_bridge::OutputHandler {
 public:
  MessageCapture() : previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~MessageCapture() override { console_bridge::restorePreviousOutputHandler(); }
  MessageCapture(const MessageCapture&) = delete;
  MessageCapture& operator=(const MessageCapture&) = delete;

  // This thread's messages are the parse's; another thread's (another urdfdom user in the
  // process) go where they went before.
  void log(const std::string& text, console_bridge::LogLevel level, const char* file,
           int line) override {
    if (std::this_thread::get_id() != parsing_) {
      if (previous_ != nullptr) previous_->log(text, level, file, line);
      return;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors += (errors.empty() ? "" : "; ") + text;
    }
  }
  std::string errors;

 private:
  console_bridge::OutputHandler* previous_;
  std::thread::id parsing_ = std::this_thread::get_id();
};
std::mutex parse_mutex;

// One line, of a bounded length: the file's names (and urdfdom's messages quoting them) may
// hold any byte.
[[noreturn]] void Refuse(std::string_view source, const std::string& what) {
  throw std::invalid_argument(OneLineMessage(fmt::format("{}: {}", source, what)));
}

// The deepest element nesting of XML text, by a scan of its tags (comments, processing
// instructions, CDATA and quoted attribute values skipped). urdfdom's XML parser recurses once
// per level without a bound: a deep file would overflow the stack before it could refuse it.
int NestingDepth(std::string_view xml) {
  int depth = 0, deepest = 0;
  size_t i = 0;
  const auto skip_past = [&](std::string_view end) {
    const size_t at = xml.find(end, i);
    i = at == std::string_view::npos ? xml.size() : at + end.size();
  };
  while ((i = xml.find('<', i)) != std::string_view::npos) {
    if (xml.substr(i, 4) == "<!--") {
      skip_past("-->");
    } else if (xml.substr(i, 9) == "<![CDATA[") {
      skip_past("]]>");
    } else if (xml.substr(i, 2) == "<?") {
      skip_past("?>");
    } else if (xml.substr(i, 2) == "<!") {
      skip_past(">");
    } else {
      const bool closing = xml.substr(i, 2) == "</";
      // To the tag's end, past quoted values.
      char quote = 0;
      size_t j = i + 1;
      for (; j < xml.size(); ++j) {
        const char c = xml[j];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      const bool empty = j < xml.size() && xml[j - 1] == '/';
      if (closing) {
        depth = std::max(0, depth - 1);
      } else if (!empty) {
        deepest = std::max(deepest, ++depth);
      }
      i = j;
    }
  }
  return deepest;
}

// A frame's pose in another: x_outer = R x_inner + p.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose Then(const Pose& inner) const { return {R * inner.R, R * inner.p + p}; }
};

bool Finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Pose FromUrdf(const urdf::Pose& pose, std::string_view source, const std::string& element) {
  const urdf::Rotation& r = pose.rotation;
  if (!Finite(pose.position) || !std::isfinite(r.w) || !std::isfinite(r.x) || !std::isfinite(r.y) ||
      !std::isfinite(r.z)) {
    Refuse(source, element + " <origin>: not a finite pose");
  }
  Pose out;
  out.R = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  out.p = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return out;
}

// A link's mass properties in its own frame, from its <inertial>.
LinkInertia FromInertial(const urdf::Inertial& in, std::string_view source,
                         const std::string& element) {
  if (!(std::isfinite(in.mass) && in.mass > 0.0)) {
    Refuse(source,
           fmt::format("{} <inertial><mass value>: must be > 0 (got {})", element, in.mass));
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (const std::string why = InertiaProblem(I); !why.empty()) {
    Refuse(source, fmt::format("{} <inertial><inertia>: not a physical inertia: {}", element, why));
  }
  const Pose origin = FromUrdf(in.origin, source, element + " <inertial>");
  return {in.mass, origin.p, origin.R * I * origin.R.transpose()};
}

// b's mass properties (in its own frame) seen from a frame in which b's frame has `pose`.
LinkInertia Moved(const LinkInertia& b, const Pose& pose) {
  return MovedInertia(b, pose.R, pose.p);
}

bool IsMoving(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }

// The links below which a non-fixed joint lies: each moving joint's parent and its ancestors,
// marked upwards until a marked link (every link once, however long the chain; the tree is
// checked first, so the walk up ends).
std::set<const urdf::Link*> LinksAboveMovingJoints(const urdf::ModelInterface& model) {
  std::set<const urdf::Link*> marked;
  for (const auto& [name, joint] : model.joints_) {
    if (!IsMoving(*joint)) continue;
    urdf::LinkConstSharedPtr link = model.getLink(joint->parent_link_name);
    while (link && marked.insert(link.get()).second) link = link->getParent();
  }
  return marked;
}

// The farthest frame fixed to a body: the deepest below it, of two as deep the farther away.
struct FarthestFrame {
  int depth = 0;  ///< fixed joints from the body; 0: none yet
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();

  void Offer(int at_depth, const Eigen::Vector3d& p) {
    if (at_depth > depth || (at_depth == depth && p.norm() > origin.norm())) {
      depth = at_depth;
      origin = p;
    }
  }
};

// The links of a subtree held by fixed joints only, with their poses in the subtree's frame:
// their mass properties join the body, their frames are offered as its farthest.
void AddFixedSubtree(const urdf::Link& top, const Pose& top_pose, std::string_view source,
                     std::optional<LinkInertia>& body, FarthestFrame& farthest) {
  struct Pending {
    const urdf::Link* link;
    Pose pose;
    int depth;
  };
  std::vector<Pending> pending{{&top, top_pose, 1}};
  while (!pending.empty()) {
    auto [l, pose, depth] = pending.back();
    pending.pop_back();
    farthest.Offer(depth, pose.p);
    if (l->inertial) {
      const LinkInertia part =
          Moved(FromInertial(*l->inertial, source, "link '" + l->name + "'"), pose);
      body = body ? CombinedInertia(*body, part) : part;
    }
    for (const auto& j : l->child_joints) {
      const Pose joint_pose = pose.Then(
          FromUrdf(j->parent_to_joint_origin_transform, source, "joint '" + j->name + "'"));
      for (const auto& c : l->child_links) {
        if (c->name == j->child_link_name) pending.push_back({c.get(), joint_pose, depth + 1});
      }
    }
  }
}

// urdfdom's links hold their children and joints by shared pointers, so a loop in a file (a
// link its own parent) is a reference cycle: released by clearing every link's references.
struct TreeRelease {
  urdf::ModelInterface& model;
  ~TreeRelease() {
    for (auto& [name, link] : model.links_) {
      link->child_links.clear();
      link->child_joints.clear();
      link->parent_joint.reset();
    }
  }
};

// Every link hangs once from the root: urdfdom accepts a link that is its own parent, or a
// loop away from the root, which would be a closed chain.
void RequireOneTree(const urdf::ModelInterface& model, std::string_view source) {
  std::set<std::string> reached;
  std::vector<const urdf::Link*> pending{model.getRoot().get()};
  while (!pending.empty()) {
    const urdf::Link* l = pending.back();
    pending.pop_back();
    if (!reached.insert(l->name).second) {
      Refuse(source, fmt::format("link '{}' is reached twice from the root: a closed chain "
                                 "(only serial chains are supported)",
                                 l->name));
    }
    for (const auto& c : l->child_links) pending.push_back(c.get());
  }
  for (const auto& [name, link] : model.links_) {
    if (reached.count(name) == 0) {
      Refuse(source, fmt::format("link '{}' does not hang from the root link '{}': a closed "
                                 "chain or a second tree (only serial chains are supported)",
                                 name, model.getRoot()->name));
    }
  }
}

const urdf::Link& ChildOf(const urdf::Link& parent, const urdf::Joint& j) {
  for (const auto& c : parent.child_links) {
    if (c->name == j.child_link_name) return *c;
  }
  throw std::logic_error("urdf: a joint's child link is not among its parent's children");
}

// The joint's type, axis, friction and limits (its placement and link are set by the walk).
ChainJoint MovingJoint(const urdf::Joint& j, std::string_view source) {
  const std::string element = "joint '" + j.name + "'";
  ChainJoint out;
  out.name = PrintableText(j.name, 200);
  out.link = PrintableText(j.child_link_name, 200);
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      out.type = JointType::kRevolute;
      break;
    case urdf::Joint::PRISMATIC:
      out.type = JointType::kPrismatic;
      break;
    case urdf::Joint::FLOATING:
      Refuse(source, element + " is floating: only arms on a fixed base are supported");
    case urdf::Joint::PLANAR:
      Refuse(source, element + " is planar (3 degrees of freedom in one joint): not supported");
    default:
      Refuse(source, element + " has an unknown type");
  }
  if (j.mimic) {
    Refuse(source, element +
                       " <mimic>: a joint driven by another is not actuated "
                       "(underactuated arms are not supported yet)");
  }
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (!Finite(j.axis) || !(axis.norm() > 0.0)) {
    Refuse(source, element + " <axis xyz>: an axis of zero length");
  }
  out.axis = axis.normalized();
  if (j.dynamics) {
    const double d = j.dynamics->damping, c = j.dynamics->friction;
    if (!(std::isfinite(d) && d >= 0.0)) {
      Refuse(source, fmt::format("{} <dynamics damping>: must be >= 0 (got {})", element, d));
    }
    if (!(std::isfinite(c) && c >= 0.0)) {
      Refuse(source, fmt::format("{} <dynamics friction>: must be >= 0 (got {})", element, c));
    }
    out.damping = d;
    out.friction = c;
  }
  if (j.limits) {
    const urdf::JointLimits& l = *j.limits;
    if (!(std::isfinite(l.effort) && l.effort >= 0.0)) {
      Refuse(source, fmt::format("{} <limit effort>: must be > 0 (got {})", element, l.effort));
    }
    if (l.effort == 0.0) {
      Refuse(source, element +
                         " <limit effort=\"0\">: the joint is not actuated "
                         "(underactuated arms are not supported yet)");
    }
    if (!(std::isfinite(l.velocity) && l.velocity > 0.0)) {
      Refuse(source, fmt::format("{} <limit velocity>: must be > 0 (got {})", element, l.velocity));
    }
    out.limits.effort = l.effort;
    out.limits.velocity = l.velocity;
    // lower = upper = 0 is URDF's default when neither is written: no travel limit.
    if (j.type != urdf::Joint::CONTINUOUS && !(l.lower == 0.0 && l.upper == 0.0)) {
      if (!(std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower < l.upper)) {
        Refuse(source, fmt::format("{} <limit lower upper>: need lower < upper (got {}, {})",
                                   element, l.lower, l.upper));
      }
      out.limits.lower = l.lower;
      out.limits.upper = l.upper;
    }
  }
  return out;
}

// From the root, follow the one moving branch: fixed joints compose into the next moving
// joint's placement and merge their links into the current body.
SerialChain Walk(const urdf::ModelInterface& model, std::string_view source) {
  const std::set<const urdf::Link*> moves = LinksAboveMovingJoints(model);
  const auto subtree_moves = [&](const urdf::Link& l) { return moves.count(&l) > 0; };
  SerialChain chain;
  chain.name = PrintableText(model.getName(), 200);
  const urdf::Link* link = model.getRoot().get();
  Pose offset;  // the current link's frame in the current body's frame
  std::optional<LinkInertia> body;
  FarthestFrame farthest;  // of the current body
  bool base = true;        // the current body is the fixed base
  const auto close_body = [&] {
    if (!base) chain.joints.back().inertia = *body;
  };
  while (link != nullptr) {
    // The branches below this link: fixed subtrees join the body, one may move.
    const urdf::Joint* next = nullptr;
    for (const auto& j : link->child_joints) {
      const urdf::Link& child = ChildOf(*link, *j);
      if (!IsMoving(*j) && !subtree_moves(child)) {
        if (!base) {
          const Pose pose = offset.Then(
              FromUrdf(j->parent_to_joint_origin_transform, source, "joint '" + j->name + "'"));
          AddFixedSubtree(child, pose, source, body, farthest);
        }
        continue;
      }
      if (next != nullptr) {
        Refuse(source, fmt::format("link '{}' branches into joints '{}' and '{}', both leading "
                                   "to moving joints: only serial chains are supported",
                                   link->name, next->name, j->name));
      }
      next = j.get();
    }
    if (next == nullptr) break;
    const urdf::Link& child = ChildOf(*link, *next);
    const Pose placement = offset.Then(
        FromUrdf(next->parent_to_joint_origin_transform, source, "joint '" + next->name + "'"));
    if (!IsMoving(*next)) {
      // A fixed joint on the way: its link is part of the current body.
      offset = placement;
      if (!base && child.inertial) {
        const LinkInertia part =
            Moved(FromInertial(*child.inertial, source, "link '" + child.name + "'"), offset);
        body = body ? CombinedInertia(*body, part) : part;
      }
      link = &child;
      continue;
    }
    close_body();
    ChainJoint joint = MovingJoint(*next, source);
    joint.rotation = placement.R;
    joint.origin = placement.p;
    if (!child.inertial) {
      Refuse(source, fmt::format("link '{}' (moved by joint '{}') has no <inertial>: every "
                                 "moving link needs its mass properties",
                                 child.name, next->name));
    }
    body = FromInertial(*child.inertial, source, "link '" + child.name + "'");
    farthest = {};
    chain.joints.push_back(joint);
    base = false;
    offset = Pose{};
    link = &child;
  }
  close_body();
  if (chain.joints.empty()) Refuse(source, "no moving joint: the robot has nothing to control");
  if (farthest.depth > 0) chain.tip = farthest.origin;
  return chain;
}

}  // namespace

SerialChain ParseUrdf(std::string_view xml, std::string_view source) {
  constexpr int kDeepest = 100;  // a URDF nests 4 levels
  if (const std::optional<size_t> at = FirstNonTextByte(xml)) {
    Refuse(source,
           fmt::format("the byte at offset {} is not UTF-8 text (or is a NUL): not a URDF", *at));
  }
  if (NestingDepth(xml) > kDeepest) {
    Refuse(source, fmt::format("elements nested more than {} deep: not a URDF", kDeepest));
  }
  urdf::ModelInterfaceSharedPtr model;
  {
    const std::lock_guard lock(parse_mutex);
    MessageCapture capture;
    model = urdf::parseURDF(std::string(xml));
    if (!model) {
      Refuse(source, "not a URDF armctl can read (urdfdom: " +
                         (capture.errors.empty() ? "no message" : capture.errors) + ")");
    }
  }
  const TreeRelease release{*model};
  if (!model->getRoot()) Refuse(source, "no root link");
  RequireOneTree(*model, source);
  SerialChain chain = Walk(*model, source);
  if (const std::string why = ChainProblem(chain); !why.empty()) Refuse(source, why);
  if (const std::string why = MassMatrixProblem(chain); !why.empty()) Refuse(source, why);
  return chain;
}

SerialChain LoadUrdf(const std::filesystem::path& file) {
  const std::string source = file.string();
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) Refuse(source, "cannot read: " + ec.message());
  if (size > kMaxArmFileBytes) Refuse(source, "larger than 64 MB: not a URDF armctl reads");
  std::ifstream in(file, std::ios::binary);
  if (!in) Refuse(source, "cannot open");
  // The size read, and one byte more to see the file did not grow past the limit meanwhile.
  std::string text(static_cast<size_t>(size) + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) Refuse(source, "cannot read");
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxArmFileBytes) Refuse(source, "larger than 64 MB: not a URDF armctl reads");
  return ParseUrdf(text, source);
}

}  // namespace armctl::model
