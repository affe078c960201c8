#include "armctl/report/reproduce.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/report/arm_player.hpp"
#include "armctl/report/document.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/report/verdict.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/identification.hpp"
#include "armctl/study/roa.hpp"
#include "armctl/study/robustness.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "armctl/study/sweep.hpp"
#include "armctl/study/validate.hpp"
#include "comparison_section.hpp"
#include "robot_report.hpp"
#include "study_sections.hpp"
#include "thesis_comparison.hpp"

namespace armctl::report {

namespace {

namespace fs = std::filesystem;
using Progress = std::function<void(const std::string&)>;

// Everything the studies computed, and what could not be made.
struct Results {
  study::DesignSet designs;
  std::vector<study::SimulationRun> runs;
  study::CommonStartRuns starts;  ///< every strategy from the same initial states
  std::optional<study::SweepResult> sweep;
  std::vector<study::ValidationEntry> validation;
  std::vector<study::SamplingEntry> sampling;
  std::vector<study::PeriodStudy> periods;
  study::RoaOptions roa_options;
  std::vector<study::RoaEntry> regions;
  std::optional<study::RobustnessStudy> robustness;
  std::optional<study::IdentificationStudy> identification;
  std::vector<std::string> missing;
};

// The sample periods every simulation is run at in the report (1 kHz and 100 Hz among them).
const std::vector<double> kReportPeriods = {2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2};
constexpr double kFast = 1e-3;
constexpr double kSlow = 1e-2;
// Initial states per strategy in the report's region-of-attraction study: random ones and the
// side of the (q1, q2) grid; `armctl roa` samples 1000 and a 21 x 21 grid by default. --quick
// takes a tenth as many.
constexpr int kRoaSamples = 500, kRoaGrid = 21;
constexpr int kQuickRoaSamples = 60, kQuickRoaGrid = 7;

// Figure names must not collide: a simulation called "poles" or "x_torque" next to "x" would
// overwrite another figure's files.
void RequireDistinctFigureNames(const scenario::Scenario& s) {
  std::set<std::string> taken = {"poles",
                                 "sweep",
                                 "mujoco_diff",
                                 "all",
                                 "gnuplot",
                                 "sampling_settling",
                                 "sampling_torque",
                                 "roa_certified",
                                 "robustness_settling",
                                 "pareto"};
  for (const auto& c : s.controllers) taken.insert(RoaFigureName(c.name));
  for (const auto& spec : s.simulations) {
    for (const std::string& name : {spec.name, spec.name + "_torque", spec.name + "_error"}) {
      if (!taken.insert(name).second) {
        throw std::invalid_argument(fmt::format(
            "{}:{}: simulation[{}].name: \"{}\" collides with the figure '{}' of the report",
            s.source, spec.line, &spec - s.simulations.data() + 1, spec.name, name));
      }
    }
  }
}

std::optional<double> LeftBox(const study::SimulationRun& run) {
  return run.metrics ? run.metrics->left_box_time : std::nullopt;
}

// Stage 6: regions of attraction of every strategy.
void RunRegions(const scenario::Scenario& s, const ReproduceOptions& o, const Progress& say,
                Results* r) {
  r->roa_options.samples = o.quick ? kQuickRoaSamples : kRoaSamples;
  r->roa_options.grid = o.quick ? kQuickRoaGrid : kRoaGrid;
  r->roa_options.threads = o.threads;
  say(
      fmt::format("[6/9] regions of attraction: certified sets, {} x {} grid and {} random "
                  "initial states per strategy",
                  r->roa_options.grid, r->roa_options.grid, r->roa_options.samples));
  r->regions = study::AnalyseRegions(s, r->roa_options, r->designs);
  for (const auto& e : r->regions) {
    if (e.certified_violations > 0) {
      r->missing.push_back(fmt::format(
          "region of attraction of '{}': {} runs from inside the certified set break it", e.name,
          e.certified_violations));
    }
  }
}

// Stage 7: the runs on sampled arms, where the scenario has [uncertainty].
void RunRobustness(const scenario::Scenario& s, const ReproduceOptions& o, const Progress& say,
                   Results* r) {
  if (!s.uncertainty) {
    say("[7/9] robustness: no [uncertainty] table, skipped");
    return;
  }
  r->robustness = internal::ReportRobustness(s, r->designs, o, "[7/9] ", say, &r->missing);
}

// Stage 7b: identification in the loop, where the scenario has [identification].
void RunIdentification(const scenario::Scenario& s, const ReproduceOptions& o, const Progress& say,
                       Results* r) {
  if (!s.identification) return;
  say("[7/9] identification in the loop: the excitation, the test on the true arm, the designs "
      "on each arm");
  try {
    r->identification = study::RunIdentificationStudy(s, o.threads);
  } catch (const std::exception& e) {  // no excitation fits the limits, or the plant failed
    r->missing.push_back(fmt::format("identification: {}", e.what()));
    return;
  }
  if (r->identification->skipped) {
    r->missing.push_back("identification: " + *r->identification->skipped);
  }
}

// Stages 1-7: designs, simulations, the sweep, the MuJoCo validation, sampled-data control,
// regions of attraction, robustness.
Results RunStudies(const scenario::Scenario& s, const ReproduceOptions& o, const Progress& say) {
  Results r;
  say(fmt::format("[1/9] designing {} controllers and {} observers", s.controllers.size(),
                  s.observers.size()));
  r.designs = study::DesignAll(s);
  for (const auto& d : r.designs.controllers) {
    if (!d.ok()) r.missing.push_back(fmt::format("controller '{}': {}", d.name, d.message()));
  }
  for (const auto& d : r.designs.observers) {
    if (!d.ok()) r.missing.push_back(fmt::format("observer '{}': {}", d.name, d.message()));
  }
  r.starts = study::RunFromCommonStarts(s, r.designs, o.threads);
  say(fmt::format("[2/9] simulating {} runs, and {} strategies from {} common initial states",
                  s.simulations.size(), r.starts.strategies.size(),
                  r.starts.initial_states.size()));
  r.runs = study::RunSimulations(s, r.designs, {}, o.threads);
  for (const auto& run : r.runs) {
    if (run.skipped || !run.result.ok()) {
      r.missing.push_back(fmt::format("simulation '{}': {}", run.spec->name,
                                      run.skipped ? *run.skipped : run.result.message));
    }
  }
  if (s.sweep) {
    say(fmt::format("[3/9] decay-rate sweep{}", o.quick ? " (quick: 10x coarser grid)" : ""));
    r.sweep = study::RunSweep(s, o.threads, o.sweep_progress, o.quick ? 10.0 : 1.0);
  } else {
    r.missing.push_back("sweep: the scenario has no [sweep] table");
  }
  say("[4/9] validating on MuJoCo " + mujoco::MujocoVersion());
  r.validation = study::RunValidation(s, r.designs, o.threads, &r.runs);
  say(fmt::format("[5/9] sampled-data control: T* of every controller, each run at {} periods",
                  kReportPeriods.size()));
  study::SamplingOptions so;
  so.threads = o.threads;
  r.sampling = study::AnalyseSampling(s, so, r.designs);
  r.periods = study::RunAtSamplePeriods(s, r.designs, kReportPeriods, o.threads);
  RunRegions(s, o, say, &r);
  RunRobustness(s, o, say, &r);
  RunIdentification(s, o, say, &r);
  return r;
}

// Stage 8a: the comparison of the strategies on every axis the studies computed.
Verdict CompareStrategies(const scenario::Scenario& s, const Results& r) {
  VerdictInputs in;
  in.starts = &r.starts;
  in.designs = &r.designs;
  in.regions = &r.regions;
  in.sampling = &r.sampling;
  in.robustness = r.robustness ? &*r.robustness : nullptr;
  in.scenario = &s;
  return Compare(in);
}

// Stage 8b: every figure's data and script.
std::vector<Figure> BuildFigures(const scenario::Scenario& s, const Results& r, const Verdict& v) {
  std::vector<Figure> figures;
  if (auto f = ParetoFigure(v)) figures.push_back(std::move(*f));
  if (r.identification) {
    if (auto f = IdentificationFit(*r.identification)) figures.push_back(std::move(*f));
  }
  for (const auto& run : r.runs) {
    if (run.skipped || run.result.t.size() < 2) continue;
    const scenario::SimulationSpec& spec = *run.spec;
    const internal::Panel p = internal::PanelOf(s, spec);
    figures.push_back(StateFigure(spec, run.result, p.caption, p.label, LeftBox(run)));
    if (spec.controller) figures.push_back(TorqueFigure(spec, p.label));
    if (run.result.xhat.rows() == run.result.t.size()) {
      figures.push_back(ErrorFigure(spec, run.result));
    }
  }
  if (auto f = PoleMap(r.designs.controllers)) figures.push_back(std::move(*f));
  if (r.sweep) {
    if (auto f = SweepHeatmap(*r.sweep)) figures.push_back(std::move(*f));
  }
  if (auto f = MujocoDifference(r.validation)) figures.push_back(std::move(*f));
  if (auto f = SamplePeriodSettling(r.periods, r.sampling)) figures.push_back(std::move(*f));
  if (auto f = SamplePeriodTorque(r.periods, r.sampling)) figures.push_back(std::move(*f));
  for (const auto& e : r.regions) {
    if (auto f = RoaBasinMap(e, RoaMarks(s, e))) figures.push_back(std::move(*f));
  }
  if (auto f = RoaCertifiedSlices(r.regions)) figures.push_back(std::move(*f));
  if (r.robustness) {
    if (auto f = RobustnessSettling(*r.robustness)) figures.push_back(std::move(*f));
  }
  return figures;
}

// The strategies table: one row per run.
void AddStrategies(Document& doc, const Results& r, bool thesis) {
  doc.Section("The scenario's runs");
  doc.Paragraph(fmt::format(
      "Every [[simulation]] as the scenario gives it (its own start, plant and limits{}). "
      "Settling: of the joint positions, each within 2 % of its initial error (at least 1e-3 "
      "rad), the report's one definition; beside it, {}: lsiminfo's 2 % of the peak of ||x||, "
      "which adds rad to rad/s. Limits: the run's torque limit (N m).",
      thesis ? "; the thesis's figures are these" : "",
      thesis ? "the thesis's own, for the figures it reproduces" : "MATLAB's, for reference"));
  const auto opt = [](const std::optional<double>& v, const char* f) {
    return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
  };
  std::vector<std::vector<std::string>> rows;
  for (const auto& run : r.runs) {
    std::vector<std::string> row = {run.spec->name, scenario::ToString(run.spec->plant),
                                    run.spec->controller.value_or("none"),
                                    run.spec->observer.value_or("-")};
    if (const auto& m = run.metrics) {
      row.insert(row.end(),
                 {opt(m->position_settling_time, "{:.3f}"), opt(m->norm_settling_time, "{:.3f}"),
                  opt(m->states[0].overshoot_percent, "{:.1f}"),
                  opt(m->states[1].overshoot_percent, "{:.1f}"),
                  fmt::format("{:.3g}", m->states[0].iae + m->states[1].iae),
                  fmt::format("{:.4g}", m->peak_torque.maxCoeff()),
                  fmt::format("{:.3g}", m->control_energy),
                  fmt::format("{:.3f} / {:.3f}", m->time_at_velocity_limit(0),
                              m->time_at_velocity_limit(1))});
    } else {
      row.insert(row.end(), {"-", "-", "", "", "", "", "", ""});
    }
    const auto& limit = run.spec->options.torque_limit;
    row.push_back(limit ? fmt::format("[{:g}, {:g}]", (*limit)(0), (*limit)(1)) : "none");
    row.push_back(study::StatusText(run));
    rows.push_back(std::move(row));
  }
  doc.Table({"run", "plant", "controller", "observer", "settling q [s]", "||x|| lsiminfo [s]",
             "overshoot q1 [%]", "overshoot q2 [%]", "IAE q1+q2", "peak |u| [N m]", "energy",
             "at velocity limit q1/q2 [s]", "torque limit", "status"},
            rows);
}

// The TS-fuzzy designs: a feasibility design fixes no gain magnitude, so the gains are
// reported, never assumed.
void AddFuzzyDesigns(Document& doc, const scenario::Scenario& s, const Results& r) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& d : r.designs.controllers) {
    const study::FuzzyDesignOn* f = d.pdc();
    if (f == nullptr || !d.ok()) continue;
    const auto& spec = std::get<scenario::TsPdcSpec>(s.FindController(d.name)->kind);
    rows.push_back({d.name, fuzzy::ToString(f->ts_model->kind()),
                    fmt::format("{}", f->ts_model->rules()), fmt::format("{:.3g}", f->fuzzy.decay),
                    spec.input_bound ? fmt::format("{:g}", *spec.input_bound) : "none",
                    fmt::format("{:.4g}", f->fuzzy.max_gain_norm),
                    f->fuzzy.gain_bound ? fmt::format("{:.4g}", *f->fuzzy.gain_bound) : "-",
                    fmt::format("{:.4g}", f->fuzzy.cond_X), f->fuzzy.ok() ? "yes" : "no",
                    fmt::format("{:.0f}", 1e3 * f->fuzzy.solve_time_s)});
  }
  if (rows.empty()) return;
  doc.Section("TS-fuzzy designs (thesis 4.2-4.5)");
  doc.Paragraph(
      "PDC controllers. Without an input bound nothing in the LMIs limits the gains: they are "
      "those of the first certified point the solver reaches (docs/thesis-notes.md item 7). The "
      "input bound and the initial-state condition make them a design choice instead, as does a "
      "certified gain bound (gain_bound, or gain_bound = \"min\" for the smallest one).");
  doc.Table({"design", "model", "rules", "decay", "input bound [N m]", "largest gain norm",
             "gain bound", "cond(X)", "certified", "solve [ms]"},
            rows);
}

