#pragma once

// How each strategy fares on arms that are not quite the model: every simulation re-run on arms
// sampled from the scenario's [uncertainty] table, the controllers and observers designed once
// on the nominal arm. Each sample's arm depends on (seed, sample index) only, and sample i is the
// same arm for every simulation (common random numbers: strategies are compared on the same
// arms), so the results do not depend on the number of threads.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/roa/certified_region.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

struct RobustnessOptions {
  std::vector<std::string> only;      ///< simulation names; empty: all
  std::optional<int> samples;         ///< overrides [uncertainty] samples
  std::optional<std::uint64_t> seed;  ///< overrides [uncertainty] seed
  unsigned threads = 0;               ///< 0: all cores
  /// Runs the worst-case search may make per simulation (WorstCase below); 0: no search.
  int worst_case_runs = 200;
  /// Decide certified robust stability of each run's controller (RobustCertificate below).
  bool certify = true;
};

/// Certified robust stability of a run's loop on every arm of the [uncertainty] box at once
/// (roa::CertifyRobustStateFeedback / CertifyRobustPdc): one Lyapunov matrix for the uncertain
/// arm's polytope over the state box ([roa] box, else a PDC's model box, else the linear
/// designs' [0.5, 0.5, 3.5, 3.5]) and the run's torque and velocity limits. `analysed` is false
/// where the loop is not one the certificate covers (an observer or a sampled controller runs,
/// a discrete or off-upright design), with the reason.
struct RobustCertificate {
  bool analysed = false;
  bool certified = false;
  std::string reason;                     ///< why not analysed, or not certified
  std::optional<roa::Certificate> found;  ///< the certificate, when certified
  model::Vector4d box = model::Vector4d::Zero();
  int vertices = 0;      ///< of the closed loop's polytope
  double seconds = 0.0;  ///< of the analysis
};

/// A local search's worst arm: a compass (pattern) search over the parameter box started from
/// the worst Monte Carlo samples, maximising the badness of the run (a run that does not
/// finish is worst, then one that does not succeed by its final error, then the latest to
/// settle). Local: it finds an arm at least as bad as every sample it starts from, not the
/// global worst.
struct WorstCase {
  std::vector<double> parameters;  ///< in the spec's order
  RunStatus status = RunStatus::kFailed;
  bool success = false;
  std::optional<double> settling_time;
  std::optional<double> final_error_norm;
  int runs = 0;  ///< simulations the search made
};

/// The value of every uncertain parameter of sample `index`, in the spec's order: uniform or
/// truncated normal on each interval, drawn from a generator seeded by (seed, index) alone.
std::vector<double> SampleParameters(const scenario::UncertaintySpec& spec, std::uint64_t seed,
                                     int index);

/// The nominal arm (a run's PlantOf) with `values` (SampleParameters' order) set, the payload
/// folded in last.
model::ArmParameters SampledArm(const model::ArmParameters& nominal,
                                const scenario::UncertaintySpec& spec,
                                const std::vector<double>& values);

/// The robot's arm `nominal` with `values` (SampleParameters' order of a [robot]'s
/// [uncertainty]) set: each linkK.mass with the link's inertia about its centre of mass scaled
/// by the same factor (the same shape, denser or lighter), each linkK.com moving the centre of
/// mass along its direction from the joint frame's origin to that distance, each
/// jointK.damping, and the payload (model::WithPayload at the tip) last.
model::SerialChain SampledChain(const model::SerialChain& nominal,
                                const scenario::UncertaintySpec& spec,
                                const std::vector<double>& values);

