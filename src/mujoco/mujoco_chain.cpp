#include "armctl/mujoco/mujoco_chain.hpp"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <vector>

#include "armctl/io/markup.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "mujoco/mujoco_api.hpp"

namespace armctl::mujoco {

using detail::Mujoco;

namespace {

// A frame's pose in another: x_outer = R x_inner + p.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Pose Then(const Pose& inner) const { return {R * inner.R, R * inner.p + p}; }
};

Eigen::Vector3d Vec3(const mjtNum* v) { return {v[0], v[1], v[2]}; }

// Row i of an mjModel array of `width` numbers per element.
template <typename T>
const T* Row(const T* array, std::ptrdiff_t width, int i) {
  return array + width * i;
}
Eigen::Matrix3d FromQuat(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

std::string BodyName(const mjModel* m, int b) {
  const char* name = m->names + m->name_bodyadr[b];
  return *name != '\0' ? fmt::format("body '{}'", name) : fmt::format("body {}", b);
}
std::string JointName(const mjModel* m, int j) {
  const char* name = m->names + m->name_jntadr[j];
  return *name != '\0' ? std::string(name) : fmt::format("joint{}", j);
}

// The body's mass properties in its own frame.
model::LinkInertia BodyInertia(const mjModel* m, int b) {
  const Eigen::Matrix3d R = FromQuat(Row(m->body_iquat, 4, b));
  return {m->body_mass[b], Vec3(Row(m->body_ipos, 3, b)),
          R * Vec3(Row(m->body_inertia, 3, b)).asDiagonal() * R.transpose()};
}

model::LinkInertia Moved(const model::LinkInertia& l, const Pose& pose) {
  return model::MovedInertia(l, pose.R, pose.p);
}

// The stages of reading the body tree into a chain.
class TreeReader {
 public:
  TreeReader(const mjModel* m, std::string source) : m_(m), source_(std::move(source)) {
    children_.resize(m->nbody);
    for (int b = 1; b < m->nbody; ++b) children_[m->body_parentid[b]].push_back(b);
    // A body's subtree has joints when it or a descendant has one: each jointed body marks
    // itself and its ancestors, up to a marked one (every body once).
    has_joints_.assign(m->nbody, false);
    for (int b = 1; b < m->nbody; ++b) {
      for (int c = b; c > 0 && m->body_jntnum[b] > 0 && !has_joints_[c]; c = m->body_parentid[c]) {
        has_joints_[c] = true;
      }
    }
    for (int a = 0; a < m->nu; ++a) {
      if (m->actuator_trntype[a] == mjTRN_JOINT)
        motor_of_.emplace_back(*Row(m->actuator_trnid, 2, a), a);
    }
  }

  model::SerialChain Read() {
    if (m_->neq > 0) {
      Refuse(
          "it has equality constraints (<equality>), which couple its joints: coupled or "
          "underactuated arms are not supported yet");
    }
    model::SerialChain chain;
    chain.name = model::PrintableText(source_, 200);
    chain.gravity = Vec3(m_->opt.gravity);
    int body = 0;
    Pose offset;  // the current body's frame in the current link's frame
    std::optional<model::LinkInertia> link;
    while (true) {
      // Among the children: jointless subtrees weld to this body; one may carry joints.
      int next = -1;
      for (int c : children_[body]) {
        if (!SubtreeHasJoints(c)) {
          if (link) AddWelded(c, offset.Then(BodyPose(c)), *link);
          continue;
        }
        if (next >= 0) {
          Refuse(
              fmt::format("{} branches into {} and {}, both with joints: only serial chains "
                          "are supported",
                          BodyName(m_, body), BodyName(m_, next), BodyName(m_, c)));
        }
        next = c;
      }
      if (next < 0) break;
      const Pose pose = offset.Then(BodyPose(next));
      if (m_->body_jntnum[next] == 0) {
        // A welded body on the way: part of the current link.
        offset = pose;
        if (link) *link = model::CombinedInertia(*link, Moved(BodyInertia(m_, next), pose));
        body = next;
        continue;
      }
      if (link) chain.joints.back().inertia = *link;
      const int j = m_->body_jntadr[next];
      model::ChainJoint joint = Joint(next, j);
      // The joint's frame: the body's, moved to the joint's anchor.
      const Eigen::Vector3d anchor = Vec3(Row(m_->jnt_pos, 3, j));
      joint.rotation = pose.R;
      joint.origin = pose.R * anchor + pose.p;
      chain.joints.push_back(joint);
      offset = Pose{Eigen::Matrix3d::Identity(), -anchor};
      link = Moved(BodyInertia(m_, next), offset);
      body = next;
    }
    if (link) chain.joints.back().inertia = *link;
    if (chain.joints.empty()) Refuse("no joint: the model has nothing to control");
    if (m_->nq != chain.dof() || m_->nv != chain.dof()) {
      Refuse("joints outside the chain: the model must be one serial arm");
    }
    if (const std::string why = model::ChainProblem(chain); !why.empty()) Refuse(why);
    if (const std::string why = model::MassMatrixProblem(chain); !why.empty()) Refuse(why);
    return chain;
  }

 private:
  [[noreturn]] void Refuse(const std::string& why) const {
    throw std::invalid_argument(model::OneLineMessage(fmt::format("{}: {}", source_, why)));
  }

  Pose BodyPose(int b) const {
    return {FromQuat(Row(m_->body_quat, 4, b)), Vec3(Row(m_->body_pos, 3, b))};
  }

  bool SubtreeHasJoints(int b) const { return has_joints_[b]; }

  // A jointless subtree's mass, added to `link` (its top's pose in the link's frame given).
  void AddWelded(int top, const Pose& top_pose, model::LinkInertia& link) const {
    std::vector<std::pair<int, Pose>> pending{{top, top_pose}};
    while (!pending.empty()) {
      const auto [b, pose] = pending.back();
      pending.pop_back();
      link = model::CombinedInertia(link, Moved(BodyInertia(m_, b), pose));
      for (int c : children_[b]) pending.emplace_back(c, pose.Then(BodyPose(c)));
    }
  }

  // Body b's joint j: its type, axis, friction and limits.
  model::ChainJoint Joint(int b, int j) const {
    const std::string name = JointName(m_, j);
    if (m_->body_jntnum[b] > 1) {
      Refuse(fmt::format("{} has {} joints: one joint per body is supported", BodyName(m_, b),
                         m_->body_jntnum[b]));
    }
    model::ChainJoint out;
    out.name = model::PrintableText(name, 200);
    out.link = model::PrintableText(m_->names + m_->name_bodyadr[b], 200);
    switch (m_->jnt_type[j]) {
      case mjJNT_HINGE:
        out.type = model::JointType::kRevolute;
        break;
      case mjJNT_SLIDE:
        out.type = model::JointType::kPrismatic;
        break;
      default:
        Refuse(
            fmt::format("joint '{}' is a ball or free joint: only hinge and slide joints on a "
                        "fixed base are supported",
                        name));
    }
    const int dof = m_->jnt_dofadr[j];
    if (m_->qpos0[m_->jnt_qposadr[j]] != 0.0) {
      Refuse(fmt::format("joint '{}' has ref {}: only a zero reference is supported", name,
                         m_->qpos0[m_->jnt_qposadr[j]]));
    }
    if (m_->dof_armature[dof] != 0.0) {
      Refuse(fmt::format("joint '{}' has armature {}: rotor inertia is not modelled yet", name,
                         m_->dof_armature[dof]));
    }
    if (m_->jnt_stiffness[j] != 0.0) {
      Refuse(fmt::format("joint '{}' has stiffness {}: joint springs are not modelled", name,
                         m_->jnt_stiffness[j]));
    }
    out.axis = Vec3(Row(m_->jnt_axis, 3, j));
    out.damping = m_->dof_damping[dof];
    out.friction = m_->dof_frictionloss[dof];
    if (m_->jnt_limited[j]) {
      out.limits.lower = Row(m_->jnt_range, 2, j)[0];
      out.limits.upper = Row(m_->jnt_range, 2, j)[1];
    }
    out.limits.effort = Effort(j, name);
    return out;
  }

  // The motor's peak torque: its force range times its gear (the force is the actuator's, the
  // torque gear times it), else, for a motor (a fixed gain, no bias), its control range times
  // gain and gear; nullopt for another actuator or an unlimited motor.
  std::optional<double> Effort(int j, const std::string& name) const {
    if (m_->nu == 0) return std::nullopt;  // a model without motors: torques applied directly
    // Two motors on a joint add their torques; armctl's one torque per joint cannot say that.
    if (std::count_if(motor_of_.begin(), motor_of_.end(),
                      [j](const auto& entry) { return entry.first == j; }) > 1) {
      Refuse(fmt::format("joint '{}' has more than one motor: give each joint one", name));
    }
    for (const auto& [joint, a] : motor_of_) {
      if (joint != j) continue;
      const double gear = std::abs(*Row(m_->actuator_gear, 6, a));
      // armctl's motors are symmetric, |u| <= effort: a range that is not is refused.
      const auto peak = [&](const mjtNum* range, const char* what) {
        if (std::abs(range[0] + range[1]) >
            1e-12 * std::max(std::abs(range[0]), std::abs(range[1]))) {
          Refuse(
              fmt::format("the motor of joint '{}' has the {} [{}, {}]: only symmetric ranges "
                          "(|u| <= effort) are supported",
                          name, what, range[0], range[1]));
        }
        return std::abs(range[1]);
      };
      const bool motor = m_->actuator_gaintype[a] == mjGAIN_FIXED &&
                         m_->actuator_biastype[a] == mjBIAS_NONE &&
                         m_->actuator_dyntype[a] == mjDYN_NONE;
      if (!motor) {
        Refuse(
            fmt::format("the actuator of joint '{}' is not a torque motor (a servo, a bias or "
                        "actuator dynamics): armctl applies the joints' torques directly",
                        name));
      }
      std::optional<double> effort;
      if (m_->actuator_forcelimited[a]) {
        effort = gear * peak(Row(m_->actuator_forcerange, 2, a), "forcerange");
      }
      if (m_->actuator_ctrllimited[a]) {
        const double by_control = gear * std::abs(*Row(m_->actuator_gainprm, mjNGAIN, a)) *
                                  peak(Row(m_->actuator_ctrlrange, 2, a), "ctrlrange");
        effort = effort ? std::min(*effort, by_control) : by_control;
      }
      return effort;
    }
    Refuse(fmt::format("joint '{}' has no motor: underactuated arms are not supported yet", name));
  }

  const mjModel* m_;
  std::string source_;
  std::vector<std::vector<int>> children_;
  std::vector<bool> has_joints_;
  std::vector<std::pair<int, int>> motor_of_;  // (joint, actuator)
};

std::string OneLine(std::string s) {
  for (char& c : s) c = c == '\n' ? ';' : c;
  while (!s.empty() && (s.back() == ';' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

MujocoChain::MujocoChain(const std::filesystem::path& file) {
  const std::string source = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw std::invalid_argument(
        model::OneLineMessage(fmt::format("{}: not a readable file", source)));
  }
  // MuJoCo reads the whole file: the same bound as a URDF's.
  if (std::filesystem::file_size(file, ec) > model::kMaxArmFileBytes || ec) {
    throw std::invalid_argument(model::OneLineMessage(
        fmt::format("{}: {}", source, ec ? "cannot read: " + ec.message() : "larger than 64 MB")));
  }
  char error[1000] = {0};
  void* m = Mujoco().mj_loadXML(source.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) {
    throw std::invalid_argument(
        fmt::format("{}: MuJoCo cannot load it: {}", source, OneLine(error)));
  }
  Adopt(m, file.filename().string());
}

MujocoChain::MujocoChain(const std::string& mjcf, const std::string& name) {
  auto vfs = std::make_unique<mjVFS>();  // large: not on the stack
  Mujoco().mj_defaultVFS(vfs.get());
  const char* file = "armctl_chain.xml";
  if (Mujoco().mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(mjcf.size())) != 0) {
    throw std::runtime_error("MuJoCo: cannot create the in-memory model file");
  }
  std::memcpy(vfs->filedata[Mujoco().mj_findFileVFS(vfs.get(), file)], mjcf.data(), mjcf.size());
  char error[1000] = {0};
  void* m = Mujoco().mj_loadXML(file, vfs.get(), error, sizeof(error));
  Mujoco().mj_deleteVFS(vfs.get());
  if (m == nullptr) {
    throw std::invalid_argument(fmt::format("{}: MuJoCo cannot load it: {}", name, OneLine(error)));
  }
  Adopt(m, name);
}

void MujocoChain::Adopt(void* model, const std::string& name) {
  auto* m = static_cast<mjModel*>(model);
  model_ = m;
  try {
    chain_ = TreeReader(m, name).Read();
    data_ = Mujoco().mj_makeData(m);
    if (data_ == nullptr) throw std::runtime_error("MuJoCo: cannot allocate mjData");
  } catch (...) {
    Mujoco().mj_deleteModel(m);
    model_ = nullptr;
    throw;
  }
}

MujocoChain::~MujocoChain() {
  Mujoco().mj_deleteData(static_cast<mjData*>(data_));
  Mujoco().mj_deleteModel(static_cast<mjModel*>(model_));
}

void MujocoChain::RequireSize(const Eigen::VectorXd& x) const {
  if (x.size() != dof()) {
    throw std::invalid_argument("MuJoCo chain: a joint vector is not of the chain's size");
  }
}

void MujocoChain::SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const int n = dof();
  RequireSize(q);
  RequireSize(qd);
  auto* d = static_cast<mjData*>(data_);
  std::copy(q.data(), q.data() + n, d->qpos);
  std::copy(qd.data(), qd.data() + n, d->qvel);
}

void MujocoChain::InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& qdd, Eigen::VectorXd& tau) {
  const auto* m = static_cast<const mjModel*>(model_);
  auto* d = static_cast<mjData*>(data_);
  RequireSize(qdd);
  SetState(q, qd);
  // The stages mj_rne needs: positions, centres of mass, velocities.
  Mujoco().mj_kinematics(m, d);
  Mujoco().mj_comPos(m, d);
  Mujoco().mj_comVel(m, d);
  std::copy(qdd.data(), qdd.data() + dof(), d->qacc);
  if (tau.size() != dof()) tau.resize(dof());
  Mujoco().mj_rne(m, d, 1, tau.data());
}

void MujocoChain::MassMatrix(const Eigen::VectorXd& q, Eigen::MatrixXd& M) {
  const auto* m = static_cast<const mjModel*>(model_);
  auto* d = static_cast<mjData*>(data_);
  RequireSize(q);
  std::copy(q.data(), q.data() + dof(), d->qpos);
  // The stages mj_fullM needs: positions, centres of mass, the composite inertias.
  Mujoco().mj_kinematics(m, d);
  Mujoco().mj_comPos(m, d);
  Mujoco().mj_crb(m, d);
  // M is symmetric: MuJoCo's row-major dense matrix is its column-major one.
  if (M.rows() != dof() || M.cols() != dof()) M.resize(dof(), dof());
  Mujoco().mj_fullM(m, M.data(), d->qM);
}

void MujocoChain::ForwardDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                  const Eigen::VectorXd& tau, Eigen::VectorXd& qdd) {
  const auto* m = static_cast<const mjModel*>(model_);
  auto* d = static_cast<mjData*>(data_);
  RequireSize(tau);
  SetState(q, qd);
  std::copy(tau.data(), tau.data() + dof(), d->qfrc_applied);
  Mujoco().mj_forward(m, d);
  qdd = Eigen::Map<const Eigen::VectorXd>(d->qacc, dof());
}