// The runs' figures grouped by the figure they belong to (a thesis figure's panels with their
// torques and estimation errors, else a group per run), then the studies' figures.
void AddFigures(Document& doc, const scenario::Scenario& s, const std::vector<Figure>& figures,
                const Results& r, const fs::path& figdir) {
  doc.Section("Figures");
  std::map<std::string, const Figure*> by_name;
  for (const auto& f : figures) by_name[f.name] = &f;
  std::vector<std::pair<std::string, std::vector<Document::FigureRef>>> groups;
  std::set<std::string> grouped = {"pareto"};  // drawn in the comparison section
  for (const auto& run : r.runs) {
    const internal::Panel p = internal::PanelOf(s, *run.spec);
    for (const std::string& name :
         {run.spec->name, run.spec->name + "_torque", run.spec->name + "_error"}) {
      const auto it = by_name.find(name);
      if (it == by_name.end()) continue;
      grouped.insert(name);
      const auto ref = DrawnFigure(*it->second, figdir);
      if (!ref) continue;
      if (groups.empty() || groups.back().first != p.group) groups.push_back({p.group, {}});
      groups.back().second.push_back(*ref);
    }
  }
  for (auto& [title, refs] : groups) doc.FigureGroup(title, std::move(refs));
  for (const auto& f : figures) {
    if (grouped.count(f.name) > 0) continue;
    if (const auto ref = DrawnFigure(f, figdir)) doc.Figure(ref->path, ref->caption, ref->png);
  }
  std::vector<std::string> left;
  for (const auto& run : r.runs) {
    if (const auto t = LeftBox(run))
      left.push_back(fmt::format("{} at t = {:.3g} s", run.spec->name, *t));
  }
  if (!left.empty()) {
    doc.Paragraph(fmt::format(
        "These TS-fuzzy runs leave the box in which their TS model is valid (the dashed line in "
        "their figures); after that the PDC's guarantee no longer applies: {}.",
        fmt::join(left, ", ")));
  }
}

