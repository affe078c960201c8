// Commands about the model itself: scenario, equilibria, linearize (thesis ch. 2 and 3.1).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "armctl/io/json.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/equilibria.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/report/figures.hpp"
#include "armctl/report/reproduce.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

nlohmann::json StructuralJson(const linear::StructuralTest& t) {
  nlohmann::json pbh = nlohmann::json::array();
  for (const auto& e : t.pbh) {
    pbh.push_back({{"eigenvalue", {e.eigenvalue.real(), e.eigenvalue.imag()}},
                   {"min_singular_value", e.min_singular_value},
                   {"relative_min_singular_value", e.relative_min_singular_value},
                   {"passes", e.passes}});
  }
  return {{"rank_tolerance", t.rank.tolerance},
          {"pbh", pbh},
          {"pbh_passes", t.pbh_passes},
          {"warnings", t.warnings}};
}

// `stacked` names the matrix of the PBH test's norm: "[A B]" for controllability, "[A; C]"
// for observability.
std::string StructuralText(const char* name, const linear::StructuralTest& t, int n,
                           const char* stacked) {
  std::string out =
      fmt::format("{}: Kalman rank {} of {} (tolerance {:.3g}), PBH {}\n", name, t.rank.rank, n,
                  t.rank.tolerance, t.pbh_passes ? "passes at every eigenvalue" : "FAILS");
  out += "  singular values:";
  for (Eigen::Index i = 0; i < t.rank.singular_values.size(); ++i) {
    out += fmt::format(" {:.6g}", t.rank.singular_values(i));
  }
  out += fmt::format("\n  PBH sigma_min/||{}||_F per eigenvalue:", stacked);
  for (const auto& e : t.pbh) {
    out += fmt::format(" {}: {:.3g}", linear::FormatComplex(e.eigenvalue),
                       e.relative_min_singular_value);
  }
  out += "\n";
  for (const auto& w : t.warnings) out += fmt::format("  warning: {}\n", w);
  return out;
}

int RunScenario(const GlobalOptions& global) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  fmt::print("{}", scenario::ToToml(s));
  return kOk;
}

int RunEquilibria(const GlobalOptions& global, bool json) {
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl equilibria");
  const linear::EquilibriumSet set = linear::ZeroInputEquilibria(s.plant);
  if (json) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& e : set.points) {
      points.push_back({{"x", io::VectorToJson(e.x)},
                        {"description", e.description},
                        {"stability", linear::ToString(e.stability)},
                        {"eigenvalues", io::ComplexVectorToJson(e.eigenvalues)}});
    }
    nlohmann::json out = {{"equilibria", points}, {"continuum", set.continuum}};
    if (!set.note.empty()) out["note"] = set.note;
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }
  std::string text = "Zero-input equilibria of (2.12) (q in rad, velocities zero):\n";
  for (const auto& e : set.points) {
    text += fmt::format("  q = [{:.4f}, {:.4f}]  {:<36} {}\n    eigenvalues: {}\n", e.x(0), e.x(1),
                        e.description, linear::ToString(e.stability),
                        linear::FormatComplexList(e.eigenvalues));
  }
  if (!set.note.empty()) text += fmt::format("note: {}\n", set.note);
  fmt::print("{}", text);
  return kOk;
}

