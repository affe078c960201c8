#include "robot_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/report/chain_player.hpp"
#include "armctl/report/document.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/report/verdict.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/robot_regions.hpp"
#include "armctl/study/sampling.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"
#include "comparison_section.hpp"
#include "study_sections.hpp"

namespace armctl::report::internal {

namespace {

namespace fs = std::filesystem;

struct RobotResults {
  study::DesignSet designs;
  std::vector<study::SimulationRun> runs;
  study::RoaOptions region_options;
  std::vector<study::RobotRegion> regions;
  std::optional<study::RobustnessStudy> robustness;
  std::vector<study::SamplingEntry> sampling;
  study::CommonStartRuns starts;
  std::vector<std::string> missing;
};

// The report's regions: 200 seeded samples per controller (armctl roa samples 1000 by default).
constexpr int kReportRegionSamples = 200;

std::string Optional(const std::optional<double>& v, const char* format = "{:.3g}") {
  return v ? fmt::format(fmt::runtime(format), *v) : std::string("-");
}

std::string Numbers(const Eigen::VectorXd& v) {
  std::vector<std::string> out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(fmt::format("{:.4g}", v(i)));
  return fmt::format("[{}]", fmt::join(out, ", "));
}

// "continuous" or "digital, T = 1 ms": the loop a run closes.
std::string LoopOf(const scenario::SimulationSpec& spec) {
  if (!spec.options.sampling) return "continuous";
  return fmt::format("digital, T = {:g} s", spec.options.sampling->sample_time);
}

void AddArm(Document& doc, const scenario::Scenario& s) {
  const scenario::RobotSpec& robot = *s.robot;
  const model::SerialChain& chain = robot.chain;
  doc.Section("The arm", "arm");
  double mass = 0.0;
  for (const model::ChainJoint& j : chain.joints) mass += j.inertia.mass;
  doc.Paragraph(fmt::format(
      "{}: a serial arm of {} joints read from {} ({}), {:.4g} kg moving, gravity {} m/s^2. Its "
      "motors are the file's efforts: every run's torque limit unless the run gives its own. The "
      "designs are made on its 2n-state linearisation about their configuration (at), held there "
      "by the "
      "gravity torque G(at) (an equilibrium for any configuration); the runs integrate its "
      "dynamics by the recursive Newton-Euler and composite-rigid-body algorithms (nonlinear), "
      "the linearisation (linear), or run in MuJoCo on the same arm written as MJCF.",
      chain.name, robot.dof(), robot.path.filename().string(), robot.format, mass,
      Numbers(chain.gravity)));
  std::vector<std::vector<std::string>> rows;
  for (const model::ChainJoint& j : chain.joints) {
    const model::JointLimits& l = j.limits;
    rows.push_back({j.name, j.type == model::JointType::kPrismatic ? "prismatic" : "revolute",
                    j.link, fmt::format("{:.4g}", j.inertia.mass), fmt::format("{:.4g}", j.damping),
                    Optional(l.effort, "{:.4g}"), Optional(l.velocity, "{:.4g}"),
                    l.lower && l.upper ? fmt::format("[{:.4g}, {:.4g}]", *l.lower, *l.upper)
                                       : std::string("-")});
  }
  doc.Table({"joint", "type", "link", "mass [kg]", "damping [N m s/rad]", "effort [N m]",
             "velocity [rad/s]", "travel [rad]"},
            rows);
}

void AddDesigns(Document& doc, const study::DesignSet& designs) {
  doc.Section("Designs", "designs");
  std::vector<std::vector<std::string>> rows;
  const auto slowest = [](const Eigen::VectorXcd& poles) {
    return poles.size() > 0 ? fmt::format("{:.4g}", poles.real().maxCoeff()) : std::string("-");
  };
  for (const study::ControllerDesign& d : designs.controllers) {
    if (!d.ok()) {
      rows.push_back({d.name, "controller", d.type(), "-", "-", "failed: " + d.message(), "-"});
      continue;
    }
    const Eigen::MatrixXd& K = *d.K();
    rows.push_back({d.name, "controller", d.type(),
                    Numbers(d.linearization.x0.head(d.linearization.u0.size())),
                    slowest(*d.closed_loop_poles()), d.stable ? "yes" : "NO",
                    fmt::format("K {}x{}, largest |K_ij| {:.4g}", K.rows(), K.cols(),
                                K.cwiseAbs().maxCoeff())});
  }
  for (const study::ObserverDesign& d : designs.observers) {
    if (!d.ok()) {
      rows.push_back({d.name, "observer", d.type(), "-", "-", "failed: " + d.message(), "-"});
      continue;
    }
    const control::ObserverDesign& l = *d.luenberger();
    rows.push_back({d.name, "observer", d.type(),
                    Numbers(d.linearization.x0.head(d.linearization.u0.size())), slowest(l.poles),
                    d.stable ? "yes" : "NO",
                    fmt::format("L {}x{}, largest |L_ij| {:.4g}", l.L.rows(), l.L.cols(),
                                l.L.cwiseAbs().maxCoeff())});
  }
  doc.Paragraph(
      "Each design's slowest pole is the largest real part of its closed-loop (controller) or "
      "estimation-error (observer) poles, 1/s; armctl design --json gives every gain and pole.");
  doc.Table({"design", "role", "type", "at [rad]", "slowest pole [1/s]", "stable", "gain"}, rows);
}

void AddRuns(Document& doc, const scenario::Scenario& s,
             const std::vector<study::SimulationRun>& runs) {
  doc.Section("Runs", "runs");
  std::vector<std::vector<std::string>> rows;
  for (const study::SimulationRun& run : runs) {
    const scenario::SimulationSpec& spec = *run.spec;
    std::vector<std::string> row = {spec.name,
                                    scenario::ToString(spec.plant),
                                    LoopOf(spec),
                                    spec.controller.value_or("none"),
                                    spec.observer.value_or("-"),
                                    study::StatusText(run)};
    if (run.metrics) {
      const sim::RunMetrics& m = *run.metrics;
      // The joint nearest its limit (the largest |u| where the run has none).
      Eigen::Index joint = 0;
      if (spec.joint_torque_limit) {
        m.peak_torque.cwiseQuotient(*spec.joint_torque_limit).maxCoeff(&joint);
      } else {
        m.peak_torque.maxCoeff(&joint);
      }
      const double peak = m.peak_torque(joint);
      const bool limited =
          spec.joint_torque_limit && std::isfinite((*spec.joint_torque_limit)(joint));
      const std::string share = limited
                                    ? fmt::format(" ({:.0f} % of its {:.4g})",
                                                  100.0 * peak / (*spec.joint_torque_limit)(joint),
                                                  (*spec.joint_torque_limit)(joint))
                                    : std::string();
      // A sinusoid never comes to rest: its run's settling is not a figure.
      const bool wave =
          spec.reference && std::holds_alternative<control::SinusoidReference>(*spec.reference);
      row.push_back(wave ? std::string("-") : Optional(m.position_settling_time));
      row.push_back(fmt::format("{:.3g}", m.final_position_error.cwiseAbs().maxCoeff()));
      row.push_back(fmt::format("{:.3g}", m.peak_tracking_error.maxCoeff()));
      row.push_back(fmt::format("{:.4g}, joint {}{}", peak, joint + 1, share));
      row.push_back(fmt::format("{:.4g}", m.control_energy));
    } else {
      row.insert(row.end(), {"-", "-", "-", "-", "-"});
    }
    rows.push_back(std::move(row));
  }
  doc.Paragraph(fmt::format(
      "Settling: every joint within 2 % of its initial error (at least 1e-3 rad) to the end; "
      "peak torque: of the joint nearest its limit (the largest |u_i| / limit_i); energy: the "
      "integral of |u|^2 (the holding torque G included); tracking: the largest |q_i - q_d,i| "
      "over the run, of the reference a run follows (q* without one: then it includes the "
      "initial error), and q* of a run that follows one is where its reference ends (a "
      "sinusoid's end is a point on the wave, and it has no settling). Each run's samples are in "
      "runs/NAME.csv (t, q1..q{0}, dq1..dq{0}, u1..u{0}, then qd1..qd{0}, the reference, where "
      "a run follows one, and the controller's own state where it has one).",
      s.joints()));
  doc.Table({"run", "plant", "loop", "controller", "observer", "status", "settling [s]",
             "|q - q*| at the end [rad]", "tracking [rad]", "peak |u| [N m]", "energy [N^2 m^2 s]"},
            rows);
}

// Runs of one strategy from one state on different plants: the engines compared. Under the
// same loop (both digital at one period) they differ only by the engines' integration; a
// continuous run against a digital one differs by the sampling as well.
void AddEngines(Document& doc, const std::vector<study::SimulationRun>& runs) {
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < runs.size(); ++i) {
    for (size_t j = i + 1; j < runs.size(); ++j) {
      const study::SimulationRun &a = runs[i], &b = runs[j];
      const scenario::SimulationSpec &sa = *a.spec, &sb = *b.spec;
      if (!study::Finished(a) || !study::Finished(b) || sa.plant == sb.plant ||
          sa.controller != sb.controller || sa.observer != sb.observer || sa.x0 != sb.x0 ||
          a.result.t.size() != b.result.t.size() ||
          (a.result.t - b.result.t).cwiseAbs().maxCoeff() >
              1e-9 * a.result.t.cwiseAbs().maxCoeff()) {
        continue;
      }
      const Eigen::Index n = a.result.u.cols();
      const double dq = (a.result.x.leftCols(n) - b.result.x.leftCols(n)).cwiseAbs().maxCoeff();
      const bool same_loop = LoopOf(sa) == LoopOf(sb);
      rows.push_back({sa.name, sb.name, same_loop ? "yes (" + LoopOf(sa) + ")" : "no",
                      fmt::format("{:.3g}", dq)});
    }
  }
  if (rows.empty()) return;
  doc.Section("The plants against each other", "engines");
  doc.Paragraph(
      "Runs of one strategy from one initial state on two plants, on the same output grid: the "
      "largest difference of any joint angle over the run. Under the same digital controller the "
      "nonlinear chain (dopri5 to rel_tol) and MuJoCo (its RK4 at mujoco_timestep) integrate the "
      "same arm and agree to their integration errors; the linearisation, or a continuous loop "
      "against a digital one, differs by its model or its sampling as well.");
  doc.Table({"run", "against", "same loop", "max |q_a - q_b| [rad]"}, rows);
}

void AddRegions(Document& doc, const RobotResults& r) {
  if (r.regions.empty()) return;
  doc.Section("Regions of attraction (sampled)", "regions");
  doc.Paragraph(fmt::format(
      "From how far off its operating point each strategy brings the arm back: {} initial "
      "states drawn uniformly (seed {}) from a box about it, each run {:g} s on the nonlinear "
      "chain under the limits of the strategy's first run (a pair's estimate starting at the "
      "operating point, the box its controller's); converged: within {:g} of the "
      "operating point at the end (rad and rad/s together). Certified sets: none ({}). armctl "
      "roa samples more.",
      r.region_options.samples, r.region_options.seed, r.region_options.t_end,
      r.region_options.converged_radius, r.regions.front().certified_reason));
  std::vector<std::vector<std::string>> rows;
  for (const study::RobotRegion& g : r.regions) {
    const Eigen::Index n = g.center.size() / 2;
    const int count = static_cast<int>(g.samples.size());
    rows.push_back({g.name, Numbers(g.box.head(n)), Numbers(g.box.tail(n)),
                    fmt::format("{} of {} ({:.1f} %)", g.converged, count,
                                100.0 * g.converged / std::max(count, 1))});
  }
  doc.Table({"strategy", "box: angles [rad]", "box: velocities [rad/s]", "converged"}, rows);
}

void AddPlayer(Document& doc, const scenario::Scenario& s,
               const std::vector<study::SimulationRun>& runs) {
  std::vector<PlayerRun> shown;
  for (const study::SimulationRun& run : runs) {
    if (!study::Finished(run) || run.result.t.size() < 2) continue;
    const scenario::SimulationSpec& spec = *run.spec;
    shown.push_back({spec.name,
                     fmt::format("{}: {} on the {} plant ({})", spec.name,
                                 spec.controller.value_or("no controller") +
                                     (spec.observer ? " + " + *spec.observer : std::string()),
                                 scenario::ToString(spec.plant), LoopOf(spec)),
                     &run.result, shown.size() < 3});
  }
  if (shown.empty()) return;
  doc.Section("Animation", "animation");
  doc.Paragraph(
      "The arm in 3-D at the angles of the runs: each link a segment between its joint frames' "
      "origins (the last to its centre of mass), z up. Drag an arm to turn the view, or pick one "
      "of the views; the trace beside it shows every joint angle over the run.");
  doc.Embed(ChainPlayerHtml(s.robot->chain, shown),
            "The 3-D animation of the runs is in report.html (it needs JavaScript).");
}

std::vector<Figure> RunFigures(const std::vector<study::SimulationRun>& runs) {
  std::vector<Figure> figures;
  for (const study::SimulationRun& run : runs) {
    if (!study::Finished(run) || run.result.t.size() < 2) continue;
    const scenario::SimulationSpec& spec = *run.spec;
    const std::string label = fmt::format("{}, {} plant, {}", spec.controller.value_or("none"),
                                          scenario::ToString(spec.plant), LoopOf(spec));
    figures.push_back(
        StateFigure(spec, run.result, "Joint angles of " + spec.name, label, std::nullopt));
    figures.push_back(TorqueFigure(spec, label));
    if (run.result.xhat.rows() == run.result.t.size())
      figures.push_back(ErrorFigure(spec, run.result));
  }
  return figures;
}

void AddFigures(Document& doc, const std::vector<study::SimulationRun>& runs,
                const std::vector<Figure>& figures, const fs::path& figdir) {
  std::map<std::string, const Figure*> by_name;
  for (const Figure& f : figures) by_name[f.name] = &f;
  bool any = false;
  for (const study::SimulationRun& run : runs) {
    std::vector<Document::FigureRef> refs;
    for (const std::string& name :
         {run.spec->name, run.spec->name + "_torque", run.spec->name + "_error"}) {
      const auto it = by_name.find(name);
      if (it == by_name.end()) continue;
      if (auto ref = DrawnFigure(*it->second, figdir)) refs.push_back(std::move(*ref));
    }
    if (refs.empty()) continue;
    if (!any) doc.Section("Figures", "figures");
    any = true;
    doc.FigureGroup(run.spec->name, std::move(refs));
  }
  if (const auto it = by_name.find("robustness_settling"); it != by_name.end()) {
    if (auto ref = DrawnFigure(*it->second, figdir)) {
      if (!any) doc.Section("Figures", "figures");
      doc.FigureGroup("robustness", {std::move(*ref)});
    }
  }
}

// How slowly each design may sample: T* of its sampled linearised loop, and the period at which
// its run on the nonlinear chain settles 10 % later.
void AddSampling(Document& doc, const std::vector<study::SamplingEntry>& entries) {
  if (entries.empty()) return;
  doc.Section("Sample periods", "sampling");
  doc.Paragraph(
      "Every design as a digital controller would run it: the angles and velocities read at each "
      "sample, the torque held until the next (zero-order hold). T* is the largest sample "
      "period for which the sampled linearised loop is stable at every shorter period (the "
      "spectral radius of the exact discrete loop crossing 1); with an observer, the observer "
      "runs continuously on the held measurements. The last column is the shortest period, up "
      "to T*, at which the strategy's first run, moved to the nonlinear chain, settles 10 % "
      "later than in continuous time.");
  doc.Table({"strategy", "T* [s]", "how", "settling +10 % at T [s]"}, SampleTimeRows(entries));
}

void AddNotMade(Document& doc) {
  doc.Section("Not made on a robot yet", "not-made");
  doc.Paragraph(
      "The 2-link arm's studies are not made on an arm of n joints yet: the decay-rate sweep and "
      "the TS-fuzzy designs (their model is the 2-link arm's), certified regions of attraction "
      "and certified robust stability (the sampled regions and arms are above), the runs at "
      "the thesis's sample periods, the MuJoCo validation of the thesis's figures, and "
      "the report's section of the identification test. A scenario with [robot] refuses "
      "their tables, and the commands refuse it. armctl export writes the designs as C for the "
      "controller board (n-state units), armctl excite designs an excitation trajectory for the "
      "arm's joints, armctl identify fits the arm's base parameters to measured motion, and "
      "armctl identify --validate runs the [identification] test on the arm's file.");
}

// The comparison: every strategy from the common starts on the nonlinear chain under the
// file's motors, scored with the regions, the sampled arms and the sample periods.
Verdict CompareOnRobot(const scenario::Scenario& s, const RobotResults& r) {
  VerdictInputs in;
  in.starts = &r.starts;
  in.designs = &r.designs;
  in.robot_regions = &r.regions;
  in.sampling = &r.sampling;
  in.robustness = r.robustness ? &*r.robustness : nullptr;
  in.scenario = &s;
  in.runs = &r.runs;
  return Compare(in);
}

nlohmann::json Summary(const scenario::Scenario& s, const RobotResults& r, const Verdict& v) {
  const model::SerialChain& chain = s.robot->chain;
  nlohmann::json joints = nlohmann::json::array();
  for (const model::ChainJoint& j : chain.joints) {
    joints.push_back({{"name", j.name},
                      {"link", j.link},
                      {"effort", j.limits.effort ? nlohmann::json(*j.limits.effort) : nullptr}});
  }
  nlohmann::json out = {{"scenario", s.name},
                        {"robot",
                         {{"name", chain.name},
                          {"file", s.robot->path.string()},
                          {"format", s.robot->format},
                          {"nq", s.joints()},
                          {"gravity", io::VectorToJson(chain.gravity)},
                          {"joints", joints}}},
                        {"controllers", nlohmann::json::object()},
                        {"observers", nlohmann::json::object()},
                        {"simulations", nlohmann::json::object()},
                        {"missing", r.missing},
                        {"roa", nlohmann::json::object()}};
  for (const auto& g : r.regions) out["roa"][g.name] = ToJson(g, r.region_options);
  out["comparison"] = ToJson(v);
  if (r.robustness) out["robustness"] = ToJson(*r.robustness);
  out["sampling"] = nlohmann::json::object();
  for (const auto& e : r.sampling) out["sampling"][e.name] = ToJson(e);
  for (const auto& d : r.designs.controllers) {
    out["controllers"][d.name] =
        d.ok() ? ToJson(d) : nlohmann::json{{"status", "failed"}, {"message", d.message()}};
  }
  for (const auto& d : r.designs.observers) {
    out["observers"][d.name] =
        d.ok() ? ToJson(d) : nlohmann::json{{"status", "failed"}, {"message", d.message()}};
  }
  for (const auto& run : r.runs) {
    nlohmann::json j = ToJson(run);
    j["csv"] = study::Finished(run) ? nlohmann::json(RunCsvPath(run, false)) : nlohmann::json();
    out["simulations"][run.spec->name] = std::move(j);
  }
  return out;
}

}  // namespace

