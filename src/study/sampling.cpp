#include "armctl/study/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "armctl/fuzzy/sampled_pdc.hpp"
#include "armctl/linear/limit_scan.hpp"
#include "armctl/sim/metrics.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

namespace {

// The periods the spectral radius is scanned over, s.
constexpr double kShortestPeriod = 1e-5;
constexpr double kLongestPeriod = 1.0;
constexpr int kScanPoints = 60;
// The degradation is simulated from this period up (shorter ones cost 1e4 restarts a second
// and change nothing a 10 % criterion sees).
constexpr double kShortestSimulatedPeriod = 1e-4;
constexpr int kSimulatedScanPoints = 12;
constexpr double kSimulatedTolerance = 2e-3;
// The TS-PDC vertex LMIs cost a solve per period: a coarser scan, bisection to 1e-3.
constexpr double kShortestFuzzyPeriod = 1e-4;
constexpr int kFuzzyScanPoints = 10;
constexpr double kFuzzyTolerance = 1e-3;

// The entries asked for: every selected controller, then each pair a simulation runs.
std::vector<SamplingEntry> Entries(const scenario::Scenario& s, const SamplingOptions& o) {
  for (const auto& name : o.only) {
    if (s.FindController(name) == nullptr) {
      throw std::invalid_argument(fmt::format("no controller named '{}'", name));
    }
  }
  std::vector<SamplingEntry> entries;
  for (const scenario::ControllerSpec& c : s.controllers) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), c.name) == o.only.end()) {
      continue;
    }
    const auto entry = [&](std::string name, std::optional<std::string> observer) {
      SamplingEntry e;
      e.name = std::move(name);
      e.controller = c.name;
      e.observer = std::move(observer);
      return e;
    };
    entries.push_back(entry(c.name, std::nullopt));
    std::vector<std::string> observers;
    for (const scenario::SimulationSpec& sim : s.simulations) {
      if (sim.controller == c.name && sim.observer &&
          std::find(observers.begin(), observers.end(), *sim.observer) == observers.end()) {
        observers.push_back(*sim.observer);
        entries.push_back(entry(c.name + "+" + *sim.observer, *sim.observer));
      }
    }
  }
  return entries;
}

// The designs the entries need, in parallel (the fuzzy ones solve LMIs).
DesignSet Designs(const scenario::Scenario& s, const std::vector<SamplingEntry>& entries,
                  unsigned threads) {
  std::vector<const scenario::ControllerSpec*> controllers;
  for (const scenario::ControllerSpec& c : s.controllers) {
    if (std::any_of(entries.begin(), entries.end(),
                    [&](const SamplingEntry& e) { return e.controller == c.name; })) {
      controllers.push_back(&c);
    }
  }
  std::vector<const scenario::ObserverSpec*> observers;
  for (const scenario::ObserverSpec& o : s.observers) {
    if (std::any_of(entries.begin(), entries.end(),
                    [&](const SamplingEntry& e) { return e.observer == o.name; })) {
      observers.push_back(&o);
    }
  }
  DesignSet designs;
  designs.controllers.resize(controllers.size());
  designs.observers.resize(observers.size());
  ParallelFor(controllers.size() + observers.size(), threads, [&](size_t i) {
    if (i < controllers.size()) {
      designs.controllers[i] = DesignController(s.plant, *controllers[i]);
    } else {
      const size_t k = i - controllers.size();
      designs.observers[k] = DesignObserver(s.plant, *observers[k]);
    }
  });
  return designs;
}

// A TS-PDC controller: the largest period its discretised vertices are certified at.
void AnalyseFuzzy(const ControllerDesign& c, SamplingEntry* e) {
  const FuzzyDesignOn& f = *c.fuzzy();
  const fuzzy::SampledPdcLimit limit = fuzzy::FindMaxCertifiedSampleTime(
      *f.ts_model, f.fuzzy.F, kShortestFuzzyPeriod, kLongestPeriod, kFuzzyScanPoints,
      kFuzzyTolerance, FuzzyLmiOptions());
  linear::MaxSampleTime a;
  a.max_stable_sample_time = limit.max_certified_sample_time;
  a.stable_over_scan = limit.certified_over_scan;
  a.method = fmt::format(
      "one quadratic Lyapunov function certifies the PDC on the ZOH-discretised TS vertices "
      "(Tanaka-Wang discrete-time conditions, LMIs re-checked by eigenvalues); {} periods "
      "log-spaced in [{:g}, {:g}] s, then bisection to {:g} relative ({} solves); the "
      "discretised vertices approximate the arm (premises and gravity compensation held over a "
      "period)",
      kFuzzyScanPoints, kShortestFuzzyPeriod, kLongestPeriod, kFuzzyTolerance, limit.solves);
  e->analysis = std::move(a);
  e->certified_scan = limit.scan;
}