std::string ChainMjcf(const model::SerialChain& chain, double timestep, bool travel_limits) {
  const auto vec = [](const Eigen::Vector3d& v) {
    return fmt::format("{:.17g} {:.17g} {:.17g}", v(0), v(1), v(2));
  };
  const auto quat = [](const Eigen::Matrix3d& R) {
    const Eigen::Quaterniond q(R);
    return fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}", q.w(), q.x(), q.y(), q.z());
  };
  std::string bodies, closing, motors;
  for (const model::ChainJoint& j : chain.joints) {
    // The inertia by its principal axes, a right-handed frame.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(j.inertia.inertia);
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
    std::string range = R"(limited="false")";
    if (travel_limits && j.limits.lower && j.limits.upper) {
      range = fmt::format(R"(limited="true" range="{:.17g} {:.17g}")", *j.limits.lower,
                          *j.limits.upper);
    }
    bodies += fmt::format(
        R"(<body name="{link}" pos="{pos}" quat="{quat}">
<joint name="{name}" type="{type}" axis="{axis}" damping="{damping:.17g}" frictionloss="{friction:.17g}" {range}/>
<inertial pos="{com}" quat="{iquat}" mass="{mass:.17g}" diaginertia="{moments}"/>
)",
        fmt::arg("link", io::MarkupEscape(j.link.empty() ? j.name + "_link" : j.link)),
        fmt::arg("pos", vec(j.origin)), fmt::arg("quat", quat(j.rotation)),
        fmt::arg("name", io::MarkupEscape(j.name)),
        fmt::arg("type", j.type == model::JointType::kRevolute ? "hinge" : "slide"),
        fmt::arg("axis", vec(j.axis.normalized())), fmt::arg("damping", j.damping),
        fmt::arg("friction", j.friction), fmt::arg("range", range),
        fmt::arg("com", vec(j.inertia.com)), fmt::arg("iquat", quat(axes)),
        fmt::arg("mass", j.inertia.mass), fmt::arg("moments", vec(eig.eigenvalues())));
    closing += "</body>\n";
    motors += fmt::format(R"(<motor joint="{}" gear="1" ctrllimited="false"/>
)",
                          io::MarkupEscape(j.name));
  }
  return fmt::format(R"(<mujoco model="armctl chain">
<compiler angle="radian" inertiafromgeom="false"/>
<option timestep="{dt:.17g}" integrator="RK4" gravity="{g}"><flag contact="disable"/></option>
<worldbody>
{bodies}{closing}</worldbody>
<actuator>
{motors}</actuator>
</mujoco>
)",
                     fmt::arg("dt", timestep), fmt::arg("g", vec(chain.gravity)),
                     fmt::arg("bodies", bodies), fmt::arg("closing", closing),
                     fmt::arg("motors", motors));
}