ReproduceResult ReproduceRobot(const scenario::Scenario& s, const ReproduceOptions& o,
                               const std::function<void(const std::string&)>& say) {
  const auto t0 = std::chrono::steady_clock::now();
  io::OutputFolder out(o.out, "reproduce");
  RobotResults r;
  say(fmt::format("[1/3] designing on the {}-joint arm '{}'", s.joints(), s.robot->chain.name));
  r.designs = study::DesignAll(s);
  say(fmt::format("[2/3] running {} simulations and sampling the regions", s.simulations.size()));
  r.runs = study::RunSimulations(s, r.designs, {}, o.threads);
  for (const study::SimulationRun& run : r.runs) {
    if (!study::Finished(run)) {
      r.missing.push_back(fmt::format("simulation {}: {}", run.spec->name,
                                      run.skipped ? *run.skipped : run.result.message));
    }
  }
  r.region_options.samples = kReportRegionSamples;
  r.region_options.threads = o.threads;
  for (const study::ControllerDesign& d : r.designs.controllers) {
    if (d.ok()) {
      r.region_options.only.push_back(d.name);
    } else {
      r.missing.push_back(fmt::format("regions of {}: its design failed", d.name));
    }
  }
  std::vector<std::string> pairs;  // the pairs whose designs exist, sampled after the controllers
  for (const study::Strategy& st : study::Strategies(s)) {
    if (!st.observer) continue;
    if (const auto why = study::MissingDesign(r.designs, st.controller, st.observer)) {
      r.missing.push_back(fmt::format("regions of {}: {}", st.name, *why));
    } else {
      pairs.push_back(st.name);
    }
  }
  const std::vector<std::string> controllers = r.region_options.only;
  if (!controllers.empty()) {
    r.region_options.only.insert(r.region_options.only.end(), pairs.begin(), pairs.end());
    r.regions = study::SampleRobotRegions(s, r.region_options, r.designs);
  }
  if (s.uncertainty) r.robustness = ReportRobustness(s, r.designs, o, "[2/3] ", say, &r.missing);
  if (!controllers.empty()) {
    study::SamplingOptions so;
    so.only = controllers;  // the controllers designed, each with its pairs
    so.threads = o.threads;
    r.sampling = study::AnalyseSampling(s, so, r.designs);
  }
  say(fmt::format("[2/3] comparing {} strategies from the common starts",
                  study::Strategies(s).size()));
  r.starts = study::RunFromCommonStarts(s, r.designs, o.threads);
  const Verdict verdict = CompareOnRobot(s, r);
  say(o.gnuplot ? "[3/3] drawing figures, writing report.md, report.html, summary.json"
                : "[3/3] writing report.md, report.html, summary.json (figures not drawn)");
  std::vector<Figure> figures = RunFigures(r.runs);
  if (auto f = ParetoFigure(verdict)) figures.push_back(std::move(*f));
  if (r.robustness) {
    if (auto f = RobustnessSettling(*r.robustness)) figures.push_back(std::move(*f));
  }
  const unsigned cores = o.threads == 0 ? std::thread::hardware_concurrency() : o.threads;
  WriteFigures(figures, out, o.gnuplot, std::clamp(cores, 1u, 8u));
  if (!o.gnuplot) {
    r.missing.push_back("figures: not drawn (no gnuplot requested); the scripts are in figures/");
  }
  Document doc(fmt::format("armctl report: {}", s.name));
  if (!s.description.empty()) doc.Paragraph(s.description);
  AddRecommendation(doc, verdict);
  std::optional<Document::FigureRef> pareto;
  for (const Figure& f : figures) {
    if (f.name == "pareto") pareto = DrawnFigure(f, out.staging() / "figures");
  }
  AddComparison(doc, verdict, pareto);
  AddArm(doc, s);
  AddDesigns(doc, r.designs);
  AddRuns(doc, s, r.runs);
  AddEngines(doc, r.runs);
  AddRegions(doc, r);
  if (r.robustness) AddRobustness(doc, s, *r.robustness, &r.runs);
  AddSampling(doc, r.sampling);
  AddPlayer(doc, s, r.runs);
  AddFigures(doc, r.runs, figures, out.staging() / "figures");
  AddNotMade(doc);
  for (const study::SimulationRun& run : r.runs) {
    if (study::Finished(run)) out.Write(RunCsvPath(run, false), study::ToCsv(run.result));
  }
  for (const study::SimulationRun& run : r.starts.runs) {
    if (study::Finished(run)) out.Write(RunCsvPath(run, true), study::ToCsv(run.result));
  }
  out.Write("report.md", doc.Markdown());
  out.Write("report.html", doc.Html());
  out.Write("summary.json", Summary(s, r, verdict).dump(2));
  out.Commit();
  ReproduceResult result;
  result.out = o.out;
  result.figures = o.gnuplot ? static_cast<int>(figures.size()) : 0;
  result.missing = std::move(r.missing);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace armctl::report::internal
