#include "armctl/study/strategies.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "armctl/study/closed_loop.hpp"
#include "robot_runs.hpp"

namespace armctl::study {

std::string StrategyName(const std::string& controller,
                         const std::optional<std::string>& observer) {
  return observer ? controller + "+" + *observer : controller;
}

std::vector<Strategy> Strategies(const scenario::Scenario& s) {
  std::vector<Strategy> out;
  for (const auto& spec : s.simulations) {
    if (!spec.controller) continue;
    const std::string name = StrategyName(*spec.controller, spec.observer);
    const bool seen =
        std::any_of(out.begin(), out.end(), [&](const Strategy& st) { return st.name == name; });
    if (!seen) out.push_back({name, *spec.controller, spec.observer, &spec});
  }
  return out;
}

std::vector<Strategy> RegionStrategies(const scenario::Scenario& s,
                                       const std::vector<std::string>& only) {
  std::vector<Strategy> all;
  for (const auto& c : s.controllers) {
    Strategy st{c.name, c.name, std::nullopt, nullptr};
    for (const auto& sim : s.simulations) {
      if (sim.controller == c.name) {
        st.first = &sim;
        break;
      }
    }
    all.push_back(st);
  }
  for (const Strategy& pair : Strategies(s)) {
    if (pair.observer) all.push_back(pair);
  }
  const auto known = [&](const std::string& name) {
    return std::any_of(all.begin(), all.end(), [&](const Strategy& st) { return st.name == name; });
  };
  for (const auto& name : only) {
    if (!known(name)) {
      throw std::invalid_argument(fmt::format(
          "only: no controller or simulated controller+observer pair named '{}'", name));
    }
  }
  std::vector<Strategy> out;
  for (const Strategy& st : all) {
    if (only.empty() || std::find(only.begin(), only.end(), st.name) != only.end()) {
      out.push_back(st);
    }
  }
  return out;
}

std::vector<Eigen::VectorXd> CommonInitialStates(const scenario::Scenario& s) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& spec : s.simulations) {
    if (!spec.controller) continue;
    if (std::none_of(out.begin(), out.end(),
                     [&](const Eigen::VectorXd& x0) { return x0 == spec.x0; })) {
      out.push_back(spec.x0);
    }
  }
  return out;
}

void WithoutMeasuredDelay(sim::SimulationOptions* o) {
  if (o->sampling) o->sampling->delay_is_solve_time = false;
}

void UnderActuators(const scenario::ActuatorSpec& a, sim::SimulationOptions* o) {
  o->torque_limit = a.torque_limit;
  o->velocity_limit = a.velocity_limit;
  o->rate_limit = o->sampling ? a.rate_limit : std::nullopt;
}

StrategyMotors MotorsOf(const scenario::Scenario& s, const Strategy& st) {
  const auto of = [](const sim::SimulationOptions& o, std::string from) {
    return StrategyMotors{o.torque_limit, o.velocity_limit, o.rate_limit, std::move(from)};
  };
  if (st.first != nullptr) {
    return of(st.first->options, fmt::format("simulation '{}'", st.first->name));
  }
  if (s.sweep && s.sweep->controller == st.controller &&
      (!st.observer || st.observer == s.sweep->observer)) {
    return of(s.sweep->options, "the [sweep]");
  }
  if (s.actuators) {
    const scenario::ActuatorSpec& a = *s.actuators;
    return {a.torque_limit, a.velocity_limit, a.rate_limit, "the scenario's [actuators]"};
  }
  return {};
}

namespace {

// Stage 1: the specs, each strategy's first simulation moved to the nonlinear model of the arm
// the designs were made for, from each common initial state, for the common duration, under
// the motors ([actuators], a robot's efforts) when the scenario gives them.
void CommonSpecs(const scenario::Scenario& s, CommonStartRuns* out) {
  for (const Strategy& st : out->strategies) {
    for (size_t k = 0; k < out->initial_states.size(); ++k) {
      auto spec = std::make_unique<scenario::SimulationSpec>(*st.first);
      spec->name = fmt::format("{}_x{}", st.name, k + 1);
      spec->plant = scenario::PlantKind::kNonlinear;
      spec->arm.reset();
      // A regulation of the arm the designs were made for: no reference, no push, no payload
      // (whatever the strategy's first simulation does).
      spec->reference.reset();
      spec->disturbances.clear();
      spec->payload.reset();
      spec->x0 = out->initial_states[k];
      spec->options.t_end = out->t_end;
      WithoutMeasuredDelay(&spec->options);
      if (s.robot) {
        if (const auto efforts = s.robot->efforts()) spec->joint_torque_limit = efforts;
      } else if (s.actuators) {
        UnderActuators(*s.actuators, &spec->options);
      }
      out->specs.push_back(std::move(spec));
    }
  }
}

// Stage 2 on a [robot]: the runs on its chain, in parallel, each timed.
void RunOnRobotFromStarts(const scenario::Scenario& s, const DesignSet& designs, unsigned threads,
                          CommonStartRuns* out) {
  const size_t n = out->specs.size();
  std::vector<std::shared_ptr<internal::RobotPlant>> plants(n);
  for (size_t i = 0; i < n; ++i) {
    const scenario::SimulationSpec& spec = *out->specs[i];
    if (!out->runs[i].skipped) plants[i] = internal::BuildRobotPlant(s, spec);
  }
  ParallelFor(n, threads, [&](size_t i) {
    if (out->runs[i].skipped) return;
    const auto t0 = std::chrono::steady_clock::now();
    internal::RunOnRobot(designs, *plants[i], &out->runs[i]);
    out->seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
}

}  // namespace

CommonStartRuns RunFromCommonStarts(const scenario::Scenario& s, const DesignSet& designs,
                                    unsigned threads) {
  CommonStartRuns out;
  out.strategies = Strategies(s);
  out.initial_states = CommonInitialStates(s);
  for (const auto& spec : s.simulations) {
    if (spec.controller) out.t_end = std::max(out.t_end, spec.options.t_end);
  }
  CommonSpecs(s, &out);
  const size_t n = out.specs.size();
  out.runs.resize(n);
  out.seconds.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const scenario::SimulationSpec& spec = *out.specs[i];
    out.runs[i].spec = &spec;
    out.runs[i].skipped = MissingDesign(designs, spec.controller, spec.observer);
  }
  if (s.robot) {
    RunOnRobotFromStarts(s, designs, threads, &out);
    return out;
  }
  // Stage 2 on the 2-link arm: the loops, built serially; then the runs in parallel, timed.
  std::vector<BuiltLoop> loops(n);
  for (size_t i = 0; i < n; ++i) {
    const scenario::SimulationSpec& spec = *out.specs[i];
    if (out.runs[i].skipped) continue;
    const LoopRequest request{spec.plant, spec.mujoco_timestep,
                              designs.FindController(*spec.controller),
                              spec.observer ? designs.FindObserver(*spec.observer) : nullptr};
    loops[i] = BuildLoop(s.plant, request, nullptr);
  }
  ParallelFor(n, threads, [&](size_t i) {
    if (out.runs[i].skipped) return;
    const auto t0 = std::chrono::steady_clock::now();
    RunOn(loops[i], &out.runs[i]);
    out.seconds[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  return out;
}

}  // namespace armctl::study
