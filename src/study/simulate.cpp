#include "armctl/study/simulate.hpp"

#include <fmt/format.h>

#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "armctl/study/closed_loop.hpp"
#include "robot_runs.hpp"

namespace armctl::study {

void ParallelFor(size_t count, unsigned threads, const std::function<void(size_t)>& body) {
  if (threads > kMaxThreads) {
    throw std::invalid_argument(
        fmt::format("threads: at most {} worker threads (got {})", kMaxThreads, threads));
  }
  if (threads == 0) threads = std::clamp(std::thread::hardware_concurrency(), 1u, kMaxThreads);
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
    // A machine that gives fewer threads than asked (its limits, its memory) runs the work on
    // those it gave, the same work with the same results.
    std::vector<std::jthread> pool;
    for (unsigned k = 0; k < threads; ++k) {
      try {
        pool.emplace_back(worker);
      } catch (const std::system_error&) {
        break;
      }
    }
    if (pool.empty()) worker();
  }
  if (failure) std::rethrow_exception(failure);
}

namespace {

// A [robot]'s runs: their plants built first, serially, then run in parallel.
std::vector<SimulationRun> RunOnRobot(const scenario::Scenario& s, const DesignSet& designs,
                                      const std::vector<const scenario::SimulationSpec*>& selected,
                                      unsigned threads) {
  std::vector<SimulationRun> runs(selected.size());
  std::vector<std::shared_ptr<internal::RobotPlant>> plants(selected.size());
  for (size_t i = 0; i < selected.size(); ++i) {
    runs[i].spec = selected[i];
    runs[i].skipped = MissingDesign(designs, selected[i]->controller, selected[i]->observer);
    if (!runs[i].skipped) plants[i] = internal::BuildRobotPlant(s, *selected[i]);
  }
  ParallelFor(selected.size(), threads, [&](size_t i) {
    if (!runs[i].skipped) internal::RunOnRobot(designs, *plants[i], &runs[i]);
  });
  return runs;
}

}  // namespace

std::vector<SimulationRun> RunSimulations(const scenario::Scenario& s, const DesignSet& designs,
                                          const std::vector<std::string>& only, unsigned threads) {
  std::vector<const scenario::SimulationSpec*> selected;
  if (only.empty()) {
    for (const auto& spec : s.simulations) selected.push_back(&spec);
  } else {
    for (const auto& name : only) {
      const scenario::SimulationSpec* spec = s.FindSimulation(name);
      if (spec == nullptr) {
        throw std::invalid_argument(fmt::format("no simulation named '{}'", name));
      }
      selected.push_back(spec);
    }
  }
  // Build every loop first, serially (MuJoCo compiles its model here); a run whose design
  // failed is skipped with the reason.
  if (s.robot) return RunOnRobot(s, designs, selected, threads);
  std::vector<SimulationRun> runs(selected.size());
  std::vector<BuiltLoop> loops(selected.size());
  MujocoModelCache mujoco;
  for (size_t i = 0; i < selected.size(); ++i) {
    const scenario::SimulationSpec& spec = *selected[i];
    runs[i].spec = &spec;
    runs[i].skipped = MissingDesign(designs, spec.controller, spec.observer);
    if (runs[i].skipped) continue;
    LoopRequest request{spec.plant, spec.mujoco_timestep,
                        spec.controller ? designs.FindController(*spec.controller) : nullptr,
                        spec.observer ? designs.FindObserver(*spec.observer) : nullptr};
    loops[i] = BuildLoop(scenario::PlantOf(s, spec), request, &mujoco);
  }
  ParallelFor(selected.size(), threads, [&](size_t i) {
    if (!runs[i].skipped) RunOn(loops[i], &runs[i]);
  });
  return runs;
}

bool RunSucceeded(const SimulationRun& run) {
  return Finished(run) && run.metrics && run.metrics->position_settling_time.has_value();
}

void RunOn(const BuiltLoop& loop, SimulationRun* run) {
  run->result = sim::Simulate(loop.View(run->spec->x0, run->spec->xhat0), run->spec->options);
  run->target_is_final_sample = !loop.target;
  if (run->result.ok() && run->result.t.size() >= 2) {
    sim::MetricsOptions mo;
    mo.validity_box = loop.validity_box;
    if (run->spec->options.torque_limit) mo.torque_limit = *run->spec->options.torque_limit;
    run->target = loop.target.value_or(model::Vector4d(run->result.x.bottomRows(1).transpose()));
    run->metrics = sim::ComputeMetrics(run->result, run->target, mo);
  }
}