int RunLinearize(const GlobalOptions& global, const std::vector<double>& at, bool json) {
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl linearize");
  if (at.size() != 2 || !std::isfinite(at[0]) || !std::isfinite(at[1])) {
    throw std::invalid_argument("--at: expected two finite angles q1,q2 in rad");
  }
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(s.plant, Eigen::Vector2d(at[0], at[1]));
  const linear::StateSpace& sys = lin.sys;
  const Eigen::VectorXcd eig = sys.A.eigenvalues();
  const linear::StructuralTest ctrb = linear::AnalyzeControllability(sys.A, sys.B);
  const linear::StructuralTest obsv = linear::AnalyzeObservability(sys.A, sys.C);

  if (json) {
    const nlohmann::json out = {
        {"scenario", s.name},
        {"A", io::MatrixToJson(sys.A)},
        {"B", io::MatrixToJson(sys.B)},
        {"C", io::MatrixToJson(sys.C)},
        {"D", io::MatrixToJson(sys.D)},
        {"x0", io::VectorToJson(lin.x0)},
        {"u0", io::VectorToJson(lin.u0)},
        {"eigenvalues", io::ComplexVectorToJson(eig)},
        {"ctrb", io::MatrixToJson(ctrb.matrix)},
        {"obsv", io::MatrixToJson(obsv.matrix)},
        {"ctrb_rank", ctrb.rank.rank},
        {"obsv_rank", obsv.rank.rank},
        {"ctrb_singular_values", io::VectorToJson(ctrb.rank.singular_values)},
        {"obsv_singular_values", io::VectorToJson(obsv.rank.singular_values)},
        {"ctrb_details", StructuralJson(ctrb)},
        {"obsv_details", StructuralJson(obsv)},
    };
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }

  std::string text = fmt::format(
      "Linearisation of scenario '{}' about x0 = [{:.6g}, {:.6g}, 0, 0], u0 = G(q0) = [{:.6g}, "
      "{:.6g}] N m\n(deviation model dxdot = A dx + B du, y = C dx; thesis (3.5)-(3.8))\n\n",
      s.name, lin.x0(0), lin.x0(1), lin.u0(0) + 0.0, lin.u0(1) + 0.0);
  text += linear::FormatMatrix("A", sys.A) + "\n" + linear::FormatMatrix("B", sys.B) + "\n" +
          linear::FormatMatrix("C", sys.C, 0) + "\n";
  text += fmt::format("eigenvalues of A: {}\n\n", linear::FormatComplexList(eig));
  text +=
      linear::FormatMatrix("controllability matrix Pc = [B AB A^2B A^3B]", ctrb.matrix, 2) + "\n";
  text += StructuralText("controllability", ctrb, sys.states(), "[A B]") + "\n";
  text +=
      linear::FormatMatrix("observability matrix Oo = [C; CA; CA^2; CA^3]", obsv.matrix, 2) + "\n";
  text += StructuralText("observability", obsv, sys.states(), "[A; C]");
  fmt::print("{}", text);
  return kOk;
}

struct ReproduceArgs {
  std::string out = "out/thesis";
  bool force = false;  // accepted; it never widens what may be replaced (see the help)
  bool no_figures = false;
  bool quick = false;
  unsigned threads = 0;
};

int RunReproduce(const GlobalOptions& global, const ReproduceArgs& args) {
  // gnuplot first: a missing program is found before any computation.
  std::optional<std::filesystem::path> gnuplot;
  if (!args.no_figures) {
    gnuplot = report::FindGnuplot();
    if (!gnuplot) {
      throw std::invalid_argument(
          "gnuplot: not found on PATH; install the Debian package gnuplot-nox "
          "(scripts/install-deps does), or pass --no-figures");
    }
  }
  if (const std::string why = io::OutputFolderRefusal(args.out); !why.empty()) {
    throw io::FilesystemError(args.out, why);
  }
  const scenario::Scenario s = LoadSelectedScenario(global);
  report::ReproduceOptions o;
  o.out = args.out;
  o.gnuplot = gnuplot;
  o.quick = args.quick;
  o.threads = args.threads;
  o.sweep_progress = TerminalProgressBar("sweep");
  fmt::print(stderr, "reproduce: scenario '{}' into {}\n", s.name, o.out.string());
  const report::ReproduceResult r =
      report::Reproduce(s, o, [](const std::string& line) { fmt::print(stderr, "{}\n", line); });
  for (const auto& m : r.missing) fmt::print(stderr, "reproduce: missing: {}\n", m);
  fmt::print("{}: report.md, report.html, summary.json and {} figures ({:.1f} s)\n", r.out.string(),
             r.figures, r.seconds);
  return kOk;
}

}  // namespace

