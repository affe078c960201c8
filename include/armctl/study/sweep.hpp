#pragma once

// The decay-rate sweep of thesis section 4.6: a fuzzy controller and observer are designed at
// every rate of their grids, every controller is simulated without observer and with every
// observer, and the runs are ranked by settling time.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

struct SweepRun {
  int controller = -1;  ///< index into controller_decays
  int observer = -1;    ///< index into observer_decays; -1: without observer
  RunStatus status = RunStatus::kNoDesign;
  std::optional<double> settling_time;  ///< of ||x||, s (2% of the peak, lsiminfo)
  double iae_norm = 0.0;                ///< integral of ||x|| dt, the tie-breaker
  double peak_torque = 0.0;             ///< max |u_i|, N m
};

struct SweepResult {
  std::vector<double> controller_decays;
  std::vector<double> observer_decays;
  std::vector<bool> controller_ok;  ///< certified design at that rate
  std::vector<bool> observer_ok;
  std::vector<SweepRun> runs;                   ///< without observer first, then every pair
  std::optional<size_t> best_without_observer;  ///< index into runs
  std::optional<size_t> best_pair;
  double design_seconds = 0.0;      ///< wall
  double simulation_seconds = 0.0;  ///< wall
};

/// The grid [from, to, step] as values (to within step / 1e6 included).
std::vector<double> GridValues(const Eigen::Vector3d& grid);

/// Runs the scenario's [sweep] on `threads` threads (0: all cores). `progress(done, total)`
/// is called as runs finish (from any thread, serialised). The ranking prefers runs that
/// settle, by settling time, then the smaller integral of ||x||. With a cluster of several
/// ranks (every rank calls it alike) the designs and runs are shared over the ranks and rank 0
/// returns the whole result, bit-identical to the one-process one (timings aside); `progress`
/// then counts this rank's runs, and the other ranks' results hold only their share.
/// @throws std::invalid_argument when the scenario has no [sweep].
SweepResult RunSweep(const scenario::Scenario& scenario, unsigned threads = 0,
                     const std::function<void(size_t, size_t)>& progress = {},
                     double grid_coarsening = 1.0,
                     const cluster::Cluster& cluster = cluster::LocalCluster());

/// CSV: alpha_cl,alpha_obs,status,settling_time,iae_norm,peak_torque (alpha_obs empty without
/// observer, settling_time empty when not settled).
std::string SweepCsv(const SweepResult& result);

}  // namespace armctl::study