const char* ToString(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kDiverged:
      return "diverged";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kNoDesign:
      return "no design";
  }
  return "unknown";
}

RunStatus StatusOf(sim::SimulationStatus status) {
  switch (status) {
    case sim::SimulationStatus::kOk:
      return RunStatus::kOk;
    case sim::SimulationStatus::kDiverged:
      return RunStatus::kDiverged;
    case sim::SimulationStatus::kFailed:
      return RunStatus::kFailed;
  }
  return RunStatus::kFailed;
}

RunStatus StatusOf(const SimulationRun& run) {
  return run.skipped ? RunStatus::kNoDesign : StatusOf(run.result.status);
}

namespace {

// What a finished run did that its status "ok" does not say, or "".
std::string RunQualifier(const SimulationRun& run) {
  if (run.metrics && run.metrics->left_box_time) {
    return fmt::format("left TS box at {:.3g} s", *run.metrics->left_box_time);
  }
  if (run.left_travel) {
    return fmt::format("joint {} leaves its travel at {:.3g} s", run.left_travel->first,
                       run.left_travel->second);
  }
  // A controlled run whose joints are not within their bands at the end (a natural response's
  // target is its own final sample).
  if (run.metrics && !run.target_is_final_sample && !run.metrics->position_settling_time) {
    return fmt::format("ends {:.3g} rad off",
                       run.metrics->final_position_error.cwiseAbs().maxCoeff());
  }
  return "";
}

// An MPC's solves that applied a plan short of the optimum (the iteration limit, a stall, a
// reading that was not finite), or "".
std::string SolverQualifier(const SimulationRun& run) {
  if (!run.result.solver) return "";
  const sim::SolverReport& q = *run.result.solver;
  const long short_of_optimal = q.steps_at_iteration_limit + q.steps_stalled;
  std::string text;
  if (short_of_optimal > 0) {
    text = fmt::format("{} of {} QP solves not optimal", short_of_optimal, q.steps);
  }
  if (q.steps_late > 0) {
    text += fmt::format("{}{} of {} solves longer than the period", text.empty() ? "" : "; ",
                        q.steps_late, q.steps);
  }
  return text;
}

}  // namespace

std::string StatusText(const SimulationRun& run) {
  if (!Finished(run)) return ToString(StatusOf(run));
  std::string text = "ok";
  for (const std::string& q : {RunQualifier(run), SolverQualifier(run)}) {
    if (!q.empty()) text += (text == "ok" ? ", " : "; ") + q;
  }
  return text;
}

std::string ToCsv(const sim::SimulationResult& r) {
  const bool observer = r.xhat.rows() == r.t.size() && r.t.size() > 0;
  const Eigen::Index n = r.u.cols();
  std::string out = "t";
  const auto columns = [&](const char* prefix) {
    for (Eigen::Index i = 1; i <= n; ++i)
      fmt::format_to(std::back_inserter(out), ",{}{}", prefix, i);
  };
  columns("q");
  columns("dq");
  columns("u");
  if (observer) {
    columns("qh");
    columns("dqh");
  }
  const bool reference = r.reference.rows() == r.t.size() && r.t.size() > 0;
  const bool law_state = r.law_state.rows() == r.t.size() && r.t.size() > 0;
  if (reference) columns("qd");
  if (law_state) {
    for (Eigen::Index i = 1; i <= r.law_state.cols(); ++i) {
      fmt::format_to(std::back_inserter(out), ",{}{}", r.law_state_name, i);
    }
  }
  out += '\n';
  out.reserve(out.size() +
              static_cast<size_t>(r.t.size() * (observer ? 5 * n + 1 : 3 * n + 1)) * 20);
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    fmt::format_to(std::back_inserter(out), "{}", r.t(k));
    for (Eigen::Index i = 0; i < 2 * n; ++i)
      fmt::format_to(std::back_inserter(out), ",{}", r.x(k, i));
    for (Eigen::Index i = 0; i < n; ++i) fmt::format_to(std::back_inserter(out), ",{}", r.u(k, i));
    if (observer) {
      for (Eigen::Index i = 0; i < 2 * n; ++i) {
        fmt::format_to(std::back_inserter(out), ",{}", r.xhat(k, i));
      }
    }
    if (reference) {
      for (Eigen::Index i = 0; i < n; ++i) {
        fmt::format_to(std::back_inserter(out), ",{}", r.reference(k, i));
      }
    }
    if (law_state) {
      for (Eigen::Index i = 0; i < r.law_state.cols(); ++i) {
        fmt::format_to(std::back_inserter(out), ",{}", r.law_state(k, i));
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace armctl::study