const cluster::Cluster& ClusterOf(const GlobalOptions& options) {
  return options.cluster != nullptr ? *options.cluster : cluster::LocalCluster();
}

scenario::Scenario LoadSelectedScenario(const GlobalOptions& options) {
  if (options.scenario_path.empty()) return scenario::ThesisScenario();
  const cluster::Cluster& cluster = ClusterOf(options);
  if (cluster.size() == 1) return scenario::LoadScenarioFile(options.scenario_path);
  std::string text;
  OnRoot(cluster, [&] { text = scenario::ReadScenarioFile(options.scenario_path); });
  cluster.Broadcast(&text);
  return scenario::ParseScenario(text, options.scenario_path);
}

scenario::Scenario LoadTwoLinkScenario(const GlobalOptions& options, std::string_view command) {
  scenario::Scenario s = LoadSelectedScenario(options);
  if (s.robot) {
    throw std::invalid_argument(fmt::format(
        "{}: works on the 2-link [plant] only for now; {} names a [robot] ({} joints): its "
        "designs and runs are armctl design and simulate, its model armctl robot FILE",
        command, s.source, s.joints()));
  }
  return s;
}

void OnRoot(const cluster::Cluster& cluster, const std::function<void()>& stage) {
  if (cluster.size() == 1) {
    stage();
    return;
  }
  std::exception_ptr failure;
  std::string code = "0";
  if (cluster.root()) {
    try {
      stage();
    } catch (...) {
      failure = std::current_exception();
      code = std::to_string(FailureOf(failure).exit_code);
    }
  }
  cluster.Broadcast(&code);
  if (failure) std::rethrow_exception(failure);
  if (code != "0") throw cluster::RootFailed(std::stoi(code));
}

void RegisterModelCommands(CLI::App& app, const GlobalOptions& global,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  CLI::App* scenario =
      app.add_subcommand("scenario", "print the resolved scenario (defaults filled in) as TOML");
  commands.emplace_back(scenario, [&global] { return RunScenario(global); });

  auto equilibria_json = std::make_shared<bool>(false);
  CLI::App* equilibria =
      app.add_subcommand("equilibria", "the four zero-input equilibria and their stability");
  equilibria->add_flag("--json", *equilibria_json, "one JSON object on stdout");
  commands.emplace_back(
      equilibria, [&global, equilibria_json] { return RunEquilibria(global, *equilibria_json); });

  auto at = std::make_shared<std::vector<double>>(std::vector<double>{0.0, 0.0});
  auto linearize_json = std::make_shared<bool>(false);
  CLI::App* linearize = app.add_subcommand(
      "linearize", "A, B, C, D about a configuration; controllability and observability");
  linearize->add_option("--at", *at, "configuration q1,q2 in rad (default 0,0: upright)")
      ->delimiter(',')
      ->expected(2);
  linearize->add_flag("--json", *linearize_json, "one JSON object on stdout");
  commands.emplace_back(linearize, [&global, at, linearize_json] {
    return RunLinearize(global, *at, *linearize_json);
  });

  auto rargs = std::make_shared<ReproduceArgs>();
  CLI::App* reproduce = app.add_subcommand(
      "reproduce", "recompute the whole thesis: figures, report.md, report.html, summary.json");
  AddOutOption(reproduce, &rargs->out, "output folder (default out/thesis)");
  reproduce->add_flag("--force", rargs->force,
                      "accepted for old scripts; armctl replaces only a folder it wrote (its "
                      ".armctl-output marker) or an empty one, with or without --force");
  reproduce->add_flag("--no-figures", rargs->no_figures,
                      "write the figures' data and gnuplot scripts but draw nothing (no gnuplot)");
  reproduce->add_flag("--quick", rargs->quick, "a 10 times coarser sweep");
  AddThreadsOption(reproduce, &rargs->threads, "worker threads (default: all cores)");
  commands.emplace_back(reproduce, [&global, rargs] { return RunReproduce(global, *rargs); });
}

}  // namespace armctl::cli