// The sweep, described from its own spec and results.
void AddSweep(Document& doc, const scenario::Scenario& s, const study::SweepResult& sweep) {
  const scenario::SweepSpec& sw = *s.sweep;
  const auto& cts = std::get<scenario::TsPdcSpec>(s.FindController(sw.controller)->kind);
  const auto best = [&](const std::optional<size_t>& k) -> std::string {
    if (!k) return "none finished";
    const auto& run = sweep.runs[*k];
    return fmt::format("alpha_cl = {:.2f}{}, settling {}, integral ||x|| {:.4g}",
                       sweep.controller_decays[static_cast<size_t>(run.controller)],
                       run.observer >= 0
                           ? fmt::format(", alpha_obs = {:.2f}",
                                         sweep.observer_decays[static_cast<size_t>(run.observer)])
                           : "",
                       run.settling_time ? fmt::format("{:.3f} s", *run.settling_time)
                                         : fmt::format("not within {:g} s", sw.options.t_end),
                       run.iae_norm);
  };
  doc.Section("The decay-rate sweep");
  doc.Paragraph(fmt::format(
      "{} x {} rates, {} runs ({:.1f} s designing, {:.1f} s simulating) of {} on the {} plant "
      "from {}, {:g} s each. The controller is designed on the {} TS model{}. Best without "
      "observer: {}. Best pair: {}. A run that does not reach the 2% band is ranked by the "
      "integral of ||x||. {}",
      sweep.controller_decays.size(), sweep.observer_decays.size(), sweep.runs.size(),
      sweep.design_seconds, sweep.simulation_seconds, sw.controller, scenario::ToString(sw.plant),
      fmt::format("[{:g}, {:g}, {:g}, {:g}]", sw.x0(0), sw.x0(1), sw.x0(2), sw.x0(3)),
      sw.options.t_end, fuzzy::ToString(cts.ts.model),
      cts.input_bound ? fmt::format(" with an input bound of {:g} N m", *cts.input_bound)
                      : " without an input bound",
      best(sweep.best_without_observer), best(sweep.best_pair),
      internal::SweepComparison(s, sweep)));
}

