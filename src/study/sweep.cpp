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

SweepResult RunSweep(const scenario::Scenario& s, unsigned threads,
                     const std::function<void(size_t, size_t)>& progress, double coarsening,
                     const cluster::Cluster& cluster) {
  if (!s.sweep) throw std::invalid_argument("the scenario has no [sweep] table");
  const scenario::SweepSpec& sw = *s.sweep;
  SweepResult result;
  Eigen::Vector3d cg = sw.controller_decay, og = sw.observer_decay;
  cg(2) *= coarsening;
  og(2) *= coarsening;
  result.controller_decays = GridValues(cg);
  if (sw.observer) result.observer_decays = GridValues(og);

  // Designs: one TS model each, every rate designed in parallel, each wrapped as the study's
  // design so that the runs are built as every other run is.
  const auto& cspec = *s.FindController(sw.controller);
  const auto& cts = std::get<scenario::TsPdcSpec>(cspec.kind);
  if (cts.robust) {
    throw std::invalid_argument(
        fmt::format("sweep: controller '{}' is robust; the sweep designs nominal PDCs at each rate",
                    cspec.name));
  }
  const auto cmodel = MakeTsModel(s.plant, cts.ts);
  const size_t nc = result.controller_decays.size(), no = result.observer_decays.size();
  DesignSet designs;  // every controller rate, then every observer rate
  designs.controllers.resize(nc);
  designs.observers.resize(no);
  std::vector<ControllerDesign>& cdesigns = designs.controllers;
  std::vector<ObserverDesign>& odesigns = designs.observers;
  const scenario::ObserverSpec* ospec = sw.observer ? s.FindObserver(*sw.observer) : nullptr;
  const scenario::TsObserverSpec* ots =
      ospec ? &std::get<scenario::TsObserverSpec>(ospec->kind) : nullptr;
  const auto omodel = ots ? MakeTsModel(s.plant, ots->ts) : nullptr;
  const linear::ArmLinearization upright =
      linear::LinearizeAtConfiguration(s.plant, UprightConfiguration());
  const auto t0 = Clock::now();
  const std::vector<size_t> my_designs = cluster::JobsOf(nc + no, cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(my_designs.size(), threads, [&](size_t j) {
      const size_t i = my_designs[j];
      if (i < nc) {
        cdesigns[i].name = cspec.name;
        cdesigns[i].linearization = upright;
        cdesigns[i].result =
            FuzzyDesignOn{cmodel, DesignPdcFor(*cmodel, cts, result.controller_decays[i])};
      } else {
        ObserverDesign& o = odesigns[i - nc];
        o.name = ospec->name;
        o.linearization = upright;
        o.premises_from = ots->premises_from;
        o.result = FuzzyDesignOn{
            omodel, DesignFuzzyObserverFor(*omodel, *ots, result.observer_decays[i - nc])};
      }
    });
  });
  ShareDesigns(cluster, &designs);
  result.design_seconds = Since(t0);
  for (const auto& d : cdesigns) result.controller_ok.push_back(d.ok());
  for (const auto& d : odesigns) result.observer_ok.push_back(d.ok());

  // Runs: every controller alone, then with every observer.
  for (size_t i = 0; i < nc; ++i)
    result.runs.push_back({static_cast<int>(i), -1, RunStatus::kNoDesign, {}, 0.0, 0.0});
  for (size_t i = 0; i < nc; ++i) {
    for (size_t j = 0; j < no; ++j) {
      result.runs.push_back(
          {static_cast<int>(i), static_cast<int>(j), RunStatus::kNoDesign, {}, 0.0, 0.0});
    }
  }
  std::mutex progress_mutex;
  size_t done = 0;
  const auto t1 = Clock::now();
  const std::vector<size_t> my_runs = cluster::JobsOf(result.runs.size(), cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(my_runs.size(), threads, [&](size_t j) {
      SweepRun& run = result.runs[my_runs[j]];
      const ControllerDesign& cd = cdesigns[static_cast<size_t>(run.controller)];
      const ObserverDesign* od =
          run.observer >= 0 ? &odesigns[static_cast<size_t>(run.observer)] : nullptr;
      if (!cd.ok() || (od && !od->ok())) {
        run.status = RunStatus::kNoDesign;
      } else {
        const BuiltLoop loop = BuildLoop(s.plant, {sw.plant, 1e-4, &cd, od}, nullptr);
        const sim::SimulationResult r = sim::Simulate(loop.View(sw.x0, sw.xhat0), sw.options);
        run.status = StatusOf(r.status);
        if (r.ok() && r.t.size() >= 2) {
          const sim::RunMetrics m = sim::ComputeMetrics(r, model::Vector4d::Zero());
          run.settling_time = m.norm_settling_time;
          const Eigen::VectorXd norm = r.x.rowwise().norm();
          for (Eigen::Index q = 1; q < r.t.size(); ++q) {
            run.iae_norm += 0.5 * (r.t(q) - r.t(q - 1)) * (norm(q) + norm(q - 1));
          }
          run.peak_torque = m.peak_torque.maxCoeff();
        }
      }
      if (progress) {
        const std::lock_guard lock(progress_mutex);
        progress(++done, my_runs.size());
      }
    });
  });
  cluster::GatherJobs(cluster, &result.runs);
  result.simulation_seconds = Since(t1);
  if (!cluster.root()) return result;

  // Ranking.
  for (size_t k = 0; k < result.runs.size(); ++k) {
    const bool paired = result.runs[k].observer >= 0;
    std::optional<size_t>& best = paired ? result.best_pair : result.best_without_observer;
    if (result.runs[k].status == RunStatus::kOk &&
        (!best || Better(result.runs[k], result.runs[*best])))
      best = k;
  }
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
