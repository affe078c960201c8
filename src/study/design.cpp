#include "armctl/study/design.hpp"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <type_traits>

#include "armctl/cluster/cluster.hpp"
#include "armctl/demand.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/overloaded.hpp"
#include "messages.hpp"
#include "strategies/study.hpp"

namespace armctl::study {

namespace {

// Each kind's capabilities: one overload per result type (strategies/kinds.hpp), so a result
// alternative without its kind's functions does not compile.
kinds::ControllerCapabilities Capabilities(const ControllerDesign& d) {
  return std::visit([&](const auto& r) { return kinds::CapabilitiesOf(d, r); }, d.result);
}

kinds::ObserverCapabilities Capabilities(const ObserverDesign& d) {
  return std::visit([&](const auto& r) { return kinds::CapabilitiesOf(d, r); }, d.result);
}

}  // namespace

bool Succeeded(const DesignStatus& status) {
  return std::visit(
      Overloaded{
          [](lmi::LmiStatus s) { return s == lmi::LmiStatus::kFeasible; },
          [](control::LqrStatus s) { return s == control::LqrStatus::kSuccess; },
          [](control::PlacementStatus s) { return s == control::PlacementStatus::kSuccess; },
          [](control::PdGravityStatus s) { return s == control::PdGravityStatus::kSuccess; },
          [](control::TrackingLawStatus s) { return s == control::TrackingLawStatus::kSuccess; },
          [](control::MpcStatus s) { return s == control::MpcStatus::kSuccess; }},
      status);
}

const char* ToString(const DesignStatus& status) {
  return std::visit([](auto s) { return ToString(s); }, status);
}

DesignStatus ControllerDesign::status() const { return Capabilities(*this).status; }

const std::string& ControllerDesign::message() const { return *Capabilities(*this).message; }

const char* ControllerDesign::type() const { return Capabilities(*this).type; }

ControlLaw ControllerDesign::law() const {
  ARMCTL_DEMAND(ok(), fmt::format("controller '{}': the law of a failed design", name));
  return Capabilities(*this).law;
}

const Eigen::MatrixXd* ControllerDesign::K() const { return Capabilities(*this).K; }

const Eigen::VectorXcd* ControllerDesign::closed_loop_poles() const {
  return Capabilities(*this).poles;
}

Eigen::VectorXd ControllerDesign::operating_point() const {
  return Capabilities(*this).operating_point;
}

std::optional<model::Vector4d> ControllerDesign::validity_box() const {
  return Capabilities(*this).validity_box;
}

const Eigen::MatrixXd* ControllerDesign::riccati_P() const { return Capabilities(*this).riccati_P; }

bool ControllerDesign::has_own_state() const { return Capabilities(*this).own_state; }

DesignStatus ObserverDesign::status() const { return Capabilities(*this).status; }

const std::string& ObserverDesign::message() const { return *Capabilities(*this).message; }

const char* ObserverDesign::type() const { return Capabilities(*this).type; }

ObserverLaw ObserverDesign::law() const {
  ARMCTL_DEMAND(ok(), fmt::format("observer '{}': the law of a failed design", name));
  return Capabilities(*this).law;
}

ControllerDesign DesignController(const model::ArmParameters& plant,
                                  const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty) {
  ControllerDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  d.sample_time = spec.sample_time;
  const kinds::DesignInput in{plant, uncertainty};
  return std::visit([&](const auto& k) { return kinds::Design(std::move(d), in, k); }, spec.kind);
}

ObserverDesign DesignObserver(const model::ArmParameters& plant,
                              const scenario::ObserverSpec& spec) {
  ObserverDesign d;
  d.name = spec.name;
  d.linearization = linear::LinearizeAtConfiguration(plant, spec.at);
  d.sample_time = spec.sample_time;
  d.form = spec.form;
  const kinds::DesignInput in{plant, nullptr};
  return std::visit([&](const auto& k) { return kinds::Design(std::move(d), in, k); }, spec.kind);
}

namespace {

// The kinds designed on any arm use their linearisation only; the 2-link [plant] they are
// handed on a robot is none of its business.
const kinds::DesignInput& AnyArmInput() {
  static const model::ArmParameters unused;
  static const kinds::DesignInput input{unused, nullptr};
  return input;
}

// A configuration the motors cannot hold: G(at) beyond a joint's effort (the design is made, the
// loop saturates there).
void WarnBeyondEfforts(const model::SerialChain& chain, const linear::ArmLinearization& lin,
                       std::vector<std::string>* warnings) {
  for (size_t i = 0; i < chain.joints.size(); ++i) {
    const std::optional<double> effort = chain.joints[i].limits.effort;
    const double hold = lin.u0(static_cast<Eigen::Index>(i));
    if (effort && std::abs(hold) > *effort) {
      warnings->push_back(
          fmt::format("joint {} needs {:.4g} N m to hold the design's configuration, beyond its "
                      "effort {:.4g} N m: the motors "
                      "cannot hold it",
                      i + 1, hold, *effort));
    }
  }
}

}  // namespace

namespace {

// A design of either role on a robot's linearisation about spec.at, by its kind.
template <typename Design, typename Spec>
Design DesignOnRobot(model::ChainDynamics& robot, const Spec& spec, const char* role,
                     const scenario::UncertaintySpec* uncertainty) {
  ARMCTL_DEMAND(spec.designed_on_any_arm(), fmt::format("{} '{}': a {} is not designed on a robot",
                                                        role, spec.name, spec.type()));
  Design d;
  d.name = spec.name;
  d.linearization = linear::AsArmLinearization(linear::LinearizeChain(robot, spec.at));
  d.sample_time = spec.sample_time;
  if constexpr (std::is_same_v<Design, ObserverDesign>) {
    d.form = spec.form;
  } else {
    d.chain = robot.chain();
  }
  kinds::DesignInput in = AnyArmInput();
  in.robot = &robot.chain();
  in.uncertainty = uncertainty;
  return std::visit([&](const auto& k) { return kinds::Design(std::move(d), in, k); }, spec.kind);
}

}  // namespace

ControllerDesign DesignController(model::ChainDynamics& robot, const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty) {
  ControllerDesign out = DesignOnRobot<ControllerDesign>(robot, spec, "controller", uncertainty);
  WarnBeyondEfforts(robot.chain(), out.linearization, &out.warnings);
  return out;
}

ObserverDesign DesignObserver(model::ChainDynamics& robot, const scenario::ObserverSpec& spec) {
  return DesignOnRobot<ObserverDesign>(robot, spec, "observer", nullptr);
}

ControllerDesign DesignController(const scenario::Scenario& scenario,
                                  const scenario::ControllerSpec& spec) {
  if (scenario.robot) {
    model::ChainDynamics robot(scenario.robot->chain);
    return DesignController(robot, spec, scenario.uncertainty ? &*scenario.uncertainty : nullptr);
  }
  return DesignController(scenario.plant, spec,
                          scenario.uncertainty ? &*scenario.uncertainty : nullptr);
}

ObserverDesign DesignObserver(const scenario::Scenario& scenario,
                              const scenario::ObserverSpec& spec) {
  if (scenario.robot) {
    model::ChainDynamics robot(scenario.robot->chain);
    return DesignObserver(robot, spec);
  }
  return DesignObserver(scenario.plant, spec);
}

namespace {

// The facts of every design, after its kind's: its period and plane, and whether it is stable.
template <typename Design>
BriefReport WithCommonFacts(BriefReport b, const Design& d, const char* role) {
  b.role = role;
  b.name = d.name;
  b.type = d.type();
  b.warnings = d.warnings;
  if (d.sample_time) b.summary += fmt::format(", discrete at T = {:g} s", *d.sample_time);
  b.Add("stable", "", d.stable);
  b.Add("sample_time", "", d.sample_time ? BriefValue(*d.sample_time) : BriefValue());
  b.Add("pole_plane", "", std::string(d.sample_time ? "z" : "s"));
  return b;
}

}  // namespace

BriefReport Brief(const ControllerDesign& d) {
  ARMCTL_DEMAND(d.ok(),
                fmt::format("controller '{}': the brief report of a failed design", d.name));
  return WithCommonFacts(std::visit([&](const auto& r) { return kinds::BriefOf(d, r); }, d.result),
                         d, "controller");
}

BriefReport Brief(const ObserverDesign& d) {
  ARMCTL_DEMAND(d.ok(), fmt::format("observer '{}': the brief report of a failed design", d.name));
  BriefReport b = WithCommonFacts(
      std::visit([&](const auto& r) { return kinds::BriefOf(d, r); }, d.result), d, "observer");
  if (d.sample_time) {
    const std::string form = linear::ToString(d.form);
    b.summary += fmt::format(", {} form", form);
    b.Add("form", "", form);
  }
  return b;
}

std::optional<double> DesignPeriod(const ControllerDesign& controller,
                                   const ObserverDesign* observer) {
  if (controller.sample_time) return controller.sample_time;
  return observer != nullptr ? observer->sample_time : std::nullopt;
}

const ControllerDesign* DesignSet::FindController(std::string_view name) const {
  for (const auto& d : controllers) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

const ObserverDesign* DesignSet::FindObserver(std::string_view name) const {
  for (const auto& d : observers) {
    if (d.name == name) return &d;
  }
  return nullptr;
}

void ShareDesigns(const cluster::Cluster& cluster, DesignSet* designs) {
  const size_t nc = designs->controllers.size();
  const size_t count = nc + designs->observers.size();
  // Each design travels in the same order both ways: controllers, then observers.
  const auto each = [&](int rank, auto&& archive) {
    for (const size_t job : cluster::JobsOf(count, rank, cluster.size())) {
      if (job < nc) {
        archive(designs->controllers[job]);
      } else {
        archive(designs->observers[job - nc]);
      }
    }
  };
  cluster::AllGatherShares(cluster, each);
}

DesignSet DesignAll(const scenario::Scenario& scenario, const cluster::Cluster& cluster) {
  const auto timed = [](auto&& design) {
    const auto t0 = std::chrono::steady_clock::now();
    auto d = design();
    d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  };
  // Each rank designs its share (controllers, then observers, as one list of jobs); every rank
  // then has every design, each made once.
  DesignSet set;
  set.controllers.resize(scenario.controllers.size());
  set.observers.resize(scenario.observers.size());
  const size_t nc = set.controllers.size();
  cluster::Phase(cluster, [&] {
    for (const size_t job : cluster::JobsOf(nc + set.observers.size(), cluster)) {
      if (job < nc) {
        set.controllers[job] =
            timed([&] { return DesignController(scenario, scenario.controllers[job]); });
      } else {
        set.observers[job - nc] =
            timed([&] { return DesignObserver(scenario, scenario.observers[job - nc]); });
      }
    }
  });
  ShareDesigns(cluster, &set);
  return set;
}

}  // namespace armctl::study
