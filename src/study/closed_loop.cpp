#include "armctl/study/closed_loop.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>

#include "armctl/fuzzy/fuzzy_loop.hpp"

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

// The observer block of a design: continuous, or run at the samples of a discrete design.
std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& o) {
  if (o.sample_time) return DigitalObserver(o, *o.sample_time);
  if (const FuzzyDesignOn* f = o.fuzzy()) {
    return std::make_unique<fuzzy::TsObserver>(f->ts_model, f->fuzzy.K, o.premises_from);
  }
  return std::make_unique<sim::LuenbergerObserver>(o.linearization, o.luenberger()->L);
}

}  // namespace

BuiltLoop BuildLoop(const model::ArmParameters& arm, const LoopRequest& request,
                    MujocoModelCache* mujoco) {
  assert(!request.controller || request.controller->ok());
  assert(!request.observer || request.observer->ok());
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
    if (const FuzzyDesignOn* f = c->fuzzy()) {
      loop.controller = std::make_unique<fuzzy::PdcController>(f->ts_model, f->fuzzy.F);
      loop.target = model::Vector4d::Zero();  // the TS model is of the arm about upright
      loop.validity_box = f->ts_model->box();
    } else {
      loop.controller = std::make_unique<sim::StateFeedbackController>(*c->K(), c->linearization.x0,
                                                                       c->linearization.u0);
      loop.target = c->linearization.x0;
    }
  }
  // The observer.
  if (const ObserverDesign* o = request.observer) loop.observer = MakeObserver(*o);
  return loop;
}

std::unique_ptr<sim::DiscreteObserver> DigitalObserver(const ObserverDesign& design,
                                                       double sample_time) {
  assert(design.ok());
  const FuzzyDesignOn* f = design.fuzzy();
  if (design.sample_time) {
    assert(std::abs(*design.sample_time - sample_time) <= 1e-12 * sample_time);
    if (f != nullptr) {
      return std::make_unique<fuzzy::DiscreteTsObserver>(f->ts_model, *design.sample_time,
                                                         f->fuzzy.K, design.premises_from);
    }
    return std::make_unique<sim::DiscreteLuenbergerObserver>(
        design.linearization, *design.sample_time, design.luenberger()->L, design.form);
  }
  if (f != nullptr) {
    return std::make_unique<fuzzy::ZohTsObserver>(f->ts_model, f->fuzzy.K, design.premises_from,
                                                  sample_time);
  }
  return std::make_unique<sim::ZohLuenbergerObserver>(design.linearization, design.luenberger()->L,
                                                      sample_time);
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
