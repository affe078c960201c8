#include "armctl/study/simulate.hpp"

#include <fmt/format.h>

#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"

namespace armctl::study {

namespace {

const LinearControllerDesign& FindDesign(const DesignSet& designs, const std::string& name) {
  for (const auto& d : designs.controllers) {
    if (d.name == name) {
      if (!d.ok) throw std::runtime_error(fmt::format("controller '{}': {}", name, d.message));
      return d;
    }
  }
  throw std::invalid_argument(fmt::format("no design for controller '{}'", name));
}

const LinearObserverDesign& FindObserverDesign(const DesignSet& designs, const std::string& name) {
  for (const auto& d : designs.observers) {
    if (d.name == name) {
      if (!d.ok) throw std::runtime_error(fmt::format("observer '{}': {}", name, d.message));
      return d;
    }
  }
  throw std::invalid_argument(fmt::format("no design for observer '{}'", name));
}

// Everything one run owns: plant, controller, observer.
struct LoopParts {
  std::unique_ptr<sim::Plant> plant;
  std::unique_ptr<sim::Controller> controller;
  std::unique_ptr<sim::Observer> observer;
  model::Vector4d target = model::Vector4d::Zero();
  bool has_target = false;
  std::optional<model::Vector4d> validity_box;  ///< a TS-fuzzy controller's model box
};

// Compiled MuJoCo models, one per time step: loaded once for all runs of a call.
using MujocoModels = std::map<double, std::shared_ptr<const mujoco::MujocoModel>>;

LoopParts Build(const scenario::Scenario& s, const DesignSet& designs,
                const scenario::SimulationSpec& spec, MujocoModels* models) {
  LoopParts parts;
  const LinearControllerDesign* design =
      spec.controller == "none" ? nullptr : &FindDesign(designs, spec.controller);
  if (spec.plant == "linear") {
    // Linearised where the controller was designed (the upright position without one).
    parts.plant = std::make_unique<sim::LinearPlant>(
        design ? design->linearization : linear::LinearizeAtConfiguration(s.plant, {0.0, 0.0}));
  } else if (spec.plant == "mujoco") {
    auto& m = (*models)[spec.mujoco_timestep];
    if (!m) m = std::make_shared<const mujoco::MujocoModel>(s.plant, spec.mujoco_timestep);
    parts.plant = std::make_unique<mujoco::MujocoPlant>(m);
  } else {
    parts.plant = std::make_unique<sim::NonlinearPlant>(s.plant);
  }
  if (design != nullptr) {
    if (design->ts_model) {
      parts.controller = std::make_unique<fuzzy::PdcController>(design->ts_model, design->fuzzy.F);
      parts.target = model::Vector4d::Zero();
      parts.validity_box = design->ts_model->box();
    } else {
      parts.controller = std::make_unique<sim::StateFeedbackController>(
          design->K, design->linearization.x0, design->linearization.u0);
      parts.target = design->linearization.x0;
    }
    parts.has_target = true;
  }
  if (spec.observer) {
    const LinearObserverDesign& od = FindObserverDesign(designs, *spec.observer);
    const scenario::LinearDesignSpec* os = s.FindObserver(*spec.observer);
    if (od.ts_model) {
      parts.observer = std::make_unique<fuzzy::TsObserver>(od.ts_model, od.fuzzy.K,
                                                           os->premises_from == "plant"
                                                               ? fuzzy::PremiseSource::kPlant
                                                               : fuzzy::PremiseSource::kEstimate);
    } else {
      parts.observer = std::make_unique<sim::LuenbergerObserver>(od.linearization, od.L);
    }
  }
  return parts;
}

}  // namespace

void ParallelFor(size_t count, unsigned threads, const std::function<void(size_t)>& body) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<size_t>(threads, count));
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto worker = [&] {
    for (size_t i = next++; i < count; i = next++) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::jthread> pool;
    for (unsigned k = 0; k < threads; ++k) pool.emplace_back(worker);
  }
  if (failure) std::rethrow_exception(failure);
}

std::vector<SimulationRun> RunSimulations(const scenario::Scenario& s, const DesignSet& designs,
                                          const std::vector<std::string>& only, unsigned threads) {
  std::vector<const scenario::SimulationSpec*> selected;
  if (only.empty()) {
    for (const auto& spec : s.simulations) selected.push_back(&spec);
  } else {
    for (const auto& name : only) {
      const scenario::SimulationSpec* spec = s.FindSimulation(name);
      if (spec == nullptr) {
        throw std::invalid_argument(fmt::format("--only: no simulation named '{}'", name));
      }
      selected.push_back(spec);
    }
  }
  // Build every loop first (serially: a failed design stops everything before any run).
  std::vector<LoopParts> parts;
  parts.reserve(selected.size());
  MujocoModels models;
  for (const auto* spec : selected) parts.push_back(Build(s, designs, *spec, &models));

  std::vector<SimulationRun> runs(selected.size());
  ParallelFor(selected.size(), threads, [&](size_t i) {
    const scenario::SimulationSpec& spec = *selected[i];
    LoopParts& p = parts[i];
    sim::ClosedLoop loop{p.plant.get(), p.controller.get(), p.observer.get(), spec.x0, spec.xhat0};
    SimulationRun& run = runs[i];
    run.spec = &spec;
    run.result = sim::Simulate(loop, spec.options);
    run.target = p.target;
    run.target_is_final_sample = !p.has_target;
    if (run.result.ok() && run.result.t.size() >= 2) {
      sim::MetricsOptions mo;
      mo.validity_box = p.validity_box;
      run.metrics = sim::ComputeMetrics(
          run.result, p.has_target ? std::optional<model::Vector4d>(p.target) : std::nullopt, mo);
      if (run.target_is_final_sample) run.target = run.result.x.bottomRows(1).transpose();
    }
  });
  return runs;
}

std::string ToCsv(const sim::SimulationResult& r) {
  const bool observer = r.xhat.rows() == r.t.size() && r.t.size() > 0;
  std::string out =
      observer ? "t,q1,q2,dq1,dq2,u1,u2,qh1,qh2,dqh1,dqh2\n" : "t,q1,q2,dq1,dq2,u1,u2\n";
  out.reserve(out.size() + static_cast<size_t>(r.t.size()) * (observer ? 200 : 130));
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{}", r.t(k), r.x(k, 0), r.x(k, 1),
                   r.x(k, 2), r.x(k, 3), r.u(k, 0), r.u(k, 1));
    if (observer) {
      fmt::format_to(std::back_inserter(out), ",{},{},{},{}", r.xhat(k, 0), r.xhat(k, 1),
                     r.xhat(k, 2), r.xhat(k, 3));
    }
    out += '\n';
  }
  return out;
}

}  // namespace armctl::study