void AddValidation(Document& doc, const scenario::Scenario& s, const Results& r) {
  doc.Section("Validation on MuJoCo");
  std::vector<std::vector<std::string>> rows;
  double natural = 0.0;
  std::vector<std::string> failed;
  for (const auto& e : r.validation) {
    const double diff = e.max_abs_diff ? std::max((*e.max_abs_diff)[0], (*e.max_abs_diff)[1]) : 0.0;
    const double zoh =
        e.sampling_diff ? std::max((*e.sampling_diff)[0], (*e.sampling_diff)[1]) : 0.0;
    rows.push_back({e.name, study::ToString(e.status),
                    e.max_abs_diff ? fmt::format("{:.3g}", diff) : e.message,
                    e.sampling_diff  ? fmt::format("{:.3g}", zoh)
                    : e.max_abs_diff ? "- (a discrete design: no continuous run)"
                                     : ""});
    if (e.status != study::RunStatus::kOk)
      failed.push_back(fmt::format("{} ({})", e.name, study::ToString(e.status)));
    if (!s.FindSimulation(e.name)->controller) natural = std::max(natural, diff);
  }
  doc.Paragraph(fmt::format(
      "Largest |q_mujoco - q_model| over each run, MuJoCo {} against the Euler-Lagrange model, "
      "both plants under the same digital controller (zero-order hold at the MuJoCo step unless "
      "the run is sampled), so that the difference is the plants' alone; the last column is what "
      "that sampling changes on the model against the continuous controller. "
      "{}With the velocity limit, a saturated joint is held by a generalised force at the start "
      "of each physics step, so its switches fall on step boundaries rather than on located "
      "events. {} {}",
      mujoco::MujocoVersion(),
      natural > 0.0 ? fmt::format("The natural responses agree to {:.2g} rad. ", natural) : "",
      failed.empty() ? fmt::format("All {} runs finished on both plants.", r.validation.size())
                     : fmt::format("{} of {} runs did not finish: {}.", failed.size(),
                                   r.validation.size(), fmt::join(failed, ", ")),
      internal::MultibodyComparison(s)));
  doc.Table({"run", "status", "max position difference [rad]", "sampling alone [rad]"}, rows);
}

