#include "armctl/study/robustness.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <tuple>

#include "armctl/cluster/archive.hpp"
#include "armctl/demand.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/overloaded.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/strategies.hpp"
#include "messages.hpp"
#include "robot_runs.hpp"

namespace armctl::study {

namespace {

constexpr int kMaxArmSamples = 1'000'000;
constexpr int kMaxSearchRuns = 100'000;

// SplitMix64's finaliser: decorrelates neighbouring (seed, index) pairs.
std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// One draw on [lo, hi]: uniform, or normal about the middle with sigma = width / 6 truncated
// to the interval by rejection (0.27 % of draws; bounded, then the middle).
double Draw(scenario::Distribution distribution, double lo, double hi, std::mt19937_64& rng) {
  if (distribution == scenario::Distribution::kUniform) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  }
  const double mid = 0.5 * (lo + hi);
  if (!(hi > lo)) return mid;
  std::normal_distribution<double> normal(mid, (hi - lo) / 6.0);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double v = normal(rng);
    if (v >= lo && v <= hi) return v;
  }
  return mid;
}

std::vector<const scenario::SimulationSpec*> Selected(const scenario::Scenario& s,
                                                      const RobustnessOptions& o) {
  std::vector<const scenario::SimulationSpec*> out;
  for (const auto& name : o.only) {
    if (s.FindSimulation(name) == nullptr) {
      throw std::invalid_argument(fmt::format("only: no simulation named '{}'", name));
    }
  }
  for (const auto& spec : s.simulations) {
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), spec.name) != o.only.end()) {
      out.push_back(&spec);
    }
  }
  return out;
}

// A run measured for the study: what succeeded (its joint positions settled: RunSucceeded), and
// the metrics that exist.
RobustnessSample Measure(int index, const SimulationRun& run) {
  RobustnessSample out;
  out.index = index;
  out.status = StatusOf(run);
  if (const auto& q = run.result.solver) {
    out.solves_not_optimal = q->steps_at_iteration_limit + q->steps_stalled;
  }
  if (const auto& m = run.metrics) {
    out.settling_time = m->position_settling_time;
    double iae = 0.0;
    for (size_t i = 0; i < m->states.size() / 2; ++i) iae += m->states[i].iae;
    out.iae = iae;
    out.peak_torque = m->peak_torque.maxCoeff();
    out.final_error_norm = m->final_error_norm;
    out.success = RunSucceeded(run);
    if (run.spec != nullptr && run.spec->reference && out.status == RunStatus::kOk) {
      out.tracking_error = m->rms_tracking_error.maxCoeff();
    }
  }
  return out;
}

MetricSummary Summarise(std::vector<double> values) {
  MetricSummary s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto rank = [&](double p) {  // nearest rank: the ceil(p n)-th smallest
    const auto k = static_cast<size_t>(std::ceil(p * static_cast<double>(values.size())));
    return values[std::clamp<size_t>(k, 1, values.size()) - 1];
  };
  s.median = rank(0.5);
  s.p95 = rank(0.95);
  s.max = values.back();
  return s;
}

// How bad a sample is, for the worst-case pick: larger is worse.
std::tuple<int, double, double> Badness(const RobustnessSample& s) {
  if (!s.final_error_norm) return {2, 0.0, 0.0};
  const double error = *s.final_error_norm;
  if (!s.success) return {1, error, 0.0};
  return {0, s.settling_time.value_or(0.0), error};
}

// One run of `spec` on the arm of `values`.
RobustnessSample RunArm(const scenario::Scenario& s, const DesignSet& designs,
                        const scenario::SimulationSpec& spec, const scenario::UncertaintySpec& u,
                        const std::vector<double>& values, int index) {
  if (s.robot) {
    SimulationRun run;
    run.spec = &spec;
    const auto plant = internal::BuildRobotPlant(SampledChain(s.robot->chain, u, values), spec);
    internal::RunOnRobot(designs, *plant, &run);
    return Measure(index, run);
  }
  const LoopRequest request{spec.plant, spec.mujoco_timestep,
                            spec.controller ? designs.FindController(*spec.controller) : nullptr,
                            spec.observer ? designs.FindObserver(*spec.observer) : nullptr};
  // The run's own arm ([simulation.arm] or [plant]) with these values.
  const model::ArmParameters arm = SampledArm(scenario::PlantOf(s, spec), u, values);
  MujocoModelCache mujoco;  // per arm: a compiled model is of one arm
  scenario::SimulationSpec repeatable = spec;
  WithoutMeasuredDelay(&repeatable.options);
  SimulationRun run;
  run.spec = &repeatable;
  RunOn(BuildLoop(arm, request, &mujoco), &run);
  return Measure(index, run);
}