// The stability analysis of an entry: the spectral radius of a linear controller (with its
// observer's gain), the vertex LMIs of a TS-PDC.
void Analyse(const DesignSet& designs, const SamplingOptions& o, SamplingEntry* e) {
  const ControllerDesign* c = designs.FindController(e->controller);
  const ObserverDesign* obs = e->observer ? designs.FindObserver(*e->observer) : nullptr;
  if (const auto why = MissingDesign(designs, e->controller, e->observer)) {
    e->skipped = *why;
    return;
  }
  if (c->fuzzy() != nullptr) {
    AnalyseFuzzy(*c, e);
    return;
  }
  if (obs != nullptr && obs->luenberger() == nullptr) {
    e->skipped = "a linear controller with a TS-fuzzy observer: not analysed";
    return;
  }
  linear::SampledLoop loop{c->linearization.sys.A, c->linearization.sys.B, *c->K(), {}, {}};
  if (obs != nullptr) {
    loop.C = obs->linearization.sys.C;
    loop.L = obs->luenberger()->L;
  }
  e->analysis =
      linear::FindMaxStableSampleTime(loop, kShortestPeriod, kLongestPeriod, kScanPoints, o.delay);
}

// The simulation the degradation is measured on, moved to the nonlinear plant.
std::optional<scenario::SimulationSpec> DegradationRun(const scenario::Scenario& s,
                                                       const SamplingEntry& e) {
  for (const scenario::SimulationSpec& sim : s.simulations) {
    if (sim.controller == e.controller && sim.observer == e.observer) {
      scenario::SimulationSpec run = sim;
      run.plant = scenario::PlantKind::kNonlinear;
      run.options.sampling.reset();
      return run;
    }
  }
  return std::nullopt;
}

// The settling time of ||x|| of `spec` sampled at T (continuous without T); nullopt when the
// run does not finish or does not settle.
std::optional<double> SettlingAt(const scenario::Scenario& s, const DesignSet& designs,
                                 const scenario::SimulationSpec& spec, std::optional<double> T,
                                 std::optional<double> delay) {
  scenario::SimulationSpec run = spec;
  if (T) run.options.sampling = sim::Sampling{*T, std::min(delay.value_or(0.0), *T), {}};
  const BuiltLoop loop =
      BuildLoop(s.plant,
                {run.plant, run.mujoco_timestep, designs.FindController(*run.controller),
                 run.observer ? designs.FindObserver(*run.observer) : nullptr},
                nullptr);
  const sim::SimulationResult r = sim::Simulate(loop.View(run.x0, run.xhat0), run.options);
  if (!r.ok() || r.t.size() < 2) return std::nullopt;
  return sim::ComputeMetrics(r, loop.target).norm_settling_time;
}

// The smallest simulated period (up to T*) whose settling time is 10 % beyond the continuous.
void MeasureDegradation(const scenario::Scenario& s, const DesignSet& designs,
                        const SamplingOptions& o, SamplingEntry* e) {
  if (e->skipped || !e->analysis || !e->analysis->max_stable_sample_time) return;
  const auto spec = DegradationRun(s, *e);
  if (!spec) return;
  e->simulation = spec->name;
  e->continuous_settling_time = SettlingAt(s, designs, *spec, std::nullopt, std::nullopt);
  if (!e->continuous_settling_time) return;
  const double limit = 1.1 * *e->continuous_settling_time;
  const auto degraded = [&](double T) {
    const auto settling = SettlingAt(s, designs, *spec, T, o.delay);
    return !settling || *settling > limit;
  };
  const double lower = std::max(kShortestSimulatedPeriod, o.delay.value_or(0.0));
  const double upper = std::min(*e->analysis->max_stable_sample_time, spec->options.t_end);
  if (!(upper > lower)) return;
  e->degraded_10pct_sample_time =
      linear::FindLimit(lower, upper, kSimulatedScanPoints, kSimulatedTolerance, degraded,
                        [](bool is_degraded) { return !is_degraded; })
          .first_loss;
}

}  // namespace

std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& s, const SamplingOptions& o,
                                           DesignSet* designs_out) {
  if (o.delay && !(std::isfinite(*o.delay) && *o.delay >= 0.0 && *o.delay < kLongestPeriod)) {
    throw std::invalid_argument(
        fmt::format("delay: must be in [0, {:g}) s (got {})", kLongestPeriod, *o.delay));
  }
  std::vector<SamplingEntry> entries = Entries(s, o);
  *designs_out = Designs(s, entries, o.threads);
  const DesignSet& designs = *designs_out;
  // A TS-PDC's certificate does not involve its observer: solved once per controller, on the
  // entry without observer (listed first), and copied to its pairs.
  const auto shares_certificate = [&](const SamplingEntry& e) {
    const ControllerDesign* c = designs.FindController(e.controller);
    return e.observer && c != nullptr && c->ok() && c->fuzzy() != nullptr;
  };
  ParallelFor(entries.size(), o.threads, [&](size_t i) {
    if (!shares_certificate(entries[i])) Analyse(designs, o, &entries[i]);
  });
  for (SamplingEntry& e : entries) {
    if (!shares_certificate(e)) continue;
    const auto own = std::find_if(entries.begin(), entries.end(), [&](const SamplingEntry& x) {
      return x.controller == e.controller && !x.observer;
    });
    e.analysis = own->analysis;
    e.certified_scan = own->certified_scan;
    e.skipped = own->skipped;
    if (e.analysis) e.analysis->method += "; the observer is not part of the certificate";
  }
  ParallelFor(entries.size(), o.threads,
              [&](size_t i) { MeasureDegradation(s, designs, o, &entries[i]); });
  return entries;
}

}  // namespace armctl::study