// The runs at 1 kHz and 100 Hz beside the continuous ones.
std::vector<std::vector<std::string>> PeriodRows(const Results& r) {
  const auto at = [](const study::PeriodStudy& st, double T) -> const study::PeriodRun* {
    for (const auto& run : st.sampled) {
      if (run.sample_time && std::abs(*run.sample_time - T) <= 1e-12) return &run;
    }
    return nullptr;
  };
  const auto settling = [](const study::PeriodRun* run) {
    if (run == nullptr) return std::string("-");
    if (run->status != study::RunStatus::kOk) return std::string(study::ToString(run->status));
    return run->settling_time ? fmt::format("{:.3f}", *run->settling_time) : std::string("never");
  };
  const auto peak = [](const study::PeriodRun* run) {
    return run != nullptr && run->status == study::RunStatus::kOk
               ? fmt::format("{:.4g}", run->peak_torque)
               : std::string("-");
  };
  std::vector<std::vector<std::string>> rows;
  for (const auto& st : r.periods) {
    const study::PeriodRun* fast = at(st, kFast);
    const study::PeriodRun* slow = at(st, kSlow);
    rows.push_back({st.simulation, scenario::ToString(st.plant), settling(&st.continuous),
                    settling(fast), settling(slow), peak(&st.continuous), peak(fast), peak(slow)});
  }
  return rows;
}

void AddSampling(Document& doc, const Results& r, bool thesis) {
  doc.Section("Sampled-data control");
  doc.Paragraph(
      "Every strategy as a digital controller would run it: the sensors read at each sample, the "
      "torque held until the next (zero-order hold). T* is the largest sample period for which "
      "the sampled linearised loop is stable at every shorter period: the spectral radius of the "
      "exact discrete loop (matrix exponentials) crossing 1, found by a scan and bisection. For "
      "TS-PDC controllers it is the largest period at which one quadratic Lyapunov function "
      "certifies the ZOH-discretised TS vertices (Tanaka & Wang's discrete conditions): a "
      "certificate of the discretised model, which holds the premises and the gravity "
      "compensation over a period, not of the sampled arm itself." +
      std::string(thesis ? " The thesis simulates every controller in continuous time and does "
                           "not ask this question."
                         : ""));
  doc.Table({"strategy", "T* [s]", "how", "settling +10 % at T [s]"},
            internal::SampleTimeRows(r.sampling));
  if (!r.periods.empty()) {
    doc.Paragraph(
        "Each distinct run with a continuous design, on its plant (MuJoCo's on the analytic "
        "model), continuous and sampled at 1 kHz and 100 Hz (ideal sensors, no delay); the "
        "figures sampling_settling and sampling_torque draw the whole range from 5 kHz to "
        "20 Hz. Settling of the joint positions (each within 2 % of its initial error); a run "
        "repeated for another figure is listed once, under its first simulation.");
    doc.Table({"run", "plant", "settling, continuous [s]", "at 1 kHz", "at 100 Hz",
               "peak |u|, continuous [N m]", "at 1 kHz", "at 100 Hz"},
              PeriodRows(r));
  }
}

