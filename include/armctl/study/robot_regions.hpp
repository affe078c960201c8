#pragma once

// Regions of attraction of a [robot]'s controllers (issue 37), measured by sampling: from how
// far off its operating point does each controller bring the arm of n joints back? The certified
// estimates of study/roa.hpp rest on the 2-link arm's exact TS embedding (an LQR's Riccati level
// set included: its level is certified on that embedding), so on a robot there is none, and each
// entry says so.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/control/mpc_terminal_set.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/roa.hpp"

namespace armctl::study {

struct RobotRegionSample {
  Eigen::VectorXd x0;  ///< 2n: q then dq
  RoaOutcome outcome = RoaOutcome::kDiverged;
  std::optional<double> time_to_converge;  ///< s: when ||x - centre|| last entered the radius
  bool model_certified = false;  ///< a linear MPC's terminal set certifies it (on its model)
};

/// One strategy's measured region: a controller's, or a controller+observer pair's.
struct RobotRegion {
  std::string name;  ///< the strategy's: "CONTROLLER" or "CONTROLLER+OBSERVER"
  std::string controller;
  std::optional<std::string> observer;  ///< a pair's, its estimate started at the centre
  Eigen::VectorXd center;               ///< 2n: the controller's operating point [at; 0]
  /// 2n half-widths of the box about `center` the samples are drawn from: 1.5 times the
  /// largest offset of the scenario's starts of this controller, at least 0.5 rad and 2 rad/s;
  /// the angles drawn are clipped to the joints' travel.
  Eigen::VectorXd box;
  std::vector<RobotRegionSample> samples;
  int converged = 0;
  std::string certified_reason;  ///< why no certified set is given
  /// A linear MPC's terminal set (of its prediction model, as RoaEntry::terminal_set), the
  /// samples it certifies and of them the runs that did not converge.
  std::optional<control::MpcTerminalSet> terminal_set;
  int model_certified = 0;
  int model_certified_unconverged = 0;
  double sample_seconds = 0.0;
};

/// Samples options.samples initial states (seeded, uniform in each box) for every selected
/// strategy (options.only: controller names and simulated "CONTROLLER+OBSERVER" pairs; empty:
/// every controller, then every pair a simulation runs, as the 2-link arm's regions), runs each
/// options.t_end s on the nonlinear chain with the torque limits and controller period of the
/// strategy's first simulation (the file's efforts and a continuous loop without one; a pair's
/// estimate starting at the operating point), and counts those that end within
/// options.converged_radius of the operating point. A pair's box is its controller's. The grid
/// of RoaOptions is the 2-link arm's (q1, q2) plane and is not used; options.plant must be
/// nonlinear.
/// @throws std::invalid_argument for a scenario without [robot], an unknown or failed
/// controller or observer in `only`, a pair no simulation runs, the MuJoCo plant, or options out
/// of range. With a cluster of several ranks (every rank calls it
/// with the same arguments) the runs are shared over the ranks and rank 0 returns every region,
/// bit-identical to the one-process one (timings aside); the other ranks only their share.
std::vector<RobotRegion> SampleRobotRegions(
    const scenario::Scenario& scenario, const RoaOptions& options, const DesignSet& designs,
    const cluster::Cluster& cluster = cluster::LocalCluster());

/// The samples as CSV: entry, q1..qn, dq1..dqn, outcome, time_to_converge (empty when none).
std::string RobotRegionsCsv(const std::vector<RobotRegion>& regions);

}  // namespace armctl::study