namespace {

// mj_step with MuJoCo's error handler jumping back here (no C++ object lives between the setjmp
// and the call): false, with the message in detail::t_message, on an engine error.
bool GuardedStep(const mjModel* m, mjData* d) {
  std::jmp_buf guard;
  if (setjmp(guard) != 0) {
    detail::t_guard = nullptr;
    return false;
  }
  detail::t_guard = &guard;
  Mujoco().mj_step(m, d);
  detail::t_guard = nullptr;
  return true;
}

// The whole number of time steps `period` is, or 0 when it is not one (to 1e-9).
long StepsIn(double period, double timestep) {
  const double steps = period / timestep;
  const double whole = std::round(steps);
  return whole >= 1.0 && std::abs(steps - whole) <= 1e-9 * whole ? static_cast<long>(whole) : 0;
}

}  // namespace

sim::ChainSimulationResult MujocoChain::Simulate(const sim::ChainLaw& law,
                                                 const Eigen::VectorXd& x0,
                                                 const sim::ChainSimulationOptions& o,
                                                 const sim::ChainObserver* observer) {
  sim::LawController controller(law);
  return Simulate(controller, x0, o, observer);
}

sim::ChainSimulationResult MujocoChain::Simulate(sim::ChainController& controller,
                                                 const Eigen::VectorXd& x0,
                                                 const sim::ChainSimulationOptions& o,
                                                 const sim::ChainObserver* observer) {
  const auto* m = static_cast<const mjModel*>(model_);
  auto* d = static_cast<mjData*>(data_);
  const Eigen::Index n = dof();
  if (x0.size() != 2 * n) {
    throw std::invalid_argument(
        fmt::format("x0: needs {} entries (q then dq), got {}", 2 * n, x0.size()));
  }
  if (std::string why; !o.Validate(static_cast<int>(n), &why)) throw std::invalid_argument(why);
  const double dt = m->opt.timestep;
  if (!o.sample_time) throw std::invalid_argument("sample_time: MuJoCo runs a digital controller");
  const long per_sample = StepsIn(*o.sample_time, dt), per_output = StepsIn(o.output_dt, dt);
  if (per_sample == 0 || per_output == 0) {
    throw std::invalid_argument(fmt::format(
        "sample_time, output_dt: must be whole numbers of MuJoCo's time step {:g} s", dt));
  }
  const double delay_steps = o.delay / dt;
  if (std::abs(delay_steps - std::round(delay_steps)) > 1e-9 * std::max(1.0, delay_steps)) {
    throw std::invalid_argument(
        fmt::format("delay: must be a whole number of MuJoCo's time step {:g} s", dt));
  }
  const long delay = std::lround(delay_steps);  // in physics steps
  const long steps = std::lround(o.t_end / dt);
  const long samples = steps / per_output + 1;
  std::optional<sim::HeldObserverStep> held_observer;
  if (observer != nullptr) {
    if (observer->model == nullptr || observer->model->u0.size() != n) {
      throw std::invalid_argument(fmt::format("observer: not of the chain's {} joints", n));
    }
    held_observer.emplace(*observer, dt);
  }
  sim::ChainSimulationResult out;
  out.t.resize(samples);
  out.x.resize(samples, 2 * n);
  out.u.resize(samples, n);
  if (observer != nullptr) out.xhat.resize(samples, 2 * n);
  const Eigen::Index states = controller.state_size();
  Eigen::VectorXd w = controller.InitialState(), wdot(states);
  if (w.size() != states) {
    throw std::invalid_argument(
        fmt::format("controller: its initial state has {} entries, not its {}", w.size(), states));
  }
  if (states > 0) out.w.resize(samples, states);
  Eigen::Index recorded = 0;
  const auto finish = [&](sim::SimulationStatus status, const std::string& message) {
    out.rhs_evaluations = 4 * out.steps;  // RK4's stages (ChainMjcf's integrator)
    return out.Finish(status, model::OneLineMessage(message), recorded);
  };
  // From x0 at rest in MuJoCo's sense (no controls), then per step: sample, record, step.
  Mujoco().mj_resetData(m, d);
  std::copy(x0.data(), x0.data() + n, d->qpos);
  std::copy(x0.data() + n, x0.data() + 2 * n, d->qvel);
  // With an observer the law acts on its estimate, which follows the held torque and reading
  // over each physics step. The sensors read at each sample; a delayed torque arrives `delay`
  // steps after its sample (zero before the first).
  sim::StateSensor sensor(o.sensor, *o.sample_time, n);
  Eigen::VectorXd x(2 * n), u = Eigen::VectorXd::Zero(n), reading(n), measured(2 * n), command(n),
                            pending(n);
  long arrival = -1;  // the step the pending torque applies at; -1: none pending
  Eigen::VectorXd xhat = observer != nullptr ? observer->xhat0 : Eigen::VectorXd();
  for (long k = 0; k <= steps; ++k) {
    x << Eigen::Map<const Eigen::VectorXd>(d->qpos, n),
        Eigen::Map<const Eigen::VectorXd>(d->qvel, n);
    if (!x.allFinite() || x.cwiseAbs().maxCoeff() > o.state_bound) {
      return finish(sim::SimulationStatus::kDiverged,
                    fmt::format("diverged at t = {:.6g} s: the state left |x| <= {:g}", k * dt,
                                o.state_bound));
    }
    if (arrival == k) {
      u = pending;
      arrival = -1;
    }
    if (k % per_sample == 0) {
      sensor.Measure(x, measured);
      reading = measured.head(n);
      const Eigen::VectorXd& seen = observer != nullptr ? xhat : measured;
      if (states > 0 && k > 0) {
        // w_k = w_{k-1} + T w'(t_{k-1}), as sim::SimulateChain's digital controller.
        w += *o.sample_time * wdot;
        if (!w.allFinite()) {
          return finish(sim::SimulationStatus::kDiverged,
                        fmt::format("diverged at t = {:.6g} s: the controller's own state is no "
                                    "longer finite",
                                    k * dt));
        }
      }
      controller.Torque(k * dt, seen, w, command);
      if (command.size() != n) {
        throw std::invalid_argument(
            fmt::format("law: wrote {} torques, the chain has {} joints", command.size(), n));
      }
      if (states > 0) {
        controller.Rate(k * dt, seen, w, wdot);
        if (wdot.size() != states) {
          throw std::invalid_argument(fmt::format(
              "controller: wrote {} state rates, its state has {}", wdot.size(), states));
        }
      }
      if (o.torque_limit) command = command.cwiseMax(-*o.torque_limit).cwiseMin(*o.torque_limit);
      long after = delay;
      if (o.delay_is_solve_time) {
        // The measured solve time, at most one period, on the nearest physics step.
        const double solve = controller.last_solve_seconds().value_or(0.0);
        if (solve > *o.sample_time) ++out.late_samples;
        after = std::lround(std::clamp(solve, 0.0, *o.sample_time) / dt);
      }
      if (after > 0) {
        pending = command;
        arrival = k + after;
      } else {
        u = command;
      }
    }
    std::copy(u.data(), u.data() + n, d->qfrc_applied);
    if (k % per_output == 0 && recorded < samples) {
      out.t(recorded) = k * dt;
      out.x.row(recorded) = x.transpose();
      out.u.row(recorded) = u.transpose();
      if (observer != nullptr) out.xhat.row(recorded) = xhat.transpose();
      if (states > 0) out.w.row(recorded) = w.transpose();
      ++recorded;
    }
    if (k == steps) break;
    detail::t_message[0] = '\0';
    if (!GuardedStep(m, d)) {
      return finish(sim::SimulationStatus::kFailed,
                    fmt::format("MuJoCo error: {}", detail::t_message));
    }
    for (int w : {mjWARN_BADQACC, mjWARN_BADQVEL, mjWARN_BADQPOS}) {
      if (d->warning[w].number > 0) {
        return finish(sim::SimulationStatus::kFailed,
                      fmt::format("MuJoCo warning: {}", detail::t_message));
      }
    }
    if (held_observer) held_observer->Advance(u, reading, xhat);
    ++out.steps;
  }
  return finish(sim::SimulationStatus::kOk, "");
}

model::SerialChain LoadMjcf(const std::filesystem::path& file) { return MujocoChain(file).chain(); }

model::SerialChain LoadArmFile(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".urdf") return model::LoadUrdf(file);
  if (ext == ".xml" || ext == ".mjcf") return LoadMjcf(file);
  throw std::invalid_argument(
      fmt::format("{}: neither a URDF (.urdf) nor an MJCF (.xml, .mjcf) file", file.string()));
}

}  // namespace armctl::mujoco