// The regions of attraction, ranked by certified volume (then by measured fraction).
void AddRegions(Document& doc, const scenario::Scenario& s, const Results& r) {
  if (r.regions.empty()) return;
  const auto fraction = [](const study::RoaEntry& e) {
    return e.samples.empty() ? 0.0 : static_cast<double>(e.converged) / e.samples.size();
  };
  const auto volume = [](const study::RoaEntry& e) {
    return e.certified ? e.certified->Volume() : -1.0;
  };
  std::vector<const study::RoaEntry*> by_volume;
  for (const auto& e : r.regions) by_volume.push_back(&e);
  std::stable_sort(by_volume.begin(), by_volume.end(), [&](const auto* a, const auto* b) {
    return volume(*a) != volume(*b) ? volume(*a) > volume(*b) : fraction(*a) > fraction(*b);
  });
  // Ties share a rank: 1 + the number of strategies strictly better.
  const auto rank_of = [&](const study::RoaEntry* e) {
    return 1 + std::count_if(r.regions.begin(), r.regions.end(),
                             [&](const study::RoaEntry& o) { return fraction(o) > fraction(*e); });
  };
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < by_volume.size(); ++i) {
    const study::RoaEntry& e = *by_volume[i];
    // The scenario's runs of this strategy that start inside its certified set.
    int inside = 0, runs = 0;
    for (const auto& spec : s.simulations) {
      if (spec.controller != e.controller || spec.observer != e.observer) continue;
      ++runs;
      if (e.certified) inside += e.certified->Contains(spec.x0 - e.center);
    }
    rows.push_back({e.certified ? fmt::format("{}", i + 1) : "-", fmt::format("{}", rank_of(&e)),
                    e.name, e.certified ? fmt::format("{:.3g}", e.certified->Volume()) : "none",
                    e.riccati_level ? fmt::format("{:.3g}", e.riccati_level->Volume()) : "-",
                    fmt::format("{:.1f} % of {}", 100.0 * fraction(e), e.samples.size()),
                    fmt::format("{}", e.certified_violations),
                    e.certified ? fmt::format("{} of {}", inside, runs)
                                : fmt::format("- ({} run{})", runs, runs == 1 ? "" : "s"),
                    e.certified ? e.certified->method : e.reason});
  }
  const study::RoaOptions& o = r.roa_options;
  doc.Section("Regions of attraction: from where each strategy brings the arm back");
  doc.Paragraph(fmt::format(
      "Certified: the largest ellipsoid {{x' P x <= c}} on which V = x' P x provably decreases, "
      "from the exact TS embedding of the arm in its box (every vertex of the polytopic "
      "inclusion, trace of P^-1 maximised by the LMIs, the level raised to the box, torque and "
      "velocity limits, re-checked by eigenvalues); volume in rad^2 (rad/s)^2. For an LQR also "
      "the classical estimate with its Riccati P. Measured: {0} x {0} initial states on the "
      "(q1, q2) grid at rest and {1} seeded random states (seed {2}) in the box, each run {3:g} "
      "s on the {4} plant; converged: within {5:g} of the operating point at the end. Every "
      "sampled state inside a certified set must converge and decrease V along its run "
      "(violations, which would fail the report loudly). Observer-based strategies start their "
      "observer at the operating point; only their state-feedback loop is certified. The "
      "figures roa_NAME draw each basin with the certified slice and the scenario's initial "
      "states; roa_certified overlays the certified slices.{6}",
      o.grid, o.samples, o.seed, o.t_end, scenario::ToString(o.plant), o.converged_radius,
      internal::IsThesisScenario(s)
          ? " The thesis compares strategies from one or two initial states each and does not ask "
            "this question; the last columns but one say whether its runs start inside the "
            "certified sets."
          : ""));
  doc.Table({"rank by certified volume", "rank by measured fraction", "strategy",
             "certified volume", "Riccati-level volume", "converged (measured)", "violations",
             "runs starting inside", "method or reason"},
            rows);
}