// The samples a worst-case search starts from: the three worst, worst first.
std::vector<RobustnessSample> WorstSamples(const RobustnessEntry& e) {
  std::vector<RobustnessSample> order = e.samples;
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return Badness(a) > Badness(b); });
  order.resize(std::min<size_t>(3, order.size()));
  return order;
}

// Stage 4: the compass search from the worst samples `starts`: each parameter moved by +-step
// (a quarter of its interval at first, clamped to it), the first move that makes the run worse
// taken, the step halved when none does, until it is below 1 % of the interval or the budget
// is spent. Deterministic: the order of moves is fixed.
WorstCase SearchWorstCase(const scenario::Scenario& s, const DesignSet& designs,
                          const scenario::SimulationSpec& spec, const RobustnessStudy& study,
                          const std::vector<RobustnessSample>& starts, int budget) {
  const scenario::UncertaintySpec& u = *study.spec;
  WorstCase best;
  std::optional<RobustnessSample> best_run;
  for (const RobustnessSample& start : starts) {
    if (best.runs >= budget) break;
    std::vector<double> x = study.parameters[static_cast<size_t>(start.index)];
    RobustnessSample here = start;
    double scale = 0.25;
    while (scale >= 0.01 && best.runs < budget) {
      bool moved = false;
      for (size_t j = 0; j < x.size() && !moved && best.runs < budget; ++j) {
        const double width = u.parameters[j].max - u.parameters[j].min;
        if (!(width > 0.0)) continue;
        for (const double sign : {1.0, -1.0}) {
          std::vector<double> y = x;
          y[j] = std::clamp(x[j] + sign * scale * width, u.parameters[j].min, u.parameters[j].max);
          if (y[j] == x[j]) continue;
          const RobustnessSample r = RunArm(s, designs, spec, u, y, -1);
          ++best.runs;
          if (Badness(r) > Badness(here)) {
            x = std::move(y);
            here = r;
            moved = true;
            break;
          }
          if (best.runs >= budget) break;
        }
      }
      if (!moved) scale *= 0.5;
    }
    if (!best_run || Badness(here) > Badness(*best_run)) {
      best_run = here;
      best.parameters = x;
    }
  }
  if (best_run) {
    best.status = best_run->status;
    best.success = best_run->success;
    best.settling_time = best_run->settling_time;
    best.final_error_norm = best_run->final_error_norm;
  }
  return best;
}

