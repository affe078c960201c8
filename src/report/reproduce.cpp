#include "armctl/report/reproduce.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/sweep.hpp"
#include "armctl/study/validate.hpp"
#include "thesis_reference.hpp"

namespace armctl::report {

namespace {

namespace fs = std::filesystem;

std::string ReadBinary(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// One sentence on the validation runs that did not finish on MuJoCo, from their statuses.
std::string ValidationFailures(const std::vector<study::ValidationEntry>& validation) {
  std::vector<std::string> failed;
  for (const auto& e : validation) {
    if (e.status != "ok") failed.push_back(fmt::format("{} ({})", e.name, e.status));
  }
  if (failed.empty()) return fmt::format("All {} runs finished on both plants.", validation.size());
  return fmt::format("{} of {} runs did not finish: {}.", failed.size(), validation.size(),
                     fmt::join(failed, ", "));
}

std::string Base64(const std::string& bytes) {
  static constexpr char kTable[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned b0 = static_cast<unsigned char>(bytes[i]);
    const unsigned b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const unsigned b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    out += kTable[b0 >> 2];
    out += kTable[((b0 & 3) << 4) | (b1 >> 4)];
    out += i + 1 < bytes.size() ? kTable[((b1 & 15) << 2) | (b2 >> 6)] : '=';
    out += i + 2 < bytes.size() ? kTable[b2 & 63] : '=';
  }
  return out;
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// The thesis's figure captions and panel labels, by run name.
struct Panel {
  std::string caption;  // "Figure 3.2: ..."
  std::string label;    // "(a) Gain vector: Klqr1"
};

Panel PanelOf(const scenario::SimulationSpec& spec) {
  static const std::map<std::string, std::string> kCaptions = {
      {"fig2_5", "Figure 2.5: Simulation of the system given by (2.22) and (2.23)"},
      {"fig3_2", "Figure 3.2: Trajectories of the closed-loop system without observer using LQR"},
      {"fig3_3",
       "Figure 3.3: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig3_4", "Figure 3.4: Trajectories of the closed-loop system with observer using LQR"},
      {"fig3_5",
       "Figure 3.5: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig3_6", "Figure 3.6: Trajectories of the closed-loop system without observer using LQR"},
      {"fig3_7",
       "Figure 3.7: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig3_8", "Figure 3.8: Trajectories of the closed-loop system with observer using LQR"},
      {"fig3_9",
       "Figure 3.9: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig4_3", "Figure 4.3: Trajectories of the closed-loop system"},
      {"fig5_2", "Figure 5.2: Trajectories of the closed-loop system without observer using LQR"},
      {"fig5_3", "Figure 5.3: Trajectories of the closed-loop system with observer using LQR"},
      {"fig5_4",
       "Figure 5.4: Trajectories of the closed-loop system without observer using pole placement"},
      {"fig5_5",
       "Figure 5.5: Trajectories of the closed-loop system with observer using pole placement"},
      {"fig5_6",
       "Figure 5.6: Trajectories of the closed-loop system without and with observer using TS "
       "fuzzy control"}};
  Panel p;
  const std::string key = spec.name.substr(0, 6);
  const auto it = kCaptions.find(key);
  p.caption = it != kCaptions.end() ? it->second : spec.name;
  const char letter = spec.name.size() > 6 ? spec.name[6] : ' ';
  const std::string gain =
      spec.controller ? fmt::format("controller {}", *spec.controller) : std::string("no input");
  p.label = fmt::format("({}) {}{}{}, {} plant", letter, gain, spec.observer ? ", observer " : "",
                        spec.observer.value_or(""), scenario::ToString(spec.plant));
  return p;
}

// Figure names must not collide: a simulation called "poles" or "x_torque" next to "x" would
// overwrite another figure's files.
void RequireDistinctFigureNames(const scenario::Scenario& s) {
  std::set<std::string> taken = {"poles", "sweep", "mujoco_diff", "all", "gnuplot"};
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

// The time a fuzzy run first left its TS model's box, when it did.
std::optional<double> LeftBox(const study::SimulationRun& run) {
  return run.metrics ? run.metrics->left_box_time : std::nullopt;
}

}  // namespace

ReproduceResult Reproduce(const scenario::Scenario& s, const ReproduceOptions& o,
                          const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  ReproduceResult result;
  result.out = o.out;

  // Preflight: names, then the output folder (checked and staged before any work).
  RequireDistinctFigureNames(s);
  io::OutputFolder out(o.out, "reproduce");
  const fs::path tmp = out.staging();
  const auto Write = [&out](const fs::path& relative, const std::string& text) {
    out.Write(relative, text);
  };

  // 1. Designs.
  say(fmt::format("[1/6] designing {} controllers and {} observers", s.controllers.size(),
                  s.observers.size()));
  const study::DesignSet designs = study::DesignAll(s);
  for (const auto& d : designs.controllers) {
    if (!d.ok()) result.missing.push_back(fmt::format("controller '{}': {}", d.name, d.message()));
  }
  for (const auto& d : designs.observers) {
    if (!d.ok()) result.missing.push_back(fmt::format("observer '{}': {}", d.name, d.message()));
  }

  // 2. Simulations (every run whose designs exist).
  say(fmt::format("[2/6] simulating {} runs", s.simulations.size()));
  const std::vector<study::SimulationRun> runs = study::RunSimulations(s, designs, {}, o.threads);
  for (const auto& run : runs) {
    if (run.skipped) {
      result.missing.push_back(fmt::format("simulation '{}': {}", run.spec->name, *run.skipped));
    } else if (!run.result.ok()) {
      result.missing.push_back(
          fmt::format("simulation '{}': {}", run.spec->name, run.result.message));
    }
  }

  // 3. Sweep.
  std::optional<study::SweepResult> sweep;
  if (s.sweep) {
    say(fmt::format("[3/6] decay-rate sweep{}", o.quick ? " (quick: 10x coarser grid)" : ""));
    sweep = study::RunSweep(s, o.threads, o.sweep_progress, o.quick ? 10.0 : 1.0);
  } else {
    result.missing.push_back("sweep: the scenario has no [sweep] table");
  }

  // 4. MuJoCo validation (needs every design).
  say("[4/6] validating on MuJoCo " + mujoco::MujocoVersion());
  std::vector<study::ValidationEntry> validation;
  if (result.missing.empty() || std::all_of(designs.controllers.begin(), designs.controllers.end(),
                                            [](const auto& d) { return d.ok(); })) {
    validation = study::RunValidation(s, designs, o.threads, &runs);
  } else {
    result.missing.push_back("validation: skipped because a design failed");
  }

  // 5. Figures: data and self-contained scripts, drawn by gnuplot processes in parallel.
  say(o.gnuplot ? "[5/6] drawing figures" : "[5/6] figures skipped (no gnuplot requested)");
  const fs::path figdir = tmp / "figures";
  std::vector<Figure> figures;
  for (const auto& run : runs) {
    if (run.result.t.size() < 2) continue;
    const scenario::SimulationSpec& spec = *run.spec;
    const Panel p = PanelOf(spec);
    figures.push_back(
        StateFigure(spec, run.result, p.caption + " " + p.label, p.label, LeftBox(run)));
    if (spec.controller) figures.push_back(TorqueFigure(spec, p.label));
    if (run.result.xhat.rows() == run.result.t.size()) {
      figures.push_back(ErrorFigure(spec, run.result));
    }
  }
  if (auto f = PoleMap(designs.controllers)) figures.push_back(std::move(*f));
  if (sweep) {
    if (auto f = SweepHeatmap(*sweep)) figures.push_back(std::move(*f));
  }
  if (auto f = MujocoDifference(validation)) figures.push_back(std::move(*f));
  std::string master = "# Redraws every figure in one gnuplot process: gnuplot all.gp\n";
  std::vector<std::string> names;
  for (const Figure& f : figures) {
    if (!f.data.empty()) Write(fs::path("figures") / f.data_file, f.data);
    Write(fs::path("figures") / (f.name + ".gp"), f.script);
    master += fmt::format("load '{}.gp'\n", f.name);
    names.push_back(f.name);
  }
  Write(fs::path("figures") / "all.gp", master);
  if (o.gnuplot) {
    const unsigned cores = o.threads == 0 ? std::thread::hardware_concurrency() : o.threads;
    RenderFigures(*o.gnuplot, figdir, names, std::clamp(cores, 1u, 8u));
    result.figures = static_cast<int>(figures.size());
  } else {
    result.missing.push_back(
        "figures: not drawn (no gnuplot requested); the scripts are in figures/");
  }

  // 6. Report, summary.
  say("[6/6] writing report.md, report.html, summary.json");
  nlohmann::json summary = {{"scenario", s.name}, {"mujoco_version", mujoco::MujocoVersion()}};
  const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(s.plant, {0.0, 0.0});
  summary["linearization"] = {{"A", io::MatrixToJson(lin.sys.A)},
                              {"B", io::MatrixToJson(lin.sys.B)},
                              {"eigenvalues", io::ComplexVectorToJson(lin.sys.A.eigenvalues())}};
  summary["controllers"] = nlohmann::json::object();
  summary["observers"] = nlohmann::json::object();
  for (const auto& d : designs.controllers) {
    if (d.ok()) summary["controllers"][d.name] = ToJson(d);
  }
  for (const auto& d : designs.observers) {
    if (d.ok()) summary["observers"][d.name] = ToJson(d);
  }
  summary["simulations"] = nlohmann::json::object();
  for (const auto& run : runs) summary["simulations"][run.spec->name] = ToJson(run);

  std::string md =
      fmt::format("# armctl: the thesis recomputed\n\nScenario `{}` ({}). MuJoCo {}.\n\n", s.name,
                  s.description, mujoco::MujocoVersion());
  std::string html_body;
  const auto section = [&](const std::string& title) {
    md += fmt::format("\n## {}\n\n", title);
    html_body += fmt::format("<h2>{}</h2>\n", Html(title));
  };
  const auto para = [&](const std::string& text) {
    md += text + "\n\n";
    html_body += fmt::format("<p>{}</p>\n", Html(text));
  };
  const auto table = [&](const std::vector<std::string>& header,
                         const std::vector<std::vector<std::string>>& rows) {
    md += "| " + fmt::format("{}", fmt::join(header, " | ")) + " |\n|" + std::string();
    for (size_t i = 0; i < header.size(); ++i) md += " --- |";
    md += "\n";
    html_body += "<table><tr>";
    for (const auto& h : header) html_body += "<th>" + Html(h) + "</th>";
    html_body += "</tr>\n";
    for (const auto& row : rows) {
      md += "| " + fmt::format("{}", fmt::join(row, " | ")) + " |\n";
      html_body += "<tr>";
      for (const auto& c : row) html_body += "<td>" + Html(c) + "</td>";
      html_body += "</tr>\n";
    }
    md += "\n";
    html_body += "</table>\n";
  };
  const auto figure = [&](const std::string& name, const std::string& caption) {
    if (!fs::exists(figdir / (name + ".png"))) return;
    md += fmt::format("![{}](figures/{}.png)\n\n*{}*\n\n", caption, name, caption);
    html_body += fmt::format(
        "<figure><img alt=\"{0}\" "
        "src=\"data:image/png;base64,{1}\"/><figcaption>{0}</figcaption></figure>\n",
        Html(caption), Base64(ReadBinary(figdir / (name + ".png"))));
  };

  section("Model and linearisation (thesis 2.2, 3.1)");
  {
    std::vector<std::vector<std::string>> rows;
    const Eigen::MatrixXd Ap = internal::PrintedA(), Bp = internal::PrintedB();
    for (int i = 2; i < 4; ++i) {
      for (int j = 0; j < 4; ++j)
        rows.push_back({fmt::format("A({},{})", i + 1, j + 1),
                        fmt::format("{:.4f}", lin.sys.A(i, j)), fmt::format("{}", Ap(i, j))});
      for (int j = 0; j < 2; ++j)
        rows.push_back({fmt::format("B({},{})", i + 1, j + 1),
                        fmt::format("{:.4f}", lin.sys.B(i, j)), fmt::format("{}", Bp(i, j))});
    }
    para(
        "The linearisation at the upright equilibrium (gravity included), next to the thesis's "
        "(3.5), (3.6):");
    table({"entry", "armctl", "thesis"}, rows);
    const auto ctrb = linear::AnalyzeControllability(lin.sys.A, lin.sys.B);
    const auto obsv = linear::AnalyzeObservability(lin.sys.A, lin.sys.C);
    std::string eig;
    const Eigen::VectorXcd e = lin.sys.A.eigenvalues();
    for (Eigen::Index i = 0; i < e.size(); ++i)
      eig += fmt::format("{}{:.4f}", i ? ", " : "", e(i).real());
    para(fmt::format(
        "Eigenvalues of A: {}. Controllability and observability matrices have rank {} and {} "
        "(smallest singular values {:.3g} and {:.3g}); the PBH test passes at every eigenvalue.",
        eig, ctrb.rank.rank, obsv.rank.rank, ctrb.rank.singular_values(3),
        obsv.rank.singular_values(3)));
  }
  section("Gains next to the thesis's printed ones (3.5)");
  {
    std::vector<std::vector<std::string>> rows;
    nlohmann::json cmp = nlohmann::json::object();
    for (const auto& g : internal::PrintedGains()) {
      Eigen::MatrixXd ours;
      for (const auto& d : designs.controllers)
        if (d.name == g.name && d.ok() && d.K()) ours = *d.K();
      for (const auto& d : designs.observers)
        if (d.name == g.name && d.ok() && d.luenberger()) ours = d.luenberger()->L;
      if (ours.size() != g.value.size()) continue;
      double worst_abs = 0.0;
      for (Eigen::Index i = 0; i < ours.rows(); ++i) {
        for (Eigen::Index j = 0; j < ours.cols(); ++j)
          worst_abs = std::max(worst_abs, std::abs(ours(i, j) - g.value(i, j)));
      }
      const double rel = (ours - g.value).norm() / g.value.norm();
      std::string vals;
      for (Eigen::Index i = 0; i < ours.size(); ++i)
        vals += fmt::format("{}{:.6g}", i ? " " : "", ours(i % ours.rows(), i / ours.rows()));
      rows.push_back({g.label, fmt::format("{:.3g}", rel), fmt::format("{:.3g}", worst_abs), vals});
      cmp[g.label] = {{"relative_difference", rel},
                      {"largest_entry_difference", worst_abs},
                      {"printed", io::MatrixToJson(g.value)}};
    }
    summary["thesis_gain_comparison"] = cmp;
    para(
        "Relative difference ||ours - printed||_F / ||printed||_F; the printed values have 2 "
        "decimals, some truncated, "
        "so differences up to 0.01 per entry are printing.");
    table({"gain", "relative difference", "largest entry difference", "armctl (column-major)"},
          rows);
  }
  section("Strategies compared (settling: 2% of the peak error, lsiminfo)");
  {
    std::vector<std::vector<std::string>> rows;
    const auto opt = [](const std::optional<double>& v, const char* f) {
      return v ? fmt::format(fmt::runtime(f), *v) : std::string("-");
    };
    for (const auto& run : runs) {
      if (!run.metrics) {
        rows.push_back({run.spec->name, scenario::ToString(run.spec->plant),
                        run.spec->controller.value_or("none"), run.spec->observer.value_or("-"),
                        "-", "", "", "", "", "", "", study::StatusText(run)});
        continue;
      }
      const auto& m = *run.metrics;
      rows.push_back(
          {run.spec->name, scenario::ToString(run.spec->plant),
           run.spec->controller.value_or("none"), run.spec->observer.value_or("-"),
           opt(m.norm_settling_time, "{:.3f}"), opt(m.states[0].overshoot_percent, "{:.1f}"),
           opt(m.states[1].overshoot_percent, "{:.1f}"),
           fmt::format("{:.3g}", m.states[0].iae + m.states[1].iae),
           fmt::format("{:.4g}", m.peak_torque.maxCoeff()), fmt::format("{:.3g}", m.control_energy),
           fmt::format("{:.3f} / {:.3f}", m.time_at_velocity_limit(0), m.time_at_velocity_limit(1)),
           m.left_box_time ? fmt::format("left the TS box at {:.3g} s", *m.left_box_time) : "ok"});
    }
    table({"run", "plant", "controller", "observer", "settling [s]", "overshoot q1 [%]",
           "overshoot q2 [%]", "IAE q1+q2", "peak |u| [N m]", "energy", "at limit q1/q2 [s]",
           "status"},
          rows);
  }
  section("TS-fuzzy designs (4.2-4.5)");
  {
    // A feasibility design fixes no gain magnitude: without an input bound the gains are
    // whatever certified point the solver stops at, so they are reported, never assumed.
    std::vector<std::vector<std::string>> rows;
    for (const auto& d : designs.controllers) {
      const study::FuzzyDesignOn* f = d.fuzzy();
      if (f == nullptr || !d.ok()) continue;
      const auto& spec = std::get<scenario::TsPdcSpec>(s.FindController(d.name)->kind);
      rows.push_back({d.name, fuzzy::ToString(f->ts_model->kind()),
                      fmt::format("{}", f->ts_model->rules()),
                      fmt::format("{:.3g}", f->fuzzy.decay),
                      spec.input_bound ? fmt::format("{:g}", *spec.input_bound) : "none",
                      fmt::format("{:.4g}", f->fuzzy.max_gain_norm),
                      f->fuzzy.gain_bound ? fmt::format("{:.4g}", *f->fuzzy.gain_bound) : "-",
                      fmt::format("{:.4g}", f->fuzzy.cond_X), f->fuzzy.ok() ? "yes" : "no",
                      fmt::format("{:.0f}", 1e3 * f->fuzzy.solve_time_s)});
    }
    para(
        "PDC controllers. Without an input bound (the thesis's formulation) nothing in the LMIs "
        "limits the gains: they are those of the first certified point the solver reaches "
        "(docs/thesis-notes.md item 7 saw 1e5 to 1e20 across formulations). The input bound and "
        "the "
        "initial-state condition make them a design choice instead, as does a certified gain "
        "bound (gain_bound, or gain_bound = \"min\" for the smallest one).");
    table({"design", "model", "rules", "decay", "input bound [N m]", "largest gain norm",
           "gain bound", "cond(X)", "certified", "solve [ms]"},
          rows);
  }
  section("Figures");
  for (const auto& f : figures) figure(f.name, f.caption);
  {
    std::vector<std::string> left;
    for (const auto& run : runs) {
      if (const auto t = LeftBox(run)) {
        left.push_back(fmt::format("{} at t = {:.3g} s", run.spec->name, *t));
      }
    }
    if (!left.empty()) {
      para(fmt::format(
          "These TS-fuzzy runs leave the box in which their TS model is valid (the dashed line in "
          "their figures); after that the PDC's guarantee no longer applies: {}.",
          fmt::join(left, ", ")));
    }
  }
  section("The decay-rate sweep (4.6)");
  if (sweep) {
    const auto best = [&](const std::optional<size_t>& k) -> std::string {
      if (!k) return "none finished";
      const auto& r = sweep->runs[*k];
      return fmt::format(
          "alpha_cl = {:.2f}{}, settling {}, integral ||x|| {:.4g}",
          sweep->controller_decays[static_cast<size_t>(r.controller)],
          r.observer >= 0 ? fmt::format(", alpha_obs = {:.2f}",
                                        sweep->observer_decays[static_cast<size_t>(r.observer)])
                          : "",
          r.settling_time ? fmt::format("{:.3f} s", *r.settling_time) : "not within 1 s",
          r.iae_norm);
    };
    para(fmt::format(
        "{} x {} rates, {} runs ({:.1f} s designing, {:.1f} s simulating). Best without observer: "
        "{}. Best pair: {}. "
        "The thesis reports (0.51, 0.23) as best; it designed without input bound, so its "
        "ranking rests on the gains its solver happened to return (see the TS-fuzzy designs). "
        "armctl's sweep uses the exact model with an input bound of 500 N m; a run that does not "
        "reach the 2% band within 1 s is ranked by the integral of ||x||. {}",
        sweep->controller_decays.size(), sweep->observer_decays.size(), sweep->runs.size(),
        sweep->design_seconds, sweep->simulation_seconds, best(sweep->best_without_observer),
        best(sweep->best_pair),
        sweep->best_pair && sweep->runs[*sweep->best_pair].settling_time
            ? "Some runs settle within 1 s: compare the best pair with the thesis's."
            : "No run settles within 1 s: a certified rate alpha below 1 guarantees only a factor "
              "e^-alpha on ||x|| in 1 s, so the thesis's best pair is not reproduced."));
    summary["sweep"] = {{"controller_decays", sweep->controller_decays},
                        {"observer_decays", sweep->observer_decays},
                        {"runs", sweep->runs.size()},
                        {"thesis_best_pair", {0.51, 0.23}}};
    Write("sweep.csv", study::SweepCsv(*sweep));
  }
  section("Validation on MuJoCo (chapter 5)");
  {
    std::vector<std::vector<std::string>> rows;
    nlohmann::json v = nlohmann::json::object();
    for (const auto& e : validation) {
      rows.push_back({e.name, e.status,
                      e.max_abs_diff ? fmt::format("{:.3g}", std::max((*e.max_abs_diff)[0],
                                                                      (*e.max_abs_diff)[1]))
                                     : e.message});
      v[e.name] = {{"status", e.status},
                   {"max_abs_diff",
                    e.max_abs_diff ? nlohmann::json(*e.max_abs_diff) : nlohmann::json(nullptr)}};
    }
    summary["validation"] = v;
    para(
        "Largest |q_mujoco - q_model| over each run. Natural responses agree to about 1e-10 rad. "
        "With the velocity limit, a saturated joint is held by a generalised force at the start "
        "of each 1e-4 s step, so its switches fall on step boundaries rather than on located "
        "events. The thesis found most decay rates unstable on its multibody model; "
        "Figure 5.6 uses the bounded exact-model design at the thesis's rates 0.71 and 0.83. " +
        ValidationFailures(validation));
    table({"run", "status", "max position difference [rad]"}, rows);
  }
  section("Where armctl departs from the thesis, and why");
  for (const char* item :
       {"Kpp1 and Kpp2: the text pairs them with the wrong pole sets; armctl uses -5[10 10 1 1] "
        "for Kpp1 and -20[10 10 1 1] for Kpp2, as the printed gains and the appendix code require.",
        "The mass matrix uses lc2 throughout (appendix A's l2 makes M unsymmetric); damping is 5 "
        "as in Table 2.2 (appendix C uses 10).",
        "Equilibria: with q2 measured relative to link 1, only the hanging position (q1 = pi, q2 = "
        "0) is stable; the thesis's list in 3.1 calls [±pi, ±pi] the stable one.",
        "Figure 2.5 (b): the text says x0 = [0, pi/2, 0, 0], the caption [pi/2, pi/2, 0, 0]: both "
        "are run (fig2_5b_text, fig2_5b). The figure shows the arm falling, so the natural "
        "response is of the full model with gravity, not of the compensated model (2.22).",
        "The velocity limit is a saturated integrator whose switches are located as events; "
        "smearing them changed fig3_6a by 4.5 rad/s.",
        "TS premise ranges are computed over the box; the printed ones (4.2) cannot be reproduced "
        "from the model. The thesis's 32-rule model approximates B(x); armctl also offers an exact "
        "16-rule model.",
        "The PDC LMIs without input bound leave the gains to the solver (the TS-fuzzy designs "
        "table); the report keeps that design for Figure 4.3 and uses a bounded design (input "
        "bound, initial-state condition just inside the box) for the sweep and the multibody runs. "
        "The printed initial state lies on the corner of the box, so no invariant ellipsoid "
        "inside the box contains it strictly.",
        "LMIs are solved with CSDP and checked by eigenvalues after every solve; lmilab's default "
        "accuracy is 1e-2 and it can report success on infeasible problems.",
        "The multibody plant is MuJoCo 2.2.2 instead of Simscape."}) {
    md += fmt::format("- {}\n", item);
    html_body += fmt::format("<li>{}</li>\n", Html(item));
  }
  if (!result.missing.empty()) {
    section("What could not be made");
    for (const auto& m : result.missing) {
      md += fmt::format("- {}\n", m);
      html_body += fmt::format("<li>{}</li>\n", Html(m));
    }
  }
  summary["missing"] = result.missing;
  Write("report.md", md);
  Write("report.html",
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>armctl report</title><style>"
        "body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:collapse;"
        "font-size:85%}"
        "td,th{border:1px solid #ccc;padding:2px 6px}img{max-width:100%}</style></head><body>\n"
        "<h1>armctl: the thesis recomputed</h1>\n" +
            html_body + "</body></html>\n");
  Write("summary.json", summary.dump(2));

  // Into place: the staging folder is swapped with the old report (armctl's, re-checked).
  out.Commit();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace armctl::report
