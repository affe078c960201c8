#include "armctl/study/closed_loop.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/demand.hpp"
#include "strategies/study.hpp"

namespace armctl::study {

std::shared_ptr<const mujoco::MujocoModel> MujocoModelCache::Get(const model::ArmParameters& arm,
                                                                 double timestep) {
  const std::lock_guard lock(mutex_);
  auto& model = models_[timestep];
  if (!model) model = std::make_shared<const mujoco::MujocoModel>(arm, timestep);
  return model;
}

sim::ClosedLoop BuiltLoop::View(const model::Vector4d& x0, const model::Vector4d& xhat0) const {
  sim::ClosedLoop loop;
  if (stepped_plant) {
    loop.plant = stepped_plant.get();
  } else {
    loop.plant = static_cast<const sim::OdePlant*>(ode_plant.get());
  }
  loop.controller = controller.get();
  loop.observer = observer.get();
  loop.x0 = x0;
  loop.xhat0 = xhat0;
  return loop;
}

namespace {

// The observer block of a design (its kind's, strategies/study.hpp): continuous, or run at the
// samples of a discrete design.
std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& o) {
  if (o.sample_time) return DigitalObserver(o, *o.sample_time);
  return std::visit([&](const auto& r) { return kinds::MakeObserver(o, r); }, o.result);
}

// The controller block of a design: its kind's.
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& c) {
  return std::visit([&](const auto& r) { return kinds::MakeController(c, r); }, c.result);
}

}  // namespace

BuiltLoop BuildLoop(const model::ArmParameters& arm, const LoopRequest& request,
                    MujocoModelCache* mujoco) {
  ARMCTL_DEMAND(!request.controller || request.controller->ok(),
                "BuildLoop: the controller's design failed");
  ARMCTL_DEMAND(!request.observer || request.observer->ok(),
                "BuildLoop: the observer's design failed");
  BuiltLoop loop;
  // The plant. The linear one is linearised where the controller was designed (upright
  // without one).
  switch (request.plant) {
    case scenario::PlantKind::kLinear:
      // `arm` linearised (the arm of the run, which a robustness study varies; for the design's
      // own arm this is the design's linearisation, bit for bit).
      loop.ode_plant = std::make_unique<sim::LinearPlant>(linear::LinearizeAtConfiguration(
          arm, request.controller ? Eigen::Vector2d(request.controller->linearization.x0.head<2>())
                                  : UprightConfiguration()));
      break;
    case scenario::PlantKind::kNonlinear:
      loop.ode_plant = std::make_unique<sim::NonlinearPlant>(arm);
      break;
    case scenario::PlantKind::kMujoco:
      loop.stepped_plant =
          std::make_unique<mujoco::MujocoPlant>(mujoco->Get(arm, request.mujoco_timestep));
      break;
  }
  // The controller and the reference its metrics are measured against.
  if (const ControllerDesign* c = request.controller) {
    loop.controller = MakeController(*c);
    loop.target = c->operating_point();
    loop.validity_box = c->validity_box();
  }
  // The observer.
  if (const ObserverDesign* o = request.observer) loop.observer = MakeObserver(*o);
  return loop;
}

std::unique_ptr<sim::DiscreteObserver> DigitalObserver(const ObserverDesign& design,
                                                       double sample_time) {
  ARMCTL_DEMAND(design.ok(), "DigitalObserver: the observer's design failed");
  if (design.sample_time) {
    ARMCTL_DEMAND(std::abs(*design.sample_time - sample_time) <= 1e-12 * sample_time,
                  fmt::format("observer '{}' is designed for T = {} s, run at {} s", design.name,
                              *design.sample_time, sample_time));
  }
  return std::visit(
      [&](const auto& r) { return kinds::MakeDigitalObserver(design, r, sample_time); },
      design.result);
}

std::optional<std::string> MissingDesign(const DesignSet& designs,
                                         const std::optional<std::string>& controller,
                                         const std::optional<std::string>& observer) {
  if (controller) {
    const ControllerDesign* c = designs.FindController(*controller);
    if (c == nullptr) return fmt::format("controller '{}': not designed", *controller);
    if (!c->ok()) return fmt::format("controller '{}': {}", *controller, c->message());
  }
  if (observer) {
    const ObserverDesign* o = designs.FindObserver(*observer);
    if (o == nullptr) return fmt::format("observer '{}': not designed", *observer);
    if (!o->ok()) return fmt::format("observer '{}': {}", *observer, o->message());
  }
  return std::nullopt;
}

}  // namespace armctl::study