void AddIdentification(Document& doc, const scenario::Scenario& s,
                       const study::IdentificationStudy& st, const std::vector<Figure>& figures,
                       const fs::path& figdir) {
  const scenario::IdentificationSpec& spec = *st.spec;
  const ident::Identification& id = st.identification;
  doc.Section("Identification: the arm's model from its measured motion");
  doc.Paragraph(fmt::format(
      "The thesis's first future work, run as a test would be run on the real arm. An excitation "
      "of {} harmonics per joint over {:g} s (designed on [plant] for the smallest condition "
      "number of the scaled regressor within the joint, velocity and torque limits: {:.3g}) is "
      "followed {} time(s) on the true arm ({}) by a computed-torque controller at {:g} s with "
      "encoders of {:.3g} rad and angle noise of {:.2g} rad; it stays within {:.3g} / {:.3g} rad "
      "of the reference. The {} recorded samples are identified as armctl identify would: "
      "Savitzky-Golay derivatives (window {}), the equations averaged over blocks of {} "
      "samples on both sides, two-stage weighted least squares. Residual of those equations "
      "{:.3g} / {:.3g} N m rms. "
      "The 95 % intervals are the estimate +- 1.96 std; 'error / std' is (estimate - truth) / "
      "std, which is within 3 for every parameter of a sound test.",
      spec.harmonics, spec.duration, st.excitation.condition_number, spec.periods,
      scenario::ToString(spec.plant), spec.sampling.sample_time, spec.sampling.sensor.q_resolution,
      spec.sampling.sensor.noise_std(0), st.tracking_error(0), st.tracking_error(1), id.samples,
      id.half_windows.empty() ? 0 : 2 * id.half_windows.front() + 1, id.block, id.residual_rms(0),
      id.residual_rms(1)));
  std::vector<std::vector<std::string>> rows;
  const model::BaseParameters model_base = model::BaseOf(s.plant);
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    rows.push_back({std::string(info.name), std::string(info.unit),
                    fmt::format("{:.6g}", model_base(i)), fmt::format("{:.6g}", st.truth(i)),
                    fmt::format("{:.6g}", id.value(i)),
                    fmt::format("{:.6g} .. {:.6g}", id.value(i) - 1.959964 * id.std(i),
                                id.value(i) + 1.959964 * id.std(i)),
                    fmt::format("{:+.2f}", st.error_in_std(i))});
  }
  doc.Table({"parameter", "unit", "[plant] (the model)", "true arm", "identified", "95 % interval",
             "error / std"},
            rows);
  for (const auto& flag : id.flags) doc.Paragraph("Flag: " + flag);
  for (const auto& f : figures) {
    if (f.name != "identification_fit") continue;
    if (const auto ref = DrawnFigure(f, figdir)) doc.Figure(ref->path, ref->caption, ref->png);
  }
  if (st.skipped) {
    doc.Paragraph("The designs were not compared: " + *st.skipped + ".");
  } else {
    std::vector<std::vector<std::string>> runs;
    for (const auto& c : st.runs) {
      runs.push_back({c.simulation, study::OutcomeText(c.nominal), study::OutcomeText(c.identified),
                      study::OutcomeText(c.truth)});
    }
    doc.Paragraph(
        "Each simulation on the true arm, with every controller and observer designed on the "
        "model ([plant]), on the identified arm and on the true arm itself (the best an "
        "identification can give). Settling: ||x - target|| inside 2 % of its peak.");
    doc.Table({"run", "designed on [plant]", "designed on the identified arm",
               "designed on the true arm"},
              runs);
  }
}

// What the document and the summary both show, derived once from the results.
struct Findings {
  Verdict verdict;
  std::vector<internal::Claim> claims;
  std::vector<internal::GainComparison> gains;
};

// Stage 9: the document, drawn from the scenario, the results and the findings only: the
// answer first (the comparison, the thesis's claims, the animation), then the studies behind
// it. It writes no data: Summary holds it.
Document BuildDocument(const scenario::Scenario& s, const Results& r, const Findings& findings,
                       const std::vector<Figure>& figures, const fs::path& figdir) {
  const bool thesis = internal::IsThesisScenario(s);
  Document doc(thesis ? "armctl: the thesis recomputed" : fmt::format("armctl: {}", s.name));
  doc.Paragraph(fmt::format("Scenario '{}'{}. MuJoCo {}.", s.name,
                            s.description.empty() ? "" : " (" + s.description + ")",
                            mujoco::MujocoVersion()));
  internal::AddRecommendation(doc, findings.verdict);
  std::optional<Document::FigureRef> pareto;
  for (const auto& f : figures) {
    if (f.name == "pareto") pareto = DrawnFigure(f, figdir);
  }
  internal::AddComparison(doc, findings.verdict, pareto);
  internal::AddClaims(doc, findings.claims);
  internal::AddArmPlayer(doc, s, r.runs, r.starts);
  internal::AddModelSection(doc, s);
  internal::AddGainComparison(doc, findings.gains);
  AddStrategies(doc, r, thesis);
  AddFuzzyDesigns(doc, s, r);
  AddFigures(doc, s, figures, r, figdir);
  if (r.sweep) AddSweep(doc, s, *r.sweep);
  if (!r.validation.empty()) AddValidation(doc, s, r);
  AddSampling(doc, r, thesis);
  AddRegions(doc, s, r);
  if (r.robustness) internal::AddRobustness(doc, s, *r.robustness);
  if (r.identification) AddIdentification(doc, s, *r.identification, figures, figdir);
  if (const auto departures = internal::Departures(s); !departures.empty()) {
    doc.Section("Where armctl departs from the thesis, and why");
    doc.List(departures);
  }
  if (!r.missing.empty()) {
    doc.Section("What could not be made");
    doc.List(r.missing);
  }
  return doc;
}

// Every run's samples: runs/NAME.csv, and the comparison's runs in runs/common/.
void WriteRunCsvs(const Results& r, const io::OutputFolder& out) {
  for (const auto& run : r.runs) {
    if (!run.skipped && run.result.t.size() > 0) {
      out.Write(internal::RunCsvPath(run, false), study::ToCsv(run.result));
    }
  }
  for (const auto& run : r.starts.runs) {
    if (!run.skipped && run.result.t.size() > 0) {
      out.Write(internal::RunCsvPath(run, true), study::ToCsv(run.result));
    }
  }
}