// Stage 5: certified robust stability of one run's state-feedback loop on every arm of the
// box about the run's arm (the controller compensates the design arm's gravity, [plant]).
RobustCertificate CertifyRobust(const scenario::Scenario& s, const DesignSet& designs,
                                const scenario::SimulationSpec& spec) {
  RobustCertificate out;
  const ControllerDesign* c = spec.controller ? designs.FindController(*spec.controller) : nullptr;
  if (c == nullptr) {
    out.reason = "no controller runs";
    return out;
  }
  if (s.robot) {
    out.reason =
        "the robust certificate is of the 2-link arm's polytopic model: a [robot]'s arms are "
        "sampled only";
    return out;
  }
  if (spec.observer) {
    out.reason = "an observer runs: only state-feedback loops are certified";
    return out;
  }
  if (c->sample_time || spec.options.sampling) {
    out.reason = "a sampled controller: the certificate is of continuous-time loops";
    return out;
  }
  if (!c->ok()) {
    out.reason = "no design: " + c->message();
    return out;
  }
  // Which laws have a certificate over the box: linear feedback about upright and a PDC (one P
  // for every arm of the box). PD plus gravity compensates the nominal arm's gravity: on another
  // arm its equilibrium moves away from the target, so no region about the target exists.
  const ControlLaw law = c->law();
  const std::optional<std::string> why_not = std::visit(
      Overloaded{[](const AffineLaw& l) -> std::optional<std::string> {
                   if (l.x0.isZero()) return std::nullopt;
                   return "designed away from upright: certified about upright only";
                 },
                 [](const PdGravityLaw&) -> std::optional<std::string> {
                   return "PD plus gravity compensates the nominal arm's gravity: on another arm "
                          "the equilibrium moves off the target, so no region about it is "
                          "certified";
                 },
                 [](const PdcLaw&) -> std::optional<std::string> { return std::nullopt; },
                 [](const TrackingLawOf&) -> std::optional<std::string> {
                   return "a model-based tracking law: no certificate (its degradation is "
                          "measured by the sampled arms' runs)";
                 },
                 [](const MpcLaw&) -> std::optional<std::string> {
                   return "an MPC: no certificate yet (its degradation is measured by the "
                          "sampled arms' runs)";
                 }},
      law);
  if (why_not) {
    out.reason = *why_not;
    return out;
  }
  const auto t0 = std::chrono::steady_clock::now();
  out.analysed = true;
  out.box = CertifiedBox(s, c->validity_box());  // the regions study's box
  roa::ArmLimits limits;
  limits.box = out.box;
  limits.torque_limit = spec.options.torque_limit;
  limits.velocity_limit = spec.options.velocity_limit;
  roa::Certificate cert;
  try {
    fuzzy::ArmRanges ranges = scenario::RangesOf(scenario::PlantOf(s, spec), *s.uncertainty);
    ranges.nominal = s.plant;  // the arm whose gravity the PDC compensates
    cert = std::visit(
        Overloaded{[&](const AffineLaw& l) {
                     const fuzzy::UncertainArmModel arm(ranges, out.box,
                                                        fuzzy::GravityCompensation::kNone);
                     return roa::CertifyRobustStateFeedback(arm, *l.K, limits, {});
                   },
                   [&](const PdGravityLaw&) -> roa::Certificate {
                     armctl::internal::DemandFailed(__FILE__, __LINE__, "PdGravityLaw",
                                                    "refused above: no robust certificate");
                   },
                   [&](const PdcLaw& l) {
                     const FuzzyDesignOn& f = *l.design;
                     const fuzzy::UncertainArmModel arm(ranges, f.ts_model->box(),
                                                        fuzzy::GravityCompensation::kNominal);
                     return roa::CertifyRobustPdc(*f.ts_model, f.fuzzy.F, arm, limits,
                                                  FuzzyLmiOptions());
                   },
                   [&](const TrackingLawOf&) -> roa::Certificate {
                     armctl::internal::DemandFailed(__FILE__, __LINE__, "TrackingLawOf",
                                                    "refused above: no robust certificate");
                   },
                   [&](const MpcLaw&) -> roa::Certificate {
                     armctl::internal::DemandFailed(__FILE__, __LINE__, "MpcLaw",
                                                    "refused above: no robust certificate");
                   }},
        law);
  } catch (const std::invalid_argument& e) {
    cert.message = e.what();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.certified = cert.ok();
  if (cert.ok()) {
    out.found = std::move(cert);
  } else {
    out.reason = cert.message.empty() ? "no common Lyapunov matrix found" : cert.message;
  }
  return out;
}

// Stage 3: the entry's success count, metric distributions and worst sample.
void Reduce(RobustnessEntry* e) {
  std::vector<double> settling, iae, peak, tracking;
  for (const RobustnessSample& s : e->samples) {
    if (s.tracking_error) tracking.push_back(*s.tracking_error);
    e->succeeded += s.success;
    e->runs_not_optimal += s.solves_not_optimal > 0;
    // The statistics are of the arms that succeeded: a run that settled late on an arm where
    // it never converged says nothing of how the strategy performs where it works.
    if (s.success) {
      if (s.settling_time) settling.push_back(*s.settling_time);
      if (s.iae) iae.push_back(*s.iae);
      if (s.peak_torque) peak.push_back(*s.peak_torque);
    }
    if (e->worst < 0 || Badness(s) > Badness(e->samples[static_cast<size_t>(e->worst)])) {
      e->worst = s.index;
    }
  }
  e->settling_time = Summarise(std::move(settling));
  e->iae = Summarise(std::move(iae));
  e->peak_torque = Summarise(std::move(peak));
  e->tracking_error = Summarise(std::move(tracking));
}

// Stage 2: every (simulation, arm) run of this rank's share, each into its own slot; the
// root then holds every run.
void RunSamples(const scenario::Scenario& s, const DesignSet& designs,
                const std::vector<const scenario::SimulationSpec*>& selected, unsigned threads,
                const cluster::Cluster& cluster, RobustnessStudy* study) {
  const size_t n = static_cast<size_t>(study->samples);
  const size_t jobs = selected.size() * n;
  const auto slot = [&](size_t job) -> RobustnessSample* {
    RobustnessEntry& e = study->entries[job / n];
    return e.skipped ? nullptr : &e.samples[job % n];
  };
  const std::vector<size_t> mine = cluster::JobsOf(jobs, cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(mine.size(), threads, [&](size_t j) {
      const size_t job = mine[j];
      if (RobustnessSample* out = slot(job)) {
        *out = RunArm(s, designs, *selected[job / n], *study->spec, study->parameters[job % n],
                      static_cast<int>(job % n));
      }
    });
  });
  cluster::GatherShares(cluster, [&](int rank, auto&& archive) {
    for (const size_t job : cluster::JobsOf(jobs, rank, cluster.size())) {
      if (RobustnessSample* sample = slot(job)) archive(*sample);
    }
  });
}

