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
  /// The simulation the degradation is measured on (the first that runs this controller and
  /// observer, moved to the nonlinear plant), or nullopt when none runs them.
  std::optional<std::string> simulation;
  std::optional<double> continuous_settling_time;  ///< s, of ||x|| on that simulation
  /// The smallest period found at which the sampled run settles 10 % later than the continuous
  /// one (or does not settle); nullopt when no period up to T* degrades it that much.
  std::optional<double> degraded_10pct_sample_time;
};

struct SamplingOptions {
  std::vector<std::string> only;  ///< controller names; empty: all
  std::optional<double> delay;    ///< s: a fixed delay of every torque (default: none)
  unsigned threads = 0;           ///< 0: all cores
};

/// The analysis of every selected controller, in scenario order, each followed by its pairs.
/// The controllers and observers of the entries are designed (into `designs`); a pair with a
/// TS-fuzzy observer is analysed as its controller's state-feedback loop, saying so.
/// @throws std::invalid_argument for an unknown name in `only` or a delay out of [0, 1) s.
std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& scenario,
                                           const SamplingOptions& options, DesignSet* designs);

}  // namespace armctl::study
