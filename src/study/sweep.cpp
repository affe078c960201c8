#include "armctl/study/sweep.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "armctl/cluster/archive.hpp"
#include "armctl/sim/metrics.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "messages.hpp"

namespace armctl::study {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Settled runs first (by time), then by the integral of ||x||.
bool Better(const SweepRun& a, const SweepRun& b) {
  if (a.status != RunStatus::kOk) return false;
  if (b.status != RunStatus::kOk) return true;
  if (a.settling_time.has_value() != b.settling_time.has_value())
    return a.settling_time.has_value();
  if (a.settling_time && *a.settling_time != *b.settling_time)
    return *a.settling_time < *b.settling_time;
  return a.iae_norm < b.iae_norm;
}

}  // namespace

std::vector<double> GridValues(const Eigen::Vector3d& g) {
  std::vector<double> v;
  const long n = std::lround(std::floor((g(1) - g(0)) / g(2) + 1e-6));
  for (long k = 0; k <= n; ++k) v.push_back(g(0) + static_cast<double>(k) * g(2));
  return v;
}

namespace {

// Stage 1: the grids of rates (`coarsening` times coarser steps).
void MakeGrids(const scenario::SweepSpec& sw, double coarsening, SweepResult* result) {
  Eigen::Vector3d cg = sw.controller_decay, og = sw.observer_decay;
  cg(2) *= coarsening;
  og(2) *= coarsening;
  result->controller_decays = GridValues(cg);
  if (sw.observer) result->observer_decays = GridValues(og);
}

// Stage 2: every controller rate, then every observer rate, each made by DesignController /
// DesignObserver from the spec with its decay replaced (so that `stable` and `warnings` are
// those of any design); this rank's share, then every rank has all.
DesignSet DesignRates(const scenario::Scenario& s, const SweepResult& result, unsigned threads,
                      const cluster::Cluster& cluster) {
  const scenario::SweepSpec& sw = *s.sweep;
  const scenario::ControllerSpec& cspec = *s.FindController(sw.controller);
  if (std::get<scenario::TsPdcSpec>(cspec.kind).robust) {
    throw std::invalid_argument(
        fmt::format("sweep: controller '{}' is robust; the sweep designs nominal PDCs at each rate",
                    cspec.name));
  }
  const scenario::ObserverSpec* ospec = sw.observer ? s.FindObserver(*sw.observer) : nullptr;
  const size_t nc = result.controller_decays.size(), no = result.observer_decays.size();
  DesignSet designs;
  designs.controllers.resize(nc);
  designs.observers.resize(no);
  const std::vector<size_t> mine = cluster::JobsOf(nc + no, cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(mine.size(), threads, [&](size_t j) {
      const size_t i = mine[j];
      if (i < nc) {
        scenario::ControllerSpec at_rate = cspec;
        std::get<scenario::TsPdcSpec>(at_rate.kind).decay = result.controller_decays[i];
        designs.controllers[i] = DesignController(s.plant, at_rate);
      } else {
        scenario::ObserverSpec at_rate = *ospec;
        std::get<scenario::TsObserverSpec>(at_rate.kind).decay = result.observer_decays[i - nc];
        designs.observers[i - nc] = DesignObserver(s.plant, at_rate);
      }
    });
  });
  ShareDesigns(cluster, &designs);
  return designs;
}

// Stage 3's runs: every controller alone, then with every observer.
std::vector<SweepRun> PairRuns(size_t controllers, size_t observers) {
  std::vector<SweepRun> runs;
  for (size_t i = 0; i < controllers; ++i)
    runs.push_back({static_cast<int>(i), -1, RunStatus::kNoDesign, {}, 0.0, 0.0});
  for (size_t i = 0; i < controllers; ++i) {
    for (size_t j = 0; j < observers; ++j) {
      runs.push_back(
          {static_cast<int>(i), static_cast<int>(j), RunStatus::kNoDesign, {}, 0.0, 0.0});
    }
  }
  return runs;
}