// Stage 4 for every entry with samples, the entries shared over the ranks: the root sends
// each entry's worst samples, every rank searches from those of its entries.
void SearchWorstCases(const scenario::Scenario& s, const DesignSet& designs,
                      const std::vector<const scenario::SimulationSpec*>& selected,
                      const RobustnessOptions& o, const cluster::Cluster& cluster,
                      RobustnessStudy* study) {
  std::vector<std::vector<RobustnessSample>> starts(study->entries.size());
  if (cluster.root()) {
    for (size_t k = 0; k < starts.size(); ++k) starts[k] = WorstSamples(study->entries[k]);
  }
  if (cluster.size() > 1) {
    std::string bytes = cluster::Pack(starts);
    cluster.Broadcast(&bytes);
    cluster::Unpack(bytes, starts);
  }
  std::vector<std::optional<WorstCase>> found(starts.size());
  const std::vector<size_t> mine = cluster::JobsOf(starts.size(), cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(mine.size(), o.threads, [&](size_t j) {
      const size_t k = mine[j];
      if (study->entries[k].skipped || starts[k].empty()) return;
      found[k] = SearchWorstCase(s, designs, *selected[k], *study, starts[k], o.worst_case_runs);
    });
  });
  cluster::GatherJobs(cluster, &found);
  for (size_t k = 0; k < found.size(); ++k) study->entries[k].worst_case = std::move(found[k]);
}

// Stage 5: the certificate of each distinct loop, the loops shared over the ranks. Simulations
// that run the same controller on the same arm with the same limits share one LMI problem (the
// thesis runs a controller up to six times).
void CertifyLoops(const scenario::Scenario& s, const DesignSet& designs,
                  const std::vector<const scenario::SimulationSpec*>& selected, unsigned threads,
                  const cluster::Cluster& cluster, RobustnessStudy* study) {
  const auto same_loop = [&](size_t a, size_t b) {
    const scenario::SimulationSpec &x = *selected[a], &y = *selected[b];
    return x.controller == y.controller && x.observer.has_value() == y.observer.has_value() &&
           x.options.sampling.has_value() == y.options.sampling.has_value() &&
           &scenario::PlantOf(s, x) == &scenario::PlantOf(s, y) &&
           x.options.torque_limit == y.options.torque_limit &&
           x.options.velocity_limit == y.options.velocity_limit;
  };
  std::vector<size_t> first(selected.size());
  for (size_t k = 0; k < selected.size(); ++k) {
    first[k] = k;
    for (size_t j = 0; j < k; ++j) {
      if (!study->entries[j].skipped && same_loop(j, k)) {
        first[k] = j;
        break;
      }
    }
  }
  std::vector<std::optional<RobustCertificate>> found(selected.size());
  const std::vector<size_t> mine = cluster::JobsOf(selected.size(), cluster);
  cluster::Phase(cluster, [&] {
    ParallelFor(mine.size(), threads, [&](size_t j) {
      const size_t k = mine[j];
      if (!study->entries[k].skipped && first[k] == k) {
        found[k] = CertifyRobust(s, designs, *selected[k]);
      }
    });
  });
  cluster::GatherJobs(cluster, &found);
  for (size_t k = 0; k < selected.size(); ++k) {
    if (!study->entries[k].skipped) study->entries[k].certificate = found[first[k]];
  }
}

}  // namespace

