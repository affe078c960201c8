// armctl sweep: the decay-rate sweep of thesis section 4.6.

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "armctl/io/output_folder.hpp"
#include "armctl/study/sweep.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct SweepArgs {
  std::string out;
  bool json = false;
  bool quick = false;
  unsigned threads = 0;
};

nlohmann::json RunJson(const study::SweepResult& r, const std::optional<size_t>& k) {
  if (!k) return nullptr;
  const study::SweepRun& run = r.runs[*k];
  return {{"alpha_cl", r.controller_decays[static_cast<size_t>(run.controller)]},
          {"alpha_obs", run.observer >= 0
                            ? nlohmann::json(r.observer_decays[static_cast<size_t>(run.observer)])
                            : nlohmann::json(nullptr)},
          {"settling_time",
           run.settling_time ? nlohmann::json(*run.settling_time) : nlohmann::json(nullptr)},
          {"iae_norm", run.iae_norm},
          {"peak_torque", run.peak_torque}};
}

int RunSweepCommand(const GlobalOptions& global, const SweepArgs& args) {
  const cluster::Cluster& cluster = ClusterOf(global);
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl sweep");
  if (!s.sweep)
    throw std::invalid_argument(fmt::format("{}: the scenario has no [sweep] table", s.source));
  std::optional<io::OutputFolder> folder;
  OnRoot(cluster, [&] {
    if (!args.out.empty()) folder.emplace(args.out, "sweep");
  });
  // The progress bar counts this rank's runs; it is drawn by rank 0 alone.
  const study::SweepResult r = study::RunSweep(
      s, cluster::ThreadsPerRank(args.threads),
      cluster.root() ? TerminalProgressBar("sweep") : std::function<void(size_t, size_t)>(),
      args.quick ? 10.0 : 1.0, cluster);
  if (!cluster.root()) return kOk;  // rank 0 holds every run and writes them
  size_t designs_ok = 0;
  for (bool ok : r.controller_ok) designs_ok += ok;
  for (bool ok : r.observer_ok) designs_ok += ok;
  if (folder) {
    folder->Write("sweep.csv", study::SweepCsv(r));
    folder->Commit();
  }
  if (args.json) {
    const nlohmann::json out = {
        {"controller_decays", r.controller_decays},
        {"observer_decays", r.observer_decays},
        {"certified_designs", designs_ok},
        {"runs", r.runs.size()},
        {"best_without_observer", RunJson(r, r.best_without_observer)},
        {"best_pair", RunJson(r, r.best_pair)},
        {"design_seconds", r.design_seconds},
        {"simulation_seconds", r.simulation_seconds},
        {"csv", args.out.empty()
                    ? nlohmann::json(nullptr)
                    : nlohmann::json((std::filesystem::path(args.out) / "sweep.csv").string())}};
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }
  const auto describe = [&](const char* what, const std::optional<size_t>& k) {
    if (!k) return fmt::format("{}: no run finished\n", what);
    const study::SweepRun& run = r.runs[*k];
    return fmt::format(
        "{}: alpha_cl = {:.3g}{}, settling time {}, integral |x| {:.4g}, peak |u| {:.4g} N m\n",
        what, r.controller_decays[static_cast<size_t>(run.controller)],
        run.observer >= 0 ? fmt::format(", alpha_obs = {:.3g}",
                                        r.observer_decays[static_cast<size_t>(run.observer)])
                          : "",
        run.settling_time ? fmt::format("{:.3f} s", *run.settling_time)
                          : std::string("not within the run"),
        run.iae_norm, run.peak_torque);
  };
  fmt::print(
      "sweep: {} controller and {} observer rates, {} certified designs, {} runs ({:.1f} s "
      "designing, {:.1f} s simulating)\n{}{}",
      r.controller_decays.size(), r.observer_decays.size(), designs_ok, r.runs.size(),
      r.design_seconds, r.simulation_seconds,
      describe("best without observer", r.best_without_observer),
      describe("best pair", r.best_pair));
  return kOk;
}

}  // namespace

std::function<void(size_t, size_t)> TerminalProgressBar(std::string label) {
  if (::isatty(STDERR_FILENO) != 1) return {};
  return [label = std::move(label)](size_t done, size_t total) {
    if (done % 50 != 0 && done != total) return;
    const int width = 40;
    const int filled = static_cast<int>(width * done / total);
    fmt::print(stderr, "\r{} [{:<{}}] {}/{} runs", label,
               std::string(static_cast<size_t>(filled), '#'), width, done, total);
    if (done == total) fmt::print(stderr, "\n");
  };
}

void RegisterSweepCommands(CLI::App& app, const GlobalOptions& global,
                           std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sweep =
      app.add_subcommand("sweep", "the decay-rate sweep of section 4.6 ([sweep] table)");
  AddOutOption(sweep, &args->out,
               "write sweep.csv (the whole grid) into this folder (a new, empty or "
               "armctl-written folder, replaced whole)");
  AddThreadsOption(sweep, &args->threads, kThreadsHelp);
  sweep->add_flag("--quick", args->quick, "a 10 times coarser grid");
  sweep->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(sweep, [&global, args] { return RunSweepCommand(global, *args); });
}

}  // namespace armctl::cli