// Stage 3, one run: the loop built as every other run's, simulated and measured.
void RunPair(const scenario::Scenario& s, const DesignSet& designs, SweepRun* run) {
  const scenario::SweepSpec& sw = *s.sweep;
  const ControllerDesign& cd = designs.controllers[static_cast<size_t>(run->controller)];
  const ObserverDesign* od =
      run->observer >= 0 ? &designs.observers[static_cast<size_t>(run->observer)] : nullptr;
  if (!cd.ok() || (od && !od->ok())) {
    run->status = RunStatus::kNoDesign;
    return;
  }
  const BuiltLoop loop = BuildLoop(s.plant, {sw.plant, 1e-4, &cd, od}, nullptr);
  const sim::SimulationResult r = sim::Simulate(loop.View(sw.x0, sw.xhat0), sw.options);
  run->status = StatusOf(r.status);
  if (r.ok() && r.t.size() >= 2) {
    const sim::RunMetrics m = sim::ComputeMetrics(r, model::Vector4d::Zero());
    run->settling_time = m.norm_settling_time;
    run->iae_norm = sim::NormIntegral(r, model::Vector4d::Zero());
    run->peak_torque = m.peak_torque.maxCoeff();
  }
}

// Stage 4: the best run without an observer and the best pair.
void Rank(SweepResult* result) {
  for (size_t k = 0; k < result->runs.size(); ++k) {
    const bool paired = result->runs[k].observer >= 0;
    std::optional<size_t>& best = paired ? result->best_pair : result->best_without_observer;
    if (result->runs[k].status == RunStatus::kOk &&
        (!best || Better(result->runs[k], result->runs[*best])))
      best = k;
  }
}

}  // namespace

SweepResult RunSweep(const scenario::Scenario& s, unsigned threads,
                     const std::function<void(size_t, size_t)>& progress, double coarsening,
                     const cluster::Cluster& cluster) {
  scenario::RequireTwoLinkArm(s, "the decay-rate sweep");
  if (!s.sweep) throw std::invalid_argument("the scenario has no [sweep] table");
  SweepResult result;
  MakeGrids(*s.sweep, coarsening, &result);
  // Designs.
  const auto t0 = Clock::now();
  const DesignSet designs = DesignRates(s, result, threads, cluster);
  result.design_seconds = Since(t0);
  for (const auto& d : designs.controllers) result.controller_ok.push_back(d.ok());
  for (const auto& d : designs.observers) result.observer_ok.push_back(d.ok());
  // Runs, this rank's share, gathered on rank 0.
  result.runs = PairRuns(designs.controllers.size(), designs.observers.size());
  std::mutex progress_mutex;
  size_t done = 0;
  const auto t1 = Clock::now();
  const std::vector<size_t> my_runs = cluster::JobsOf(result.runs.size(), cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(my_runs.size(), threads, [&](size_t j) {
      RunPair(s, designs, &result.runs[my_runs[j]]);
      if (progress) {
        const std::lock_guard lock(progress_mutex);
        progress(++done, my_runs.size());
      }
    });
  });
  cluster::GatherJobs(cluster, &result.runs);
  result.simulation_seconds = Since(t1);
  if (cluster.root()) Rank(&result);
  return result;
}

std::string SweepCsv(const SweepResult& r) {
  std::string out = "alpha_cl,alpha_obs,status,settling_time,iae_norm,peak_torque\n";
  for (const SweepRun& run : r.runs) {
    out += fmt::format(
        "{},{},{},{},{},{}\n", r.controller_decays[static_cast<size_t>(run.controller)],
        run.observer >= 0 ? fmt::format("{}", r.observer_decays[static_cast<size_t>(run.observer)])
                          : "",
        ToString(run.status), run.settling_time ? fmt::format("{}", *run.settling_time) : "",
        run.iae_norm, run.peak_torque);
  }
  return out;
}

}  // namespace armctl::study