std::string OutcomeText(RunStatus status, bool success, const std::optional<double>& settling_time,
                        const std::optional<double>& final_error_norm) {
  if (!final_error_norm) return ToString(status);
  if (success && settling_time) return fmt::format("settles at {:.3f} s", *settling_time);
  return fmt::format("ends {:.3g} away", *final_error_norm);
}

std::string OutcomeText(const SimulationRun& run) {
  return OutcomeText(
      StatusOf(run), RunSucceeded(run),
      run.metrics ? run.metrics->position_settling_time : std::nullopt,
      run.metrics ? std::optional<double>(run.metrics->final_error_norm) : std::nullopt);
}

std::string CertificateText(const RobustCertificate& c) {
  if (!c.analysed) return "not analysed: " + c.reason;
  if (!c.found) return "not certified: " + c.reason;
  return fmt::format("certified on every arm (region volume {:.3g})", c.found->Volume());
}

std::vector<double> SampleParameters(const scenario::UncertaintySpec& spec, std::uint64_t seed,
                                     int index) {
  std::mt19937_64 rng(Mix(seed ^ Mix(static_cast<std::uint64_t>(index))));
  std::vector<double> values;
  values.reserve(spec.parameters.size());
  for (const scenario::UncertainParameter& p : spec.parameters) {
    values.push_back(Draw(spec.distribution, p.min, p.max, rng));
  }
  return values;
}

model::ArmParameters SampledArm(const model::ArmParameters& nominal,
                                const scenario::UncertaintySpec& spec,
                                const std::vector<double>& values) {
  model::ArmParameters arm = nominal;
  double payload = 0.0;
  model::BaseParameters base = model::BaseParameters::Zero();
  bool by_base = false;
  for (size_t k = 0; k < spec.parameters.size(); ++k) {
    const std::string& name = spec.parameters[k].name;
    if (name == "payload") {
      payload = values[k];
      continue;
    }
    for (const model::ParameterField& field : model::ArmParameterFields()) {
      if (field.name == name) arm.*field.member = values[k];
    }
    for (int i = 0; i < 5; ++i) {  // J1 .. mg2: the arm by its base parameters
      if (model::BaseParameterInfos()[static_cast<size_t>(i)].name == name) {
        if (!by_base) base = model::BaseOf(nominal);
        base(i) = values[k];
        by_base = true;
      }
    }
  }
  if (by_base) {
    base(5) = arm.d1;
    base(6) = arm.d2;
    std::string why;
    const auto realized = model::Realize(base, arm, &why);
    // The scenario checked every corner of the box; the realisation's constraints are not all
    // convex, so an interior point may still have no arm: the box is then too wide.
    if (!realized) {
      throw std::invalid_argument(
          "uncertainty: a sampled set of base parameters has no physical "
          "arm (" +
          why + "): narrow the box");
    }
    arm = *realized;
  }
  return model::WithPayload(arm, payload);
}

model::SerialChain SampledChain(const model::SerialChain& nominal,
                                const scenario::UncertaintySpec& spec,
                                const std::vector<double>& values) {
  ARMCTL_DEMAND(values.size() == spec.parameters.size(), "a value per uncertain parameter");
  model::SerialChain arm = nominal;
  double payload = 0.0;
  for (size_t k = 0; k < spec.parameters.size(); ++k) {
    const scenario::UncertainParameter& p = spec.parameters[k];
    if (p.name == "payload") {
      payload = values[k];
      continue;
    }
    ARMCTL_DEMAND(p.index >= 1 && p.index <= arm.dof(), "a [robot]'s link or joint parameter");
    const size_t i = static_cast<size_t>(p.index - 1);
    model::LinkInertia& link = arm.joints[i].inertia;
    const model::LinkInertia& was = nominal.joints[i].inertia;
    if (p.name.ends_with(".mass")) {
      link.mass = values[k];
      link.inertia = was.inertia * (values[k] / was.mass);
    } else if (p.name.ends_with(".com")) {
      link.com = was.com * (values[k] / was.com.norm());
    } else {
      ARMCTL_DEMAND(p.name.ends_with(".damping"), "linkK.mass, linkK.com or jointK.damping");
      arm.joints[i].damping = values[k];
    }
  }
  arm.tip = model::TipPoint(nominal);  // the payload where the nominal arm holds it
  return model::WithPayload(arm, payload);
}

