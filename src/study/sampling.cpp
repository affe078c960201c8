#include "armctl/study/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "armctl/demand.hpp"
#include "armctl/fuzzy/sampled_pdc.hpp"
#include "armctl/linear/limit_scan.hpp"
#include "armctl/sim/metrics.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "robot_runs.hpp"

namespace armctl::study {

namespace {

// The periods the spectral radius is scanned over, s.
constexpr double kShortestPeriod = 1e-5;
constexpr double kLongestPeriod = 1.0;
constexpr int kScanPoints = 60;
// The degradation is simulated from this period up, and from T* / kSimulatedSpan (shorter ones
// cost up to 1e4 restarts a second and change nothing a 10 % criterion sees: the sampled run
// converges to the continuous one at first order in T).
constexpr double kShortestSimulatedPeriod = 1e-4;
constexpr double kSimulatedSpan = 100.0;
constexpr int kSimulatedScanPoints = 12;
constexpr double kSimulatedTolerance = 2e-3;
// The TS-PDC vertex LMIs cost a solve per period: a coarser scan, bisection to 1e-3.
constexpr double kShortestFuzzyPeriod = 1e-4;
constexpr int kFuzzyScanPoints = 10;
constexpr double kFuzzyTolerance = 1e-3;

// The entries asked for: every selected controller, then each pair a simulation runs. `only`
// names a controller (its entry and its pairs) or a pair as the entries name it ("c+o").
std::vector<SamplingEntry> Entries(const scenario::Scenario& s, const SamplingOptions& o) {
  std::vector<SamplingEntry> all;
  for (const scenario::ControllerSpec& c : s.controllers) {
    const auto entry = [&](std::string name, std::optional<std::string> observer) {
      SamplingEntry e;
      e.name = std::move(name);
      e.controller = c.name;
      e.observer = std::move(observer);
      return e;
    };
    all.push_back(entry(c.name, std::nullopt));
    std::vector<std::string> observers;
    for (const scenario::SimulationSpec& sim : s.simulations) {
      if (sim.controller == c.name && sim.observer &&
          std::find(observers.begin(), observers.end(), *sim.observer) == observers.end()) {
        observers.push_back(*sim.observer);
        all.push_back(entry(StrategyName(c.name, sim.observer), *sim.observer));
      }
    }
  }
  const auto named = [](const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
  };
  for (const auto& name : o.only) {
    if (std::none_of(all.begin(), all.end(), [&](const SamplingEntry& e) {
          return e.controller == name || e.name == name;
        })) {
      throw std::invalid_argument(fmt::format(
          "no controller or controller+observer pair named '{}' (the pairs are those the "
          "simulations run)",
          name));
    }
  }
  std::vector<SamplingEntry> entries;
  for (SamplingEntry& e : all) {
    if (o.only.empty() || named(o.only, e.controller) || named(o.only, e.name)) {
      entries.push_back(std::move(e));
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
      designs.controllers[i] = DesignController(s, *controllers[i]);
    } else {
      designs.observers[i - controllers.size()] =
          DesignObserver(s, *observers[i - controllers.size()]);
    }
  });
  return designs;
}

// A TS-PDC controller: the largest period its discretised vertices are certified at.
void AnalysePdc(const FuzzyDesignOn& f, SamplingEntry* e) {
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

// A direct discrete design's loop at its own period T: the radius (or the certificate) there.
linear::MaxSampleTime AtDesignPeriod(double T, bool stable, const char* what) {
  linear::MaxSampleTime a;
  if (stable) a.max_stable_sample_time = T;
  a.method = fmt::format(
      "a direct discrete design at T = {:g} s: {} at that period alone (the gains are for it; "
      "no other period is analysed)",
      T, what);
  return a;
}

// The stability analysis of a loop: the spectral radius of a linear controller (with its
// observer's gain), the vertex LMIs of a TS-PDC.
void AnalyseLoop(const ControllerDesign* c, const ObserverDesign* obs, std::optional<double> delay,
                 SamplingEntry* e) {
  e->design_sample_time = DesignPeriod(*c, obs);
  const std::optional<double>& T = e->design_sample_time;
  // A polytopic gain set: its vertex LMIs; a linear gain (the law's own, or its
  // linearisation): the sampled loop's spectral radius.
  if (const FuzzyDesignOn* f = c->pdc()) {
    // The vertex LMIs certify the PDC's state-feedback loop: a pair's T* would ignore its
    // observer, so a pair has none (the controller's own entry has the PDC's).
    if (obs != nullptr) {
      e->skipped =
          "a PDC with an observer: the vertex LMIs certify the state-feedback loop alone, so the "
          "pair has no T* (see the controller's own entry)";
      return;
    }
    if (!T) {
      AnalysePdc(*f, e);
      return;
    }
    const bool certified =
        fuzzy::CertifySampledPdc(*f->ts_model, f->fuzzy.F, *T, FuzzyLmiOptions()).ok();
    e->analysis =
        AtDesignPeriod(*T, certified, "the discrete vertex LMIs (Tanaka-Wang, no decay radius)");
    e->certified_scan = {{*T, certified}};
    return;
  }
  if (c->has_own_state()) {
    e->skipped =
        "a law with a state of its own (an integral action, adaptive estimates): the sampled-loop "
        "analysis is of static state feedback";
    return;
  }
  ARMCTL_DEMAND(c->K() != nullptr, fmt::format("controller '{}': no linear gain", c->name));
  const LuenbergerLaw* luenberger = nullptr;
  ObserverLaw observer_law;
  if (obs != nullptr) {
    observer_law = obs->law();
    luenberger = std::get_if<LuenbergerLaw>(&observer_law);
    if (luenberger == nullptr) {
      e->skipped = "a linear controller with a TS-fuzzy observer: not analysed";
      return;
    }
  }
  linear::SampledLoop loop{c->linearization.sys.A, c->linearization.sys.B, *c->K(), {}, {}, {}};
  if (luenberger != nullptr) {
    loop.C = obs->linearization.sys.C;
    loop.L = *luenberger->L;
    if (obs->sample_time) loop.discrete_observer = obs->form;
  }
  if (T) {
    // The exact sampled loop holds a delay of at most one period (linear/sampled_loop.hpp).
    if (delay && *delay > *T) {
      e->skipped = fmt::format(
          "a discrete design at {:g} s: the delay {:g} s is longer than its period, which the "
          "sampled-loop analysis does not cover (at most one period)",
          *T, *delay);
      return;
    }
    const double radius = linear::SampledSpectralRadius(loop, *T, delay.value_or(0.0));
    e->analysis = AtDesignPeriod(*T, radius < 1.0, "the spectral radius of the exact sampled loop");
    e->analysis->scan = {{*T, radius}};
    return;
  }
  e->analysis =
      linear::FindMaxStableSampleTime(loop, kShortestPeriod, kLongestPeriod, kScanPoints, delay);
}

// The stability analysis of an entry, once its designs are known to exist.
void Analyse(const DesignSet& designs, const SamplingOptions& o, SamplingEntry* e) {
  if (const auto why = MissingDesign(designs, e->controller, e->observer)) {
    e->skipped = *why;
    return;
  }
  AnalyseLoop(designs.FindController(e->controller),
              e->observer ? designs.FindObserver(*e->observer) : nullptr, o.delay, e);
}

// The simulation the degradation is measured on, moved to the nonlinear plant.
std::optional<scenario::SimulationSpec> DegradationRun(const scenario::Scenario& s,
                                                       const SamplingEntry& e) {
  for (const scenario::SimulationSpec& sim : s.simulations) {
    if (sim.controller == e.controller && sim.observer == e.observer) {
      scenario::SimulationSpec run = sim;
      run.plant = scenario::PlantKind::kNonlinear;
      run.options.DropSampling();  // SettlingAt samples it again, without the rate limit
      return run;
    }
  }
  return std::nullopt;
}

// The settling time of the joint positions of `spec` sampled at T (continuous without T); nullopt
// when the run does not finish or does not settle.
std::optional<double> SettlingAt(const scenario::Scenario& s, const DesignSet& designs,
                                 const scenario::SimulationSpec& spec, std::optional<double> T,
                                 std::optional<double> delay) {
  scenario::SimulationSpec run = spec;
  if (T) run.options.sampling = sim::Sampling{*T, std::min(delay.value_or(0.0), *T), {}};
  if (s.robot) {  // the chain's own plant, its digital controller with the delay
    SimulationRun measured;
    measured.spec = &run;
    internal::RunOnRobot(designs, *internal::BuildRobotPlant(s, run), &measured);
    if (!Finished(measured) || !measured.metrics) return std::nullopt;
    return measured.metrics->position_settling_time;
  }
  const BuiltLoop loop =
      BuildLoop(scenario::PlantOf(s, spec),
                {run.plant, run.mujoco_timestep, designs.FindController(*run.controller),
                 run.observer ? designs.FindObserver(*run.observer) : nullptr},
                nullptr);
  const sim::SimulationResult r = sim::Simulate(loop.View(run.x0, run.xhat0), run.options);
  if (!r.ok() || r.t.size() < 2) return std::nullopt;
  const std::optional<Eigen::VectorXd> target =
      loop.target ? std::optional<Eigen::VectorXd>(*loop.target) : std::nullopt;
  return sim::ComputeMetrics(r, target).position_settling_time;
}

// The smallest simulated period (up to T*) whose settling time is 10 % beyond the continuous.
void MeasureDegradation(const scenario::Scenario& s, const DesignSet& designs,
                        const SamplingOptions& o, SamplingEntry* e) {
  if (e->skipped || !e->analysis || !e->analysis->max_stable_sample_time || e->design_sample_time) {
    return;
  }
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
  const double upper = std::min(*e->analysis->max_stable_sample_time, spec->options.t_end);
  const double lower =
      std::max({kShortestSimulatedPeriod, upper / kSimulatedSpan, o.delay.value_or(0.0)});
  if (!(upper > lower)) return;
  e->degraded_10pct_sample_time =
      linear::FindLimit(lower, upper, kSimulatedScanPoints, kSimulatedTolerance, degraded,
                        [](bool is_degraded) { return !is_degraded; })
          .first_loss;
}

}  // namespace

namespace {

// Two simulations that make the same run (the scenario may repeat one for another figure).
bool SameRun(const scenario::SimulationSpec& a, const scenario::SimulationSpec& b) {
  const sim::SimulationOptions &x = a.options, &y = b.options;
  return a.plant == b.plant && a.controller == b.controller && a.observer == b.observer &&
         a.x0 == b.x0 && a.xhat0 == b.xhat0 && x.t_end == y.t_end &&
         x.velocity_limit == y.velocity_limit && x.torque_limit == y.torque_limit &&
         x.rate_limit == y.rate_limit && x.integrator == y.integrator && x.dt == y.dt &&
         x.rel_tol == y.rel_tol && x.abs_tol == y.abs_tol && x.output_dt == y.output_dt;
}

}  // namespace

std::vector<PeriodStudy> RunAtSamplePeriods(const scenario::Scenario& s, const DesignSet& designs,
                                            const std::vector<double>& periods, unsigned threads) {
  scenario::RequireTwoLinkArm(s, "the runs at sample periods");
  const auto discrete = [&](const scenario::SimulationSpec& spec) {
    const scenario::ControllerSpec* c = s.FindController(*spec.controller);
    const scenario::ObserverSpec* o = spec.observer ? s.FindObserver(*spec.observer) : nullptr;
    return c->sample_time || (o != nullptr && o->sample_time);
  };
  // The runs: each simulation on its own plant (MuJoCo's moved to the analytic one), its own
  // sampling dropped, each distinct run once.
  std::vector<scenario::SimulationSpec> distinct;
  for (const scenario::SimulationSpec& spec : s.simulations) {
    if (!spec.controller || discrete(spec)) continue;
    scenario::SimulationSpec run = spec;
    if (run.plant == scenario::PlantKind::kMujoco) run.plant = scenario::PlantKind::kNonlinear;
    run.options.DropSampling();
    if (std::none_of(distinct.begin(), distinct.end(),
                     [&](const scenario::SimulationSpec& d) { return SameRun(d, run); })) {
      distinct.push_back(std::move(run));
    }
  }
  // Every variant of every run in one parallel batch: continuous first, then by period.
  scenario::Scenario variants = s;
  variants.simulations.clear();
  std::vector<PeriodStudy> out;
  for (scenario::SimulationSpec& run : distinct) {
    out.push_back({run.name, StrategyName(*run.controller, run.observer), run.plant, {}, {}});
    variants.simulations.push_back(run);
    for (const double T : periods) {
      run.options.sampling = sim::Sampling{T, 0.0, {}};
      variants.simulations.push_back(run);
    }
  }
  const std::vector<SimulationRun> runs = RunSimulations(variants, designs, {}, threads);
  const auto summarise = [](const SimulationRun& run) {
    PeriodRun p;
    if (run.spec->options.sampling) p.sample_time = run.spec->options.sampling->sample_time;
    p.status = StatusOf(run);
    if (run.metrics) {
      p.settling_time = run.metrics->position_settling_time;
      p.peak_torque = run.metrics->peak_torque.maxCoeff();
    }
    return p;
  };
  const size_t per = periods.size() + 1;
  for (size_t i = 0; i < out.size(); ++i) {
    out[i].continuous = summarise(runs[i * per]);
    for (size_t k = 1; k < per; ++k) out[i].sampled.push_back(summarise(runs[i * per + k]));
  }
  return out;
}

namespace {

void RequireDelay(const SamplingOptions& o) {
  if (o.delay && !(std::isfinite(*o.delay) && *o.delay >= 0.0 && *o.delay < kLongestPeriod)) {
    throw std::invalid_argument(
        fmt::format("delay: must be in [0, {:g}) s (got {})", kLongestPeriod, *o.delay));
  }
}

// The analyses and degradations of the entries, from designs that hold every one they need.
void AnalyseEntries(const scenario::Scenario& s, const SamplingOptions& o, const DesignSet& designs,
                    std::vector<SamplingEntry>* entries_out) {
  std::vector<SamplingEntry>& entries = *entries_out;
  ParallelFor(entries.size(), o.threads, [&](size_t i) { Analyse(designs, o, &entries[i]); });
  ParallelFor(entries.size(), o.threads,
              [&](size_t i) { MeasureDegradation(s, designs, o, &entries[i]); });
}

}  // namespace

std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& s, const SamplingOptions& o,
                                           DesignSet* designs_out) {
  RequireDelay(o);
  std::vector<SamplingEntry> entries = Entries(s, o);
  *designs_out = Designs(s, entries, o.threads);
  AnalyseEntries(s, o, *designs_out, &entries);
  return entries;
}

std::vector<SamplingEntry> AnalyseSampling(const scenario::Scenario& s, const SamplingOptions& o,
                                           const DesignSet& designs) {
  RequireDelay(o);
  std::vector<SamplingEntry> entries = Entries(s, o);
  AnalyseEntries(s, o, designs, &entries);
  return entries;
}

SamplingEntry AnalyseStability(const ControllerDesign& controller, const ObserverDesign* observer,
                               std::optional<double> delay) {
  ARMCTL_DEMAND(controller.ok() && (observer == nullptr || observer->ok()),
                "AnalyseStability: a design failed");
  SamplingEntry e;
  e.controller = controller.name;
  if (observer != nullptr) e.observer = observer->name;
  e.name = StrategyName(controller.name, e.observer);
  AnalyseLoop(&controller, observer, delay, &e);
  return e;
}

}  // namespace armctl::study