/// One run on one sampled arm.
struct RobustnessSample {
  int index = 0;
  RunStatus status = RunStatus::kFailed;
  /// Finished, settled (||x - target|| inside its 2 % band by t_end and staying there) and
  /// converged (||x(t_end) - target|| at most 2 % of ||x0 - target||). The torque and velocity
  /// limits, where set, are enforced by the plant: a run never exceeds them, one that needs
  /// more settles late or not at all.
  bool success = false;
  std::optional<double> settling_time;     ///< s, of ||x - target||
  std::optional<double> iae;               ///< IAE summed over q1..qn, rad s (finished runs)
  std::optional<double> peak_torque;       ///< max |u_j|, N m (finished runs)
  std::optional<double> final_error_norm;  ///< ||x(t_end) - target|| (finished runs)
  /// A run that follows a reference (finished): the largest joint's RMS of q - q_d, rad.
  std::optional<double> tracking_error;
  /// An MPC's QP solves that ended short of the optimum (at the iteration limit, stalled or
  /// unsolved); 0 for the other controllers.
  long solves_not_optimal = 0;
};

/// Median, 95th percentile (nearest rank) and maximum of a metric over the arms that succeeded
/// (RobustnessSample::success); `count` of them.
struct MetricSummary {
  int count = 0;
  double median = 0.0, p95 = 0.0, max = 0.0;
};

/// How a run ended, for people: "settles at 0.906 s", "ends 0.114 away" (did not succeed),
/// or its status when it did not finish.
std::string OutcomeText(RunStatus status, bool success, const std::optional<double>& settling_time,
                        const std::optional<double>& final_error_norm);

/// The same for a simulation run (its status, RunSucceeded, its settling time and final error).
std::string OutcomeText(const SimulationRun& run);

/// For people: "certified on every arm (region volume 9.91)", "not certified: <why>" or
/// "not analysed: <why>".
std::string CertificateText(const RobustCertificate& certificate);

/// One simulation over every sampled arm.
struct RobustnessEntry {
  std::string simulation;
  /// Why it was not run (a design it needs failed), or nullopt.
  std::optional<std::string> skipped;
  std::vector<RobustnessSample> samples;
  int succeeded = 0;
  MetricSummary settling_time, iae, peak_torque;
  /// A run that follows a reference: its tracking error (RobustnessSample::tracking_error) over
  /// the arms on which it finished (a sinusoid's run never settles, so not over the successes).
  MetricSummary tracking_error;
  /// The samples with a QP solve short of the optimum (RobustnessSample::solves_not_optimal).
  int runs_not_optimal = 0;
  /// The worst sample: a run that did not finish before one that finished without settling,
  /// before the latest to settle; ties by the larger final error. -1 without samples.
  int worst = -1;
  /// The worst-case search from the worst samples (nullopt without samples or search).
  std::optional<WorstCase> worst_case;
  /// Certified robust stability (nullopt when not asked for, or the run was skipped).
  std::optional<RobustCertificate> certificate;
};

struct RobustnessStudy {
  const scenario::UncertaintySpec* spec = nullptr;
  int samples = 0;
  std::uint64_t seed = 0;
  std::vector<std::vector<double>> parameters;  ///< per sample, SampleParameters
  std::vector<RobustnessEntry> entries;         ///< in scenario order
  double seconds = 0.0;                         ///< the runs' wall time
};

/// Every selected simulation on every sampled arm, with the designs of `designs` (DesignAll of
/// the same scenario). With a cluster of several ranks (every rank calls it with the same
/// arguments) the runs, the worst-case searches and the certificates are shared over the ranks
/// and rank 0 returns the whole study, bit-identical to the one-process one (timings aside);
/// the other ranks return only their share.
/// @throws std::invalid_argument without an [uncertainty] table, for an unknown name in
///         `only` or for options out of range.
RobustnessStudy AnalyseRobustness(const scenario::Scenario& scenario, const DesignSet& designs,
                                  const RobustnessOptions& options,
                                  const cluster::Cluster& cluster = cluster::LocalCluster());

/// One row per (simulation, sample): simulation,sample,<each sampled parameter>,status,success,
/// settling_time,iae,peak_torque,final_error_norm; numbers in shortest round-trip form (a row's
/// parameters in [plant] re-run it exactly), empty where a metric does not exist.
std::string RobustnessCsv(const RobustnessStudy& study);

}  // namespace armctl::study