RobustnessStudy AnalyseRobustness(const scenario::Scenario& s, const DesignSet& designs,
                                  const RobustnessOptions& o, const cluster::Cluster& cluster) {
  if (!s.uncertainty) {
    throw std::invalid_argument("the scenario has no [uncertainty] table: nothing to sample");
  }
  RobustnessStudy study;
  study.spec = &*s.uncertainty;
  study.samples = o.samples.value_or(s.uncertainty->samples);
  study.seed = o.seed.value_or(s.uncertainty->seed);
  if (!(study.samples >= 1 && study.samples <= kMaxArmSamples)) {
    throw std::invalid_argument(
        fmt::format("samples: must be in [1, {}] (got {})", kMaxArmSamples, study.samples));
  }
  if (!(o.worst_case_runs >= 0 && o.worst_case_runs <= kMaxSearchRuns)) {
    throw std::invalid_argument(fmt::format("worst-case runs: must be in [0, {}] (got {})",
                                            kMaxSearchRuns, o.worst_case_runs));
  }
  const std::vector<const scenario::SimulationSpec*> selected = Selected(s, o);
  if (selected.empty()) {
    throw std::invalid_argument(
        "simulation: the scenario has none to run: the study runs each [[simulation]] on the "
        "sampled arms");
  }
  // Stage 1: the sampled values, one set per sample index.
  for (int i = 0; i < study.samples; ++i) {
    study.parameters.push_back(SampleParameters(*study.spec, study.seed, i));
  }
  // The entries, each with a slot per sample (a skipped one has none); stage 2 fills them.
  study.entries.resize(selected.size());
  for (size_t k = 0; k < selected.size(); ++k) {
    RobustnessEntry& e = study.entries[k];
    e.simulation = selected[k]->name;
    // A natural response has no target of its own (its final sample stands in for one), so
    // it cannot succeed or fail at regulating: it is not sampled.
    e.skipped = selected[k]->controller
                    ? MissingDesign(designs, selected[k]->controller, selected[k]->observer)
                    : std::optional<std::string>(
                          "a natural response (no controller): nothing to regulate, so no "
                          "success to count");
    if (!e.skipped) e.samples.resize(static_cast<size_t>(study.samples));
  }
  const auto t0 = std::chrono::steady_clock::now();
  RunSamples(s, designs, selected, o.threads, cluster, &study);
  study.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cluster.root()) {
    for (RobustnessEntry& e : study.entries) Reduce(&e);
  }
  if (o.worst_case_runs > 0) SearchWorstCases(s, designs, selected, o, cluster, &study);
  if (o.certify) CertifyLoops(s, designs, selected, o.threads, cluster, &study);
  return study;
}

std::string RobustnessCsv(const RobustnessStudy& study) {
  std::string out = "simulation,sample";
  for (const auto& p : study.spec->parameters) out += "," + p.name;
  out += ",status,success,settling_time,iae,peak_torque,final_error_norm\n";
  const auto opt = [](const std::optional<double>& v) {
    return v ? fmt::format("{}", *v) : std::string();
  };
  for (const RobustnessEntry& e : study.entries) {
    for (const RobustnessSample& s : e.samples) {
      out += fmt::format("{},{}", e.simulation, s.index);
      for (const double v : study.parameters[static_cast<size_t>(s.index)]) {
        out += fmt::format(",{}", v);
      }
      out += fmt::format(",{},{},{},{},{},{}\n", ToString(s.status), s.success ? 1 : 0,
                         opt(s.settling_time), opt(s.iae), opt(s.peak_torque),
                         opt(s.final_error_norm));
    }
  }
  return out;
}

}  // namespace armctl::study
