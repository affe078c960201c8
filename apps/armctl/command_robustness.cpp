// armctl robustness: every simulation on arms sampled from [uncertainty]
// (study/robustness.hpp).

#include <fmt/format.h>

#include <cstdint>
#include <nlohmann/json.hpp>

#include "armctl/io/output_folder.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/robustness.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct RobustnessArgs {
  std::vector<std::string> only;
  std::optional<int> samples;
  std::optional<std::uint64_t> seed;
  unsigned threads = 0;
  int search_runs = 200;
  bool no_certify = false;
  std::string out;
  bool json = false;
};

std::string EntryText(const study::RobustnessEntry& e) {
  if (e.skipped) return fmt::format("{:<16} not run: {}\n", e.simulation, *e.skipped);
  const int n = static_cast<int>(e.samples.size());
  const auto value = [](const study::MetricSummary& m, const char* format) {
    return m.count > 0 ? fmt::format(fmt::runtime(format), m.median, m.p95, m.max)
                       : std::string("-");
  };
  std::string text = fmt::format(
      "{:<16} {:>5}/{:<5} ({:5.1f} %)  settling {}  peak |u| {}\n", e.simulation, e.succeeded, n,
      n > 0 ? 100.0 * e.succeeded / n : 0.0, value(e.settling_time, "{:.3f} / {:.3f} / {:.3f} s"),
      value(e.peak_torque, "{:.4g} / {:.4g} / {:.4g} N m"));
  if (e.runs_not_optimal > 0) {
    text += fmt::format("{:<16} {} of {} runs with QP solves short of the optimum\n", "",
                        e.runs_not_optimal, n);
  }
  if (const auto& w = e.worst_case) {
    text += fmt::format(
        "{:<16} worst arm of the local search ({} runs): {}\n", "", w->runs,
        study::OutcomeText(w->status, w->success, w->settling_time, w->final_error_norm));
  }
  if (const auto& c = e.certificate) {
    text += fmt::format("{:<16} robust stability: {}\n", "", study::CertificateText(*c));
  }
  return text;
}

int RunRobustness(const GlobalOptions& global, const RobustnessArgs& args) {
  const cluster::Cluster& cluster = ClusterOf(global);
  const scenario::Scenario s = LoadSelectedScenario(global);
  study::RobustnessOptions o;
  o.only = args.only;
  o.samples = args.samples;
  if (args.seed) o.seed = *args.seed;
  o.threads = cluster::ThreadsPerRank(args.threads);
  o.worst_case_runs = args.search_runs;
  o.certify = !args.no_certify;
  if (!s.uncertainty) {
    throw std::invalid_argument(
        fmt::format("{}: the scenario has no [uncertainty] table: nothing to sample", s.source));
  }
  // The output folder is checked (and staged) before any work, by the rank that writes it.
  std::optional<io::OutputFolder> folder;
  OnRoot(cluster, [&] {
    if (!args.out.empty()) folder.emplace(args.out, "robustness");
  });
  const study::DesignSet designs = study::DesignAll(s, cluster);
  std::vector<std::pair<std::string, std::string>> flags = {{"worst-case runs", "--search-runs"}};
  if (args.samples) flags.emplace_back("samples", "--samples");
  const study::RobustnessStudy study =
      NamingFlags(flags, [&] { return study::AnalyseRobustness(s, designs, o, cluster); });
  // A design a selected run needs that failed is a refusal, as in simulate.
  for (const auto& e : study.entries) {
    if (!e.skipped) continue;
    const scenario::SimulationSpec& spec = *s.FindSimulation(e.simulation);
    if (spec.controller) RequireDesigned(*designs.FindController(*spec.controller));
    if (spec.observer) RequireDesigned(*designs.FindObserver(*spec.observer));
  }
  if (!cluster.root()) return kOk;  // rank 0 holds the whole study and writes it
  if (args.json) {
    fmt::print("{}\n", nlohmann::json{{"robustness", report::ToJson(study)}}.dump(2));
  } else {
    std::string text = fmt::format(
        "{} arms sampled ({}, seed {}) over {}; each simulation's controllers and observers "
        "designed on the nominal arm. Succeeded: the joint positions settled, each within 2 % of "
        "its initial error (at least 1e-3 rad) to t_end. Metrics: median / p95 / max over the arms "
        "that succeeded\n",
        study.samples, scenario::ToString(study.spec->distribution), study.seed,
        fmt::join(
            [&] {
              std::vector<std::string> names;
              for (const auto& p : study.spec->parameters) {
                names.push_back(fmt::format("{} in [{:g}, {:g}]", p.name, p.min, p.max));
              }
              return names;
            }(),
            ", "));
    for (const auto& e : study.entries) text += EntryText(e);
    fmt::print("{}", text);
  }
  if (folder) {
    folder->Write("samples.csv", study::RobustnessCsv(study));
    folder->Commit();
  }
  return kOk;
}

}  // namespace

void RegisterRobustnessCommands(CLI::App& app, const GlobalOptions& global,
                                std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<RobustnessArgs>();
  CLI::App* cmd = app.add_subcommand(
      "robustness", "every simulation on arms sampled from the scenario's [uncertainty] table");
  cmd->add_option("--only", args->only, "run only these simulations (repeatable)");
  cmd->add_option("--samples", args->samples, "sampled arms (default: [uncertainty] samples)");
  AddSeedOption(cmd, "--seed", &args->seed,
                "seed of the sampled arms (default: [uncertainty] seed)");
  AddThreadsOption(cmd, &args->threads, kThreadsHelp);
  cmd->add_option("--search-runs", args->search_runs,
                  "runs of the worst-case search per simulation (200; 0: no search)");
  cmd->add_flag("--no-certify", args->no_certify,
                "skip certified robust stability (one LMI problem per controller)");
  AddOutOption(cmd, &args->out,
               "write samples.csv (one row per simulation and arm) into this folder (a new, "
               "empty or armctl-written folder, replaced whole)");
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunRobustness(global, *args); });
}

}  // namespace armctl::cli