// summary.json: every study's data, from the results and the findings alone (the document is
// drawn from the same data, never the other way round).
nlohmann::json Summary(const scenario::Scenario& s, const Results& r, const Findings& findings) {
  nlohmann::json summary = {{"scenario", s.name}, {"mujoco_version", mujoco::MujocoVersion()}};
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(s.plant, study::UprightConfiguration());
  summary["linearization"] = {{"A", io::MatrixToJson(lin.sys.A)},
                              {"B", io::MatrixToJson(lin.sys.B)},
                              {"eigenvalues", io::ComplexVectorToJson(lin.sys.A.eigenvalues())}};
  summary["controllers"] = nlohmann::json::object();
  summary["observers"] = nlohmann::json::object();
  for (const auto& d : r.designs.controllers) {
    if (d.ok()) summary["controllers"][d.name] = ToJson(d);
  }
  for (const auto& d : r.designs.observers) {
    if (d.ok()) summary["observers"][d.name] = ToJson(d);
  }
  summary["simulations"] = nlohmann::json::object();
  for (const auto& run : r.runs) summary["simulations"][run.spec->name] = ToJson(run);
  summary["comparison"] = ToJson(findings.verdict);
  if (!findings.claims.empty()) {
    summary["comparison"]["thesis_claims"] = internal::ClaimsJson(findings.claims);
  }
  if (!findings.gains.empty()) {
    summary["thesis_gain_comparison"] = internal::GainComparisonJson(findings.gains);
  }
  if (r.sweep) {
    summary["sweep"] = {{"controller_decays", r.sweep->controller_decays},
                        {"observer_decays", r.sweep->observer_decays},
                        {"runs", r.sweep->runs.size()}};
  }
  if (!r.validation.empty()) {
    nlohmann::json v = nlohmann::json::object();
    for (const auto& e : r.validation) {
      v[e.name] = {{"status", study::ToString(e.status)},
                   {"sample_time", e.sample_time},
                   {"max_abs_diff",
                    e.max_abs_diff ? nlohmann::json(*e.max_abs_diff) : nlohmann::json(nullptr)},
                   {"sampling_diff",
                    e.sampling_diff ? nlohmann::json(*e.sampling_diff) : nlohmann::json(nullptr)}};
    }
    summary["validation"] = std::move(v);
  }
  nlohmann::json sampling = nlohmann::json::object(), periods = nlohmann::json::object();
  for (const auto& e : r.sampling) sampling[e.name] = ToJson(e);
  for (const auto& st : r.periods) periods[st.simulation] = ToJson(st);
  summary["sampling"] = std::move(sampling);
  summary["sample_periods"] = std::move(periods);
  if (!r.regions.empty()) {
    nlohmann::json roa = nlohmann::json::object();
    for (const auto& e : r.regions) roa[e.name] = ToJson(e, r.roa_options);
    summary["roa"] = std::move(roa);
  }
  if (r.robustness) summary["robustness"] = ToJson(*r.robustness);
  if (r.identification) {
    summary["identification"] = ToJson(r.identification->identification, s.plant);
    summary["identification"]["validation"] = ToJson(*r.identification);
  }
  summary["missing"] = r.missing;
  return summary;
}

}  // namespace

ReproduceResult Reproduce(const scenario::Scenario& s, const ReproduceOptions& o,
                          const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Progress say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  // Preflight: names, then the output folder (checked and staged before any work).
  RequireDistinctFigureNames(s);
  if (s.robot) return internal::ReproduceRobot(s, o, say);
  io::OutputFolder out(o.out, "reproduce");

  Results r = RunStudies(s, o, say);

  say(o.gnuplot ? "[8/9] comparing, drawing figures"
                : "[8/9] comparing; figures written, not drawn (no gnuplot)");
  const Findings findings{CompareStrategies(s, r), internal::ThesisClaims(s, r.runs, r.validation),
                          internal::CompareGains(s, r.designs)};
  const std::vector<Figure> figures = BuildFigures(s, r, findings.verdict);
  const unsigned cores = o.threads == 0 ? std::thread::hardware_concurrency() : o.threads;
  WriteFigures(figures, out, o.gnuplot, std::clamp(cores, 1u, 8u));
  if (!o.gnuplot) {
    r.missing.push_back("figures: not drawn (no gnuplot requested); the scripts are in figures/");
  }

  say("[9/9] writing report.md, report.html, summary.json");
  const nlohmann::json summary = Summary(s, r, findings);
  const Document doc = BuildDocument(s, r, findings, figures, out.staging() / "figures");
  if (r.sweep) out.Write("sweep.csv", study::SweepCsv(*r.sweep));
  WriteRunCsvs(r, out);
  out.Write("report.md", doc.Markdown());
  out.Write("report.html", doc.Html());
  out.Write("summary.json", summary.dump(2));
  out.Commit();  // the staging folder swapped with the old report (armctl's, re-checked)

  ReproduceResult result;
  result.out = o.out;
  result.figures = o.gnuplot ? static_cast<int>(figures.size()) : 0;
  result.missing = std::move(r.missing);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace armctl::report
