#include "armctl/report/verdict.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "armctl/io/json.hpp"
#include "armctl/overloaded.hpp"
#include "axis_order.hpp"

namespace armctl::report {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Values = std::vector<std::optional<double>>;

// An axis and how each strategy scores on it (nullopt: no value).
struct Candidate {
  Axis axis;
  std::function<std::optional<double>(size_t strategy)> value;
};

using internal::Better;
using internal::Tie;

// --- Stage 1: the axes the scenario computed, and every strategy's value on each. ----------

// Performance and effort, from the common-start runs: the worst over the initial states.
void AddRunAxes(const study::CommonStartRuns& st, std::vector<Candidate>* out) {
  const size_t starts = st.initial_states.size();
  if (starts == 0) return;
  // The worst of f over a strategy's runs; a run that did not finish counts as +infinity, a
  // strategy whose design failed has no value.
  const auto worst = [&st, starts](const std::function<double(const study::SimulationRun&)>& f) {
    return [&st, starts, f](size_t i) -> std::optional<double> {
      double w = -kInf;
      for (size_t k = 0; k < starts; ++k) {
        const study::SimulationRun& run = st.At(i, k);
        if (run.skipped) return std::nullopt;
        w = std::max(w, study::Finished(run) && run.metrics ? f(run) : kInf);
      }
      return w;
    };
  };
  const std::string over =
      fmt::format("the largest over the {} common initial state{} (nonlinear model, {:g} s)",
                  starts, starts == 1 ? "" : "s", st.t_end);
  out->push_back({{"settling_time", "performance", "settling time", "s",
                   "time for every joint position to stay within 2 % of its initial error "
                   "(at least 1e-3 rad; sim/metrics.hpp: position settling time); " +
                       over + "; a run that does not settle counts as infinitely slow"},
                  worst([](const study::SimulationRun& r) {
                    return r.metrics->position_settling_time.value_or(kInf);
                  })});
  const Eigen::Index joints = st.initial_states.front().size() / 2;
  out->push_back({{"iae", "performance", "IAE", "rad s",
                   fmt::format("integral of {} (the joints' errors from the operating point); ",
                               joints == 2 ? "|q1| + |q2|" : "|q1| + ... + |qn|") +
                       over},
                  worst([joints](const study::SimulationRun& r) {
                    double iae = 0.0;
                    for (Eigen::Index j = 0; j < joints; ++j) {
                      iae += r.metrics->states[static_cast<size_t>(j)].iae;
                    }
                    return iae;
                  })});
  out->push_back(
      {{"peak_torque", "effort", "peak torque", "N m", "largest |u_i| of any joint; " + over},
       worst([](const study::SimulationRun& r) { return r.metrics->peak_torque.maxCoeff(); })});
  out->push_back(
      {{"control_energy", "effort", "control energy", "N^2 m^2 s", "integral of u' u; " + over},
       worst([](const study::SimulationRun& r) { return r.metrics->control_energy; })});
}

const study::RoaEntry* FindRegion(const std::vector<study::RoaEntry>& regions,
                                  const std::string& name) {
  for (const auto& e : regions) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

void AddRegionAxes(const std::vector<study::Strategy>& strategies,
                   const std::vector<study::RoaEntry>& regions, std::vector<Candidate>* out) {
  const auto region = [&](size_t i) { return FindRegion(regions, strategies[i].name); };
  out->push_back(
      {{"certified_volume", "region of attraction", "certified volume", "rad^2 rad^2/s^2",
        "volume of the largest certified invariant ellipsoid in which V = x' P x "
        "provably decreases (0 when nothing is certified); only state feedback is "
        "certified, so an observer-based pair has no value",
        true},
       [region](size_t i) -> std::optional<double> {
         const study::RoaEntry* e = region(i);
         if (e == nullptr || e->observer) return std::nullopt;
         return e->certified ? e->certified->Volume() : 0.0;
       }});
  out->push_back({{"measured_fraction", "region of attraction", "measured fraction", "%",
                   "share of the sampled initial states (grid at rest and random states in the "
                   "box) from which the run converges",
                   true},
                  [region](size_t i) -> std::optional<double> {
                    const study::RoaEntry* e = region(i);
                    if (e == nullptr || e->samples.empty()) return std::nullopt;
                    return 100.0 * e->converged / static_cast<double>(e->samples.size());
                  }});
}

// On a [robot]: the measured fraction alone (no certified set yet), of a strategy's region.
void AddRobotRegionAxis(const std::vector<study::Strategy>& strategies,
                        const std::vector<study::RobotRegion>& regions,
                        std::vector<Candidate>* out) {
  out->push_back({{"measured_fraction", "region of attraction", "measured fraction", "%",
                   "share of the random initial states in the box about the operating point "
                   "from which the run converges (a pair's estimate starting at the operating "
                   "point)",
                   true},
                  [&strategies, &regions](size_t i) -> std::optional<double> {
                    for (const study::RobotRegion& g : regions) {
                      if (g.name != strategies[i].name || g.samples.empty()) continue;
                      return 100.0 * g.converged / static_cast<double>(g.samples.size());
                    }
                    return std::nullopt;
                  }});
}

// The robustness entries of a strategy's simulations.
std::vector<const study::RobustnessEntry*> EntriesOf(const study::RobustnessStudy& rs,
                                                     const scenario::Scenario& s,
                                                     const study::Strategy& st) {
  std::vector<const study::RobustnessEntry*> out;
  for (const auto& e : rs.entries) {
    const scenario::SimulationSpec* spec = s.FindSimulation(e.simulation);
    // A run that follows a reference never settles on a sinusoid: its success and settling say
    // nothing (its tracking error under the sampled arms is the report's robustness table).
    if (spec != nullptr && !e.skipped && !e.samples.empty() && spec->controller == st.controller &&
        spec->observer == st.observer && !spec->reference) {
      out.push_back(&e);
    }
  }
  return out;
}

void AddRobustnessAxes(const std::vector<study::Strategy>& strategies,
                       const study::RobustnessStudy& rs, const scenario::Scenario& s,
                       std::vector<Candidate>* out) {
  const std::string over = fmt::format(
      "over {} sampled arms; the worst of the strategy's runs in the study", rs.samples);
  out->push_back(
      {{"success_rate", "robustness", "success rate", "%",
        "share of the sampled arms on which the run settles and converges, " + over, true},
       [&, over](size_t i) -> std::optional<double> {
         const auto entries = EntriesOf(rs, s, strategies[i]);
         if (entries.empty()) return std::nullopt;
         double w = kInf;
         for (const auto* e : entries) {
           w = std::min(w, 100.0 * e->succeeded / static_cast<double>(e->samples.size()));
         }
         return w;
       }});
  out->push_back({{"p95_settling", "robustness", "p95 settling time", "s",
                   "95th percentile of the settling time over the arms on which the run "
                   "succeeds, " +
                       over},
                  [&](size_t i) -> std::optional<double> {
                    const auto entries = EntriesOf(rs, s, strategies[i]);
                    if (entries.empty()) return std::nullopt;
                    double w = -kInf;
                    for (const auto* e : entries) {
                      w = std::max(w, e->settling_time.count > 0 ? e->settling_time.p95 : kInf);
                    }
                    return w;
                  }});
}

void AddSamplingAxis(const std::vector<study::Strategy>& strategies,
                     const std::vector<study::SamplingEntry>& sampling,
                     std::vector<Candidate>* out) {
  out->push_back(
      {{"max_sample_period", "digital implementation", "largest stable sample period", "s",
        "T*: the loop under zero-order hold is stable at every period up to it (a direct "
        "discrete design: its own period when stable there, else 0; a lower bound when stable "
        "over the whole scan)",
        true},
       [&](size_t i) -> std::optional<double> {
         for (const auto& e : sampling) {
           if (e.name != strategies[i].name || e.skipped || !e.analysis) continue;
           if (e.design_sample_time) {
             return e.analysis->max_stable_sample_time ? *e.design_sample_time : 0.0;
           }
           return e.analysis->max_stable_sample_time.value_or(0.0);
         }
         return std::nullopt;
       }});
}

void AddCostAxes(const study::CommonStartRuns& st, const study::DesignSet& designs,
                 std::vector<Candidate>* out) {
  out->push_back({{"design_seconds", "cost", "design time", "s",
                   "wall time of the controller's and the observer's designs (LMI solves, "
                   "Riccati equations)",
                   false, false},
                  [&st, &designs](size_t i) -> std::optional<double> {
                    const study::Strategy& strategy = st.strategies[i];
                    const auto* c = designs.FindController(strategy.controller);
                    if (c == nullptr) return std::nullopt;
                    double t = c->seconds;
                    if (strategy.observer) {
                      const auto* o = designs.FindObserver(*strategy.observer);
                      if (o != nullptr) t += o->seconds;
                    }
                    return t;
                  }});
  if (st.initial_states.empty() || st.t_end <= 0.0) return;
  out->push_back({{"run_seconds", "cost", "run time", "s/s",
                   "wall time per simulated second of the common runs (the controller's "
                   "and observer's arithmetic with the plant's integration)",
                   false, false},
                  [&st](size_t i) -> std::optional<double> {
                    double t = 0.0;
                    for (size_t k = 0; k < st.initial_states.size(); ++k) {
                      if (st.At(i, k).skipped) return std::nullopt;
                      t += st.SecondsAt(i, k);
                    }
                    return t / (static_cast<double>(st.initial_states.size()) * st.t_end);
                  }});
}

// A tracking task: the reference a run follows from its start, and what disturbs it.
std::string TaskOf(const scenario::SimulationSpec& spec) {
  std::string task = std::visit(
      Overloaded{[](const control::QuinticReference& r) {
                   return fmt::format("quintic to [{}] in {} s", fmt::join(r.to, ", "), r.duration);
                 },
                 [](const control::SinusoidReference& r) {
                   return fmt::format("sinusoid [{}] at [{}] Hz about [{}]",
                                      fmt::join(r.amplitude, ", "), fmt::join(r.frequency, ", "),
                                      fmt::join(r.offset, ", "));
                 },
                 [](const control::SplineReference& r) {
                   return fmt::format("the {} samples of {} over [{}, {}] s", r.knots.size(),
                                      std::filesystem::path(r.source).filename().string(),
                                      r.knots(0), r.knots(r.knots.size() - 1));
                 }},
      *spec.reference);
  task += fmt::format(" from [{}]", fmt::join(spec.x0, ", "));
  for (const sim::JointDisturbance& d : spec.disturbances) {
    task += fmt::format(", {} N m on joint {} from {} s for {} s", d.torque, d.joint + 1, d.start,
                        d.duration);
  }
  if (spec.payload)
    task += fmt::format(", {} kg from {} s", spec.payload->mass, spec.payload->start);
  return task;
}

bool Disturbed(const scenario::SimulationSpec& spec) {
  return !spec.disturbances.empty() || spec.payload.has_value();
}

// Tracking, from the scenario's own runs on the nonlinear plant that follow a reference: per
// strategy the worst, over the tasks, of each run's largest joint error; a strategy not run on
// every task has no value (it cannot be compared on the others' tasks).
void AddTrackingAxes(const std::vector<study::Strategy>& strategies,
                     const std::vector<study::SimulationRun>& runs, std::vector<Candidate>* out) {
  const auto tracking = [](const study::SimulationRun& r) {
    return r.spec != nullptr && r.spec->reference && r.spec->controller &&
           r.spec->plant == scenario::PlantKind::kNonlinear;
  };
  const auto add = [&](bool disturbed, const char* key, const char* name, const char* what,
                       bool peak) {
    std::set<std::string> tasks;
    for (const study::SimulationRun& r : runs) {
      if (tracking(r) && Disturbed(*r.spec) == disturbed) tasks.insert(TaskOf(*r.spec));
    }
    if (tasks.empty()) return;
    const std::string definition = fmt::format(
        "{}: the worst over the {} {}task{} the scenario's runs follow (nonlinear plant; a "
        "strategy not run on each has none)",
        what, tasks.size(), disturbed ? "disturbed " : "", tasks.size() == 1 ? "" : "s");
    out->push_back(
        {{key, "tracking", name, "rad", definition},
         [&runs, &strategies, tracking, tasks, disturbed, peak](size_t i) -> std::optional<double> {
           const study::Strategy& st = strategies[i];
           std::map<std::string, double> worst;
           for (const study::SimulationRun& r : runs) {
             if (!tracking(r) || Disturbed(*r.spec) != disturbed ||
                 *r.spec->controller != st.controller || r.spec->observer != st.observer) {
               continue;
             }
             if (r.skipped) return std::nullopt;
             const double e = study::Finished(r) && r.metrics
                                  ? (peak ? r.metrics->peak_tracking_error.maxCoeff()
                                          : r.metrics->rms_tracking_error.maxCoeff())
                                  : kInf;
             double& w = worst.try_emplace(TaskOf(*r.spec), -kInf).first->second;
             w = std::max(w, e);
           }
           if (worst.size() != tasks.size()) return std::nullopt;
           double w = -kInf;
           for (const auto& [task, e] : worst) w = std::max(w, e);
           return w;
         }});
  };
  add(false, "tracking_rms", "tracking error (RMS)",
      "the largest joint's RMS of q - q_d over a run", false);
  add(false, "tracking_peak", "tracking error (peak)",
      "the largest |q_i - q_d,i| of any joint over a run", true);
  add(true, "disturbed_tracking", "error under disturbance",
      "the largest |q_i - q_d,i| over a run with a push or a payload change", true);
}

std::vector<Candidate> Candidates(const VerdictInputs& in) {
  std::vector<Candidate> out;
  AddRunAxes(*in.starts, &out);
  if (in.regions != nullptr && !in.regions->empty()) {
    AddRegionAxes(in.starts->strategies, *in.regions, &out);
  }
  if (in.robot_regions != nullptr && !in.robot_regions->empty()) {
    AddRobotRegionAxis(in.starts->strategies, *in.robot_regions, &out);
  }
  if (in.robustness != nullptr && in.scenario != nullptr) {
    AddRobustnessAxes(in.starts->strategies, *in.robustness, *in.scenario, &out);
  }
  if (in.sampling != nullptr && !in.sampling->empty()) {
    AddSamplingAxis(in.starts->strategies, *in.sampling, &out);
  }
  if (in.runs != nullptr) AddTrackingAxes(in.starts->strategies, *in.runs, &out);
  if (in.designs != nullptr) AddCostAxes(*in.starts, *in.designs, &out);
  return out;
}

// --- Stage 2: the best on each axis. --------------------------------------------------------

std::vector<size_t> BestOn(const Verdict& v, size_t axis) {
  std::optional<double> best;
  for (const auto& s : v.strategies) {
    const auto& x = s.values[axis];
    if (!s.excluded && x && std::isfinite(*x) && (!best || Better(v.axes[axis], *x, *best))) {
      best = x;
    }
  }
  std::vector<size_t> out;
  if (!best) return out;
  for (size_t i = 0; i < v.strategies.size(); ++i) {
    const auto& x = v.strategies[i].values[axis];
    if (!v.strategies[i].excluded && x && Tie(*x, *best)) out.push_back(i);
  }
  return out;
}

// --- Stage 3: the Pareto-optimal set. --------------------------------------------------------

// a dominates b: at least as good on every compared axis both have, better on one.
bool Dominates(const Verdict& v, const StrategyScore& a, const StrategyScore& b) {
  bool better_somewhere = false;
  for (size_t k = 0; k < v.axes.size(); ++k) {
    if (!v.axes[k].in_pareto || !a.values[k] || !b.values[k]) continue;
    if (Better(v.axes[k], *b.values[k], *a.values[k])) return false;
    better_somewhere = better_somewhere || Better(v.axes[k], *a.values[k], *b.values[k]);
  }
  return better_somewhere;
}

// Over the working strategies: an excluded one neither dominates nor is in the set.
void MarkPareto(Verdict* v) {
  for (size_t i = 0; i < v->strategies.size(); ++i) {
    StrategyScore& s = v->strategies[i];
    if (s.excluded) continue;
    const bool scored =
        std::any_of(s.values.begin(), s.values.end(), [](const auto& x) { return x.has_value(); });
    for (size_t j = 0; j < v->strategies.size(); ++j) {
      if (j != i && !v->strategies[j].excluded && Dominates(*v, v->strategies[j], s)) {
        s.dominated_by.push_back(j);
      }
    }
    s.pareto = scored && s.dominated_by.empty();
  }
}

// --- Stage 1b: which strategies work. --------------------------------------------------------

std::string StartText(const Eigen::VectorXd& x0) {
  return fmt::format("[{:.3g}]", fmt::join(x0, ", "));
}

using scenario::TorqueLimitOf;

// The joint whose torque is at its limit at the end of the run (the motors are not enough to
// bring the arm back: a transient at the limit is normal under real motors, this is not).
std::optional<int> HeldAtLimit(const study::SimulationRun& run) {
  const std::optional<Eigen::VectorXd> limit = TorqueLimitOf(*run.spec);
  const Eigen::MatrixXd& u = run.result.u;
  if (!limit || u.rows() == 0 || u.cols() != limit->size()) return std::nullopt;
  for (int j = 0; j < u.cols(); ++j) {
    if (std::abs(u(u.rows() - 1, j)) >= (*limit)(j) * (1.0 - 1e-9)) return j;
  }
  return std::nullopt;
}

// Why strategy i does not compete, from its common runs: the first reason over the starts, in
// this order: a start outside its model's box, a run that leaves it, one held at its torque
// limit at the end (it saturates), or one that does not settle. A strategy whose design failed
// is not scored, not excluded.
struct Excluded {
  std::string kind, reason;
};

std::optional<Excluded> Exclusion(const VerdictInputs& in, size_t i) {
  const study::CommonStartRuns& st = *in.starts;
  const study::Strategy& strategy = st.strategies[i];
  std::optional<model::Vector4d> box;
  if (in.designs != nullptr) {
    const study::ControllerDesign* c = in.designs->FindController(strategy.controller);
    if (c != nullptr && c->ok()) box = c->validity_box();
  }
  std::vector<std::string> outside, leaves, unsettled, saturated;
  for (size_t k = 0; k < st.initial_states.size(); ++k) {
    const study::SimulationRun& run = st.At(i, k);
    if (run.skipped) return std::nullopt;
    const Eigen::VectorXd& x0 = st.initial_states[k];
    if (box && x0.size() == box->size() && (x0.cwiseAbs().array() > box->array()).any()) {
      outside.push_back(StartText(x0));
      continue;
    }
    if (!study::Finished(run) || !run.metrics) {
      unsettled.push_back(StartText(x0) + " (the run did not finish)");
      continue;
    }
    const sim::RunMetrics& m = *run.metrics;
    if (m.left_box_time) {
      leaves.push_back(fmt::format("{} at {:.3g} s", StartText(x0), *m.left_box_time));
    }
    if (const auto held = HeldAtLimit(run)) {
      saturated.push_back(fmt::format("joint {} at its {:g} N m from {}", *held + 1,
                                      (*TorqueLimitOf(*run.spec))(*held), StartText(x0)));
    } else if (!m.position_settling_time) {
      unsettled.push_back(fmt::format("{} (ends {:.3g} rad off)", StartText(x0),
                                      m.final_position_error.cwiseAbs().maxCoeff()));
    }
  }
  const auto join = [](const std::vector<std::string>& v) {
    return fmt::format("{}", fmt::join(v, ", "));
  };
  if (!outside.empty()) {
    return Excluded{"outside its model",
                    fmt::format("outside its model: the common start {} lies outside its TS box "
                                "|x| <= [{:g}, {:g}, {:g}, {:g}]",
                                join(outside), (*box)(0), (*box)(1), (*box)(2), (*box)(3))};
  }
  if (!leaves.empty())
    return Excluded{"leaves its TS box", "leaves its TS box from " + join(leaves)};
  if (!saturated.empty()) {
    return Excluded{"saturates",
                    "saturates: the motors cannot bring it back, held at the torque "
                    "limit at the end of its run (" +
                        join(saturated) + ")"};
  }
  if (!unsettled.empty()) {
    return Excluded{"does not settle", "does not settle from " + join(unsettled)};
  }
  return std::nullopt;
}

// --- Stage 1c: the causes the numbers show. ---------------------------------------------------

double SlowestRealPart(const Eigen::VectorXcd& poles) { return poles.real().maxCoeff(); }

// A continuous observer whose slowest error pole is slower than the controller's slowest
// closed-loop pole: the estimate, not the controller, sets the pace.
std::optional<std::string> SlowObserver(const VerdictInputs& in, const study::Strategy& st) {
  if (in.designs == nullptr || !st.observer) return std::nullopt;
  const study::ControllerDesign* c = in.designs->FindController(st.controller);
  const study::ObserverDesign* o = in.designs->FindObserver(*st.observer);
  if (c == nullptr || o == nullptr || !c->ok() || !o->ok() || c->sample_time || o->sample_time) {
    return std::nullopt;
  }
  const Eigen::VectorXcd* cp = c->closed_loop_poles();
  const control::ObserverDesign* l = o->luenberger();
  if (cp == nullptr || l == nullptr || cp->size() == 0 || l->poles.size() == 0) return std::nullopt;
  const double slow_c = SlowestRealPart(*cp), slow_o = SlowestRealPart(l->poles);
  if (!(slow_o > slow_c)) return std::nullopt;
  return fmt::format(
      "its observer's slowest error pole ({:.3g} rad/s) is slower than the controller's slowest "
      "closed-loop pole ({:.3g} rad/s): the estimate sets its settling",
      slow_o, slow_c);
}

// The longest time a run of strategy i spends with a torque at its limit, from its samples.
std::optional<std::string> AtTorqueLimit(const study::CommonStartRuns& st, size_t i) {
  double longest = 0.0;
  size_t where = 0;
  int joint = 0;
  for (size_t k = 0; k < st.initial_states.size(); ++k) {
    const study::SimulationRun& run = st.At(i, k);
    const auto limit = run.skipped ? std::nullopt : TorqueLimitOf(*run.spec);
    const sim::SimulationResult& r = run.result;
    if (!limit || r.u.rows() != r.t.size() || r.t.size() < 2 || r.u.cols() != limit->size()) {
      continue;
    }
    for (int j = 0; j < r.u.cols(); ++j) {
      double time = 0.0;
      for (Eigen::Index n = 0; n + 1 < r.t.size(); ++n) {
        if (std::abs(r.u(n, j)) >= (*limit)(j) * (1.0 - 1e-9)) time += r.t(n + 1) - r.t(n);
      }
      if (time > longest) {
        longest = time;
        where = k;
        joint = j;
      }
    }
  }
  if (longest <= 0.0) return std::nullopt;
  return fmt::format("joint {} is at its torque limit for {:.3g} s of the run from {}", joint + 1,
                     longest, StartText(st.initial_states[where]));
}

// The common starts a strategy does not settle from that lie outside its certified region.
std::optional<std::string> OutsideRegion(const VerdictInputs& in, size_t i) {
  if (in.regions == nullptr) return std::nullopt;
  const study::CommonStartRuns& st = *in.starts;
  const study::RoaEntry* e = FindRegion(*in.regions, st.strategies[i].name);
  if (e == nullptr || !e->certified || !e->certified->ok()) return std::nullopt;
  std::vector<std::string> outside;
  for (size_t k = 0; k < st.initial_states.size(); ++k) {
    const study::SimulationRun& run = st.At(i, k);
    if (run.skipped || (run.metrics && run.metrics->position_settling_time)) continue;
    const Eigen::VectorXd dx = st.initial_states[k] - e->center;
    if (!e->certified->Contains(dx)) outside.push_back(StartText(st.initial_states[k]));
  }
  if (outside.empty()) return std::nullopt;
  return fmt::format("{} lie{} outside its certified region of attraction",
                     fmt::join(outside, ", "), outside.size() == 1 ? "s" : "");
}

std::vector<std::string> Causes(const VerdictInputs& in, size_t i) {
  std::vector<std::string> out;
  for (auto cause : {SlowObserver(in, in.starts->strategies[i]), AtTorqueLimit(*in.starts, i),
                     OutsideRegion(in, i)}) {
    if (cause) out.push_back(std::move(*cause));
  }
  return out;
}

// The common runs' limits in words.
template <typename Vector>
std::string LimitText(const char* what, const std::optional<Vector>& v, const char* unit) {
  return v ? fmt::format("{} [{:g}] {}", what, fmt::join(*v, ", "), unit)
           : fmt::format("no {}", what);
}

std::string LimitsText(const VerdictInputs& in) {
  if (in.scenario != nullptr && in.scenario->robot) {
    const std::optional<Eigen::VectorXd> efforts = in.scenario->robot->efforts();
    if (!efforts) {
      return "the limits of each strategy's first simulation (the arm's file gives no joint an "
             "effort)";
    }
    return fmt::format("the motors of the arm's file: torque limit {} (its <limit effort>{})",
                       scenario::TorqueLimitText(efforts),
                       efforts->array().isInf().any() ? "; none: a joint it gives no effort" : "");
  }
  if (in.scenario == nullptr || !in.scenario->actuators) {
    return "the limits of each strategy's first simulation (the scenario has no [actuators]: "
           "the strategies may not have run on the same motors)";
  }
  const scenario::ActuatorSpec& a = *in.scenario->actuators;
  return fmt::format("the motors of [actuators]: {}, {}, {} (digital controllers only)",
                     LimitText("torque limit", std::optional(a.torque_limit), "N m"),
                     LimitText("velocity limit", a.velocity_limit, "rad/s"),
                     LimitText("rate limit", a.rate_limit, "N m/s"));
}

// --- Stage 4: a sentence per strategy. -------------------------------------------------------

std::string WithUnit(const Axis& a, double x) {
  if (std::isinf(x)) return a.key.find("settling") != std::string::npos ? "does not settle" : "-";
  return a.unit.empty() ? FormatValue(x, 3) : FormatValue(x, 3) + " " + a.unit;
}

std::string Summarise(const Verdict& v, size_t i) {
  const StrategyScore& s = v.strategies[i];
  const std::string causes =
      s.causes.empty() ? std::string() : fmt::format("; {}", fmt::join(s.causes, "; "));
  if (s.excluded) {
    return fmt::format("{}: not compared (left out of best and the Pareto set): {}{}.",
                       s.strategy.name, *s.excluded, causes);
  }
  std::vector<std::string> best, worst;
  for (size_t k = 0; k < v.axes.size(); ++k) {
    const Axis& a = v.axes[k];
    if (!s.values[k]) continue;
    const double x = *s.values[k];
    int valued = 0, better = 0, worse = 0;
    for (const auto& o : v.strategies) {
      if (o.excluded || !o.values[k]) continue;
      ++valued;
      better += Better(a, *o.values[k], x);
      worse += Better(a, x, *o.values[k]);
    }
    if (valued < 2 || (better == 0 && worse == 0)) continue;  // alone, or all tied
    if (better == 0) {
      best.push_back(fmt::format("{} ({})", a.name, WithUnit(a, x)));
    } else if (worse == 0) {
      const auto& leaders = v.best[k];
      std::string factor;
      if (!leaders.empty() && std::isfinite(x)) {
        const double b = *v.strategies[leaders.front()].values[k];
        const double ratio = a.higher_is_better ? (x > 0.0 ? b / x : kInf) : (b > 0 ? x / b : kInf);
        if (std::isfinite(ratio)) factor = fmt::format(", {:.3g}x the best", ratio);
      }
      worst.push_back(fmt::format("{} ({}{})", a.name, WithUnit(a, x), factor));
    }
  }
  std::vector<std::string> parts;
  if (!best.empty()) parts.push_back(fmt::format("best on {}", fmt::join(best, ", ")));
  if (!worst.empty()) parts.push_back(fmt::format("worst on {}", fmt::join(worst, ", ")));
  const size_t starts = v.initial_states.size();
  if (starts > 0 && s.settled_starts < static_cast<int>(starts)) {
    parts.push_back(
        fmt::format("settles from {} of the {} common initial states", s.settled_starts, starts));
  }
  if (s.pareto) {
    parts.push_back("Pareto-optimal");
  } else if (!s.dominated_by.empty()) {
    std::vector<std::string> names;
    for (size_t j : s.dominated_by) names.push_back(v.strategies[j].strategy.name);
    parts.push_back(fmt::format("dominated by {}", fmt::join(names, ", ")));
  } else {
    parts.push_back("not scored (its design failed)");
  }
  if (best.empty() && worst.empty())
    parts.insert(parts.begin(), "neither best nor worst on any axis");
  return fmt::format("{}: {}{}.", s.strategy.name, fmt::join(parts, "; "), causes);
}

}  // namespace

std::optional<size_t> Verdict::AxisIndex(const std::string& key) const {
  for (size_t k = 0; k < axes.size(); ++k) {
    if (axes[k].key == key) return k;
  }
  return std::nullopt;
}

Verdict Compare(const VerdictInputs& in) {
  const study::CommonStartRuns& st = *in.starts;
  Verdict v;
  v.initial_states = st.initial_states;
  v.t_end = st.t_end;
  for (const auto& s : st.strategies) {
    StrategyScore score;
    score.strategy = s;
    v.strategies.push_back(std::move(score));
  }
  // Stage 1: keep the axes on which some strategy has a value.
  for (const Candidate& c : Candidates(in)) {
    Values values;
    for (size_t i = 0; i < st.strategies.size(); ++i) values.push_back(c.value(i));
    if (std::none_of(values.begin(), values.end(), [](const auto& x) { return x.has_value(); })) {
      continue;
    }
    v.axes.push_back(c.axis);
    for (size_t i = 0; i < values.size(); ++i) v.strategies[i].values.push_back(values[i]);
  }
  for (size_t i = 0; i < st.strategies.size(); ++i) {
    for (size_t k = 0; k < st.initial_states.size(); ++k) {
      const study::SimulationRun& run = st.At(i, k);
      v.strategies[i].settled_starts +=
          study::Finished(run) && run.metrics && run.metrics->position_settling_time;
    }
    if (auto e = Exclusion(in, i)) {
      v.strategies[i].excluded = e->reason;
      v.strategies[i].exclusion_kind = e->kind;
    }
    v.strategies[i].causes = Causes(in, i);
    if (!st.initial_states.empty()) {
      const scenario::SimulationSpec& spec = *st.At(i, 0).spec;
      const auto dynamic = [](const std::optional<Eigen::Vector2d>& x) {
        return x ? std::optional<Eigen::VectorXd>(*x) : std::nullopt;
      };
      v.strategies[i].torque_limit = TorqueLimitOf(spec);
      v.strategies[i].velocity_limit = dynamic(spec.options.velocity_limit);
      v.strategies[i].rate_limit = dynamic(spec.options.rate_limit);
    }
  }
  // Stages 2-4.
  for (size_t k = 0; k < v.axes.size(); ++k) v.best.push_back(BestOn(v, k));
  MarkPareto(&v);
  for (size_t i = 0; i < v.strategies.size(); ++i) v.strategies[i].summary = Summarise(v, i);
  v.limits = LimitsText(in);
  v.recommendation = Recommend(in, v);
  v.tracking_recommendation = RecommendTracking(in, v);
  return v;
}

std::string FormatValue(const std::optional<double>& value, int digits) {
  if (!value || std::isnan(*value)) return "-";
  if (std::isinf(*value)) return "does not settle";
  return fmt::format("{:.{}g}", *value, digits);
}

namespace {

nlohmann::json VectorJson(const std::optional<Eigen::VectorXd>& v) {
  return v ? nlohmann::json(std::vector<double>(v->data(), v->data() + v->size()))
           : nlohmann::json();
}

nlohmann::json OptionalJson(const std::optional<double>& x) {
  return x ? nlohmann::json(*x) : nlohmann::json();
}

nlohmann::json RecommendationJson(const Verdict& v, const Recommendation& r) {
  const auto name = [&v](const std::optional<size_t>& i) {
    return i ? nlohmann::json(v.strategies[*i].strategy.name) : nlohmann::json();
  };
  nlohmann::json excluded = nlohmann::json::object();
  for (const auto& e : r.excluded) excluded[v.strategies[e.strategy].strategy.name] = e.reason;
  const scenario::ComparisonSpec& c = r.applied;
  nlohmann::json out = {{"strategy", name(r.strategy)},
                        {"reason", r.reason},
                        {"runner_up", name(r.runner_up)},
                        {"cost", r.cost},
                        {"excluded", excluded},
                        {"constraints",
                         {{"peak_torque", VectorJson(c.peak_torque)},
                          {"sample_time", OptionalJson(c.sample_time)},
                          {"min_success_rate", OptionalJson(c.min_success_rate)},
                          {"min_region_fraction", OptionalJson(c.min_region_fraction)},
                          {"source", r.from_scenario ? "scenario" : "defaults"}}},
                        {"rule", r.rule},
                        {"defaulted", r.defaulted},
                        {"notes", r.notes},
                        {"sentence", r.sentence}};
  if (c.weights.empty()) {
    out["priority"] = c.priority;
    out["tolerance"] = c.tolerance;
  } else {
    nlohmann::json w = nlohmann::json::object();
    for (const auto& [key, weight] : c.weights) w[key] = weight;
    out["weights"] = w;
  }
  return out;
}

}  // namespace

nlohmann::json ToJson(const Verdict& v) {
  nlohmann::json out;
  out["initial_states"] = nlohmann::json::array();
  for (const auto& x0 : v.initial_states) {
    out["initial_states"].push_back(std::vector<double>(x0.data(), x0.data() + x0.size()));
  }
  out["t_end"] = v.t_end;
  out["axes"] = nlohmann::json::array();
  for (const Axis& a : v.axes) {
    out["axes"].push_back({{"key", a.key},
                           {"group", a.group},
                           {"name", a.name},
                           {"unit", a.unit},
                           {"definition", a.definition},
                           {"better", a.higher_is_better ? "higher" : "lower"},
                           {"in_pareto", a.in_pareto}});
  }
  out["strategies"] = nlohmann::json::object();
  out["pareto"] = nlohmann::json::array();
  for (const StrategyScore& s : v.strategies) {
    nlohmann::json values = nlohmann::json::object();
    for (size_t k = 0; k < v.axes.size(); ++k) {
      const auto& x = s.values[k];
      values[v.axes[k].key] = x && std::isfinite(*x) ? nlohmann::json(*x) : nlohmann::json();
    }
    const nlohmann::json limits = {{"torque_limit", io::LimitToJson(s.torque_limit)},
                                   {"velocity_limit", VectorJson(s.velocity_limit)},
                                   {"rate_limit", VectorJson(s.rate_limit)}};
    std::vector<std::string> dominated_by;
    for (size_t j : s.dominated_by) dominated_by.push_back(v.strategies[j].strategy.name);
    out["strategies"][s.strategy.name] = {
        {"controller", s.strategy.controller},
        {"observer", s.strategy.observer ? nlohmann::json(*s.strategy.observer) : nlohmann::json()},
        {"values", values},
        {"settled_starts", s.settled_starts},
        {"excluded", s.excluded ? nlohmann::json(*s.excluded) : nlohmann::json()},
        {"causes", s.causes},
        {"limits", limits},
        {"pareto", s.pareto},
        {"dominated_by", dominated_by},
        {"summary", s.summary}};
    if (s.pareto) out["pareto"].push_back(s.strategy.name);
  }
  out["limits"] = v.limits;
  out["recommendation"] = RecommendationJson(v, v.recommendation);
  out["tracking_recommendation"] = v.tracking_recommendation
                                       ? RecommendationJson(v, *v.tracking_recommendation)
                                       : nlohmann::json();
  out["best"] = nlohmann::json::object();
  for (size_t k = 0; k < v.axes.size(); ++k) {
    std::vector<std::string> names;
    for (size_t i : v.best[k]) names.push_back(v.strategies[i].strategy.name);
    out["best"][v.axes[k].key] = names;
  }
  return out;
}

}  // namespace armctl::report
