#pragma once

// From where does each strategy bring the arm back? For every controller of a scenario: a
// certified inner estimate of its region of attraction (roa/certified_region.hpp) and a
// measured one (initial states on a (q1, q2) grid at zero velocity and seeded random states in
// the box, each simulated), and the check that binds them: no sampled state inside the
// certified set may fail to converge.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/control/mpc_terminal_set.hpp"
#include "armctl/roa/certified_region.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

struct RoaOptions {
  /// Entry names: a controller's (its state-feedback loop) or a pair's "CONTROLLER+OBSERVER";
  /// empty: every controller, then every pair a simulation runs.
  std::vector<std::string> only;
  int samples = 1000;  ///< seeded random initial states in the box (about the
                       ///< design's operating point)
  int grid = 21;       ///< grid x grid states on (q1, q2) at zero velocity; 0: none
  std::uint64_t seed = 1;
  scenario::PlantKind plant = scenario::PlantKind::kNonlinear;  ///< or kMujoco
  double t_end = 3.0;                                           ///< s, each sampled run
  double converged_radius = 1e-2;  ///< converged: ||x(t_end)|| at most this (rad, rad/s)
  unsigned threads = 0;
};

/// Where a sampled run ended.
enum class RoaOutcome { kConverged, kNotConverged, kDiverged };

/// "converged", "not converged", "diverged".
const char* ToString(RoaOutcome outcome);

/// Where a run ended: converged when ||x - center|| stays within `radius` from some output time
/// to the end (that time), not converged when its last sample is outside, diverged when it did
/// not finish.
struct RunEnd {
  RoaOutcome outcome = RoaOutcome::kDiverged;
  std::optional<double> time_to_converge;  ///< s, when converged
};
RunEnd ClassifyRun(const sim::SimulationResult& result, const Eigen::VectorXd& center,
                   double radius);

struct RoaSample {
  model::Vector4d x0 = model::Vector4d::Zero();
  bool on_grid = false;
  RoaOutcome outcome = RoaOutcome::kDiverged;
  std::optional<double> time_to_converge;  ///< s: when ||x|| last entered the radius
  bool inside_certified = false;           ///< V(x0 - centre) <= level of the certified set
  /// Inside the certified set: the certificate's V (x' P x, or an energy) never rose above V(x0)
  /// along the run (so it stayed in the set) and fell by the end. What the certificate
  /// promises, checked on the plant.
  bool kept_certificate = true;
  /// A linear MPC's: its plan at x0 costs at most the terminal set's certified cost (of its
  /// prediction model, not the arm: RoaEntry::terminal_set).
  bool model_certified = false;
};

/// One strategy: a controller on the true state, or a controller with the observer a
/// simulation pairs it with (the observer started at the operating point, knowing nothing).
struct RoaEntry {
  std::string name;  ///< the controller's, or "CONTROLLER+OBSERVER"
  std::string controller;
  std::optional<std::string> observer;
  /// The certified set, or nullopt with `reason`. A pair has none: only the state-feedback loop
  /// is certified (the estimation error is not part of the certificate), and the reason says so.
  std::optional<roa::Certificate> certified;
  std::string reason;
  /// For an LQR, the classical estimate with its Riccati P (level by bisection), when certified.
  std::optional<roa::Certificate> riccati_level;
  model::Vector4d center = model::Vector4d::Zero();  ///< the design's operating point
  /// Half-widths of the box about `center` where the samples lie ([roa] box, else the TS
  /// model's box for a TS-PDC and the thesis's TS box for the others).
  model::Vector4d box = model::Vector4d::Zero();
  /// Where the certificate holds: `box`, for a TS-PDC clipped to its model's box.
  model::Vector4d certified_box = model::Vector4d::Zero();
  std::vector<RoaSample> samples;  ///< grid first, then the random states
  int converged = 0;  ///< within the run's t_end (a slow loop converges later: see below)
  /// Samples inside the certified set whose run diverged, left the set (V above its start) or
  /// did not decrease V: each breaks the certificate's promise.
  int certified_violations = 0;
  /// A linear MPC's terminal-set argument (control/mpc_terminal_set.hpp): of its prediction
  /// model, the ZOH linearisation, not of the arm, so not `certified`. The samples it certifies
  /// (RoaSample::model_certified), and of them the runs on the arm that did not converge.
  std::optional<control::MpcTerminalSet> terminal_set;
  int model_certified = 0;
  int model_certified_unconverged = 0;
  double certify_seconds = 0.0;
  double sample_seconds = 0.0;
};

/// The state box a controller's regions are sampled in: [roa] box, else the box where its law
/// is valid (a PDC's model box: ControllerDesign::validity_box), else [0.5, 0.5, 3.5, 3.5] (the
/// thesis's TS box).
model::Vector4d SampledBox(const scenario::Scenario& scenario,
                           const std::optional<model::Vector4d>& validity_box);
/// SampledBox widened, for a law valid everywhere and a scenario without a [roa] box, to hold
/// every start of the scenario's controlled simulations about `center` (with 10 % to spare),
/// so that the grid and the random states cover where the scenario starts its runs.
model::Vector4d SampledBoxCoveringStarts(const scenario::Scenario& scenario,
                                         const std::optional<model::Vector4d>& validity_box,
                                         const model::Vector4d& center);
/// The box its certificates lie in: SampledBox clipped to the law's validity box (where a PDC's
/// vertices hold). The robustness study certifies in the same box.
model::Vector4d CertifiedBox(const scenario::Scenario& scenario,
                             const std::optional<model::Vector4d>& validity_box);

/// The analysis of every selected entry: controllers in scenario order, then the pairs in the
/// order simulations first run them. The designs are made here (into `designs`). Torque,
/// velocity and rate limits are the strategy's motors (study::MotorsOf: its first simulation's,
/// else the [sweep]'s, else [actuators]'s); linear designs are certified about upright only.
/// With a cluster of several ranks (every rank calls it with the same arguments) the designs,
/// certificates and samples are shared over the ranks: every rank gets every design, rank 0
/// every entry whole, bit-identical to the one-process result (timings aside); the other
/// ranks' entries hold only their share of the samples and no counts.
/// @throws std::invalid_argument for an unknown name in `only` or options out of range.
std::vector<RoaEntry> AnalyseRegions(const scenario::Scenario& scenario, const RoaOptions& options,
                                     DesignSet* designs,
                                     const cluster::Cluster& cluster = cluster::LocalCluster());
/// The same with the designs already made (`designs` holds every controller and observer the
/// selected entries use, e.g. DesignAll's).
/// @throws std::invalid_argument as above, or when a design is missing from `designs`.
std::vector<RoaEntry> AnalyseRegions(const scenario::Scenario& scenario, const RoaOptions& options,
                                     const DesignSet& designs,
                                     const cluster::Cluster& cluster = cluster::LocalCluster());

/// The samples as CSV: controller,q1,q2,dq1,dq2,grid,outcome,time_to_converge,inside_certified,
/// kept_certificate,observer (empty for the state-feedback loop).
std::string RoaCsv(const std::vector<RoaEntry>& entries);

}  // namespace armctl::study
