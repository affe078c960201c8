#pragma once

// How slowly can each controller sample? For every linear controller of a scenario, and every
// controller-observer pair a simulation runs, the largest sample period T* for which the
// sampled linearised loop is stable (linear/sampled_loop.hpp), and the period at which the
// settling time on the nonlinear arm has grown by 10 % (simulated).

#include <optional>
#include <string>
#include <vector>

#include "armctl/linear/sampled_loop.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

struct SamplingEntry {
  std::string name;  ///< the controller's, or "controller+observer" for a pair
  std::string controller;
  std::optional<std::string> observer;
  /// The stability analysis; nullopt when not made (then `skipped` says why). Linear
  /// controllers: the spectral radius, `scan` of (T, radius). TS-PDC controllers: the
  /// discrete-time vertex LMIs (fuzzy/sampled_pdc.hpp), `scan` empty and `certified_scan` of
  /// (T, certified) instead.
  std::optional<linear::MaxSampleTime> analysis;
  std::vector<std::pair<double, bool>> certified_scan;
  std::optional<std::string> skipped;
  /// s: the controller or observer is a direct discrete design at this period, so the loop is
  /// analysed there alone (its gains are for it): T* is that period when the loop is stable
  /// there, nullopt when not; the scan has that one point, and no degradation is measured.
  std::optional<double> design_sample_time;
  /// The simulation the degradation is measured on (the first that runs this controller and
  /// observer, moved to the nonlinear plant), or nullopt when none runs them.
  std::optional<std::string> simulation;
  std::optional<double> continuous_settling_time;  ///< s, of the joint positions there
  /// The smallest period found at which the sampled run settles 10 % later than the continuous
  /// one (or does not settle); nullopt when no period up to T* degrades it that much.
  std::optional<double> degraded_10pct_sample_time;
};

struct SamplingOptions {
  /// Controller names (each with its pairs) or pair names "controller+observer"; empty: all.
  std::vector<std::string> only;
  std::optional<double> delay;  ///< s: a fixed delay of every torque (default: none)
  unsigned threads = 0;         ///< 0: all cores
};

/// One run sampled at one period (or continuous).
struct PeriodRun {
  std::optional<double> sample_time;  ///< s; nullopt: the continuous run
  RunStatus status = RunStatus::kOk;
  std::optional<double> settling_time;  ///< s, of the joint positions; nullopt: never
  double peak_torque = 0.0;             ///< N m, the larger of max |u_1|, max |u_2|
};

/// A simulation of the scenario on its plant (MuJoCo's moved to the analytic model; its own
/// sampling dropped), run continuously and as an ideal digital controller at each period.
struct PeriodStudy {
  std::string simulation;  ///< the first simulation of the scenario that makes this run
  std::string strategy;    ///< its controller, or "controller+observer"
  scenario::PlantKind plant = scenario::PlantKind::kNonlinear;
  PeriodRun continuous;
  std::vector<PeriodRun> sampled;  ///< in the order of the periods asked for
};

/// Every distinct run of the simulations of `scenario` with a controller, none of whose designs
/// is discrete, at `periods` (s, each > 0); the designs come from `designs` (DesignAll of the
/// scenario). A simulation repeating an earlier one's run (same plant, designs, start and
/// options) is not run again.
std::vector<PeriodStudy> RunAtSamplePeriods(const scenario::Scenario& scenario,
                                            const DesignSet& designs,
                                            const std::vector<double>& periods,
                                            unsigned threads = 0);

/// The analysis of every selected controller, in scenario order, each followed by its pairs.
/// The controllers and observers of the entries are designed (into `designs`); a pair with a
/// TS-fuzzy observer, or a PDC with any observer, has no T* (`skipped` says why: no analysis of
/// the pair exists here, and the state-feedback loop's would ignore the observer).
/// @throws std::invalid_argument for an unknown name in `only` or a delay out of [0, 1) s.
std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& scenario,
                                           const SamplingOptions& options, DesignSet* designs);

/// The stability analysis alone of one strategy (a controller, with its observer or not): the
/// entry AnalyseSampling gives it, without the simulated degradation. What `armctl export`
/// checks a unit's period against.
SamplingEntry AnalyseStability(const ControllerDesign& controller, const ObserverDesign* observer,
                               std::optional<double> delay = std::nullopt);

/// The same from designs already made (DesignAll of the scenario).
std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& scenario,
                                           const SamplingOptions& options,
                                           const DesignSet& designs);

}  // namespace armctl::study
