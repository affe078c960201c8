// armctl simulate: the scenario's [[simulation]] runs (thesis 2.3, 3.5), in parallel.

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "armctl/io/output_folder.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/simulate.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

std::string OptionalTime(const std::optional<double>& t) {
  return t ? fmt::format("{:.3f}", *t) : std::string("never");
}

struct SimulateArgs {
  std::vector<std::string> only;
  std::string out;
  bool json = false;
  unsigned threads = 0;
};

int RunSimulate(const GlobalOptions& global, const SimulateArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  // The output folder is checked (and staged) before any work.
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "simulate");
  const study::DesignSet designs = study::DesignAll(s);
  for (const auto& name : args.only) {
    if (s.FindSimulation(name) == nullptr) {
      throw std::invalid_argument(fmt::format("--only: no simulation named '{}'", name));
    }
  }
  const std::vector<study::SimulationRun> runs =
      study::RunSimulations(s, designs, args.only, args.threads);
  // A run that was not made or did not finish makes the command a refusal (exit 3): every run
  // is still reported with its status, and no file is written.
  std::string failures;
  for (const auto& run : runs) {
    if (!study::Finished(run)) {
      failures +=
          fmt::format("{}simulation '{}' {}", failures.empty() ? "" : "; ", run.spec->name,
                      run.skipped ? "needs a failed design: " + *run.skipped : run.result.message);
    }
  }

  // Files: all or nothing, in a staged folder swapped into place at the end.
  std::map<std::string, std::string> csv_paths;
  if (folder && failures.empty()) {
    for (const auto& run : runs) {
      folder->Write(run.spec->name + ".csv", study::ToCsv(run.result));
      csv_paths[run.spec->name] =
          (std::filesystem::path(args.out) / (run.spec->name + ".csv")).string();
    }
    folder->Commit();
  }

  if (args.json) {
    nlohmann::json out = {{"simulations", nlohmann::json::object()}};
    for (const auto& run : runs) {
      nlohmann::json j = report::ToJson(run);
      j["csv"] = csv_paths.contains(run.spec->name) ? nlohmann::json(csv_paths[run.spec->name])
                                                    : nlohmann::json(nullptr);
      out["simulations"][run.spec->name] = std::move(j);
    }
    fmt::print("{}\n", out.dump(2));
  } else {
    // The name columns as wide as their longest entry, so that long names keep the columns.
    size_t name_w = 14, ctrl_w = 8, obs_w = 8, status_w = 26;
    for (const auto& run : runs) {
      name_w = std::max(name_w, run.spec->name.size());
      status_w = std::max(status_w, study::StatusText(run).size());
      ctrl_w = std::max(ctrl_w, run.spec->controller.value_or("none").size());
      obs_w = std::max(obs_w, run.spec->observer.value_or("-").size());
    }
    // A peak-torque column per joint.
    std::string peaks;
    for (int i = 1; i <= s.joints(); ++i)
      peaks += fmt::format(" {:>11}", fmt::format("peak|u{}|", i));
    std::string text = fmt::format("{:<{}} {:<9} {:<{}} {:<{}} {:<{}} {:>8} {:>10}{} {:>9}\n",
                                   "simulation", name_w, "plant", "ctrl", ctrl_w, "obs", obs_w,
                                   "status", status_w, "ts_q", "|q-q*|(T)", peaks, "energy");
    for (const auto& run : runs) {
      const std::string head = fmt::format(
          "{:<{}} {:<9} {:<{}} {:<{}} {:<{}}", run.spec->name, name_w,
          scenario::ToString(run.spec->plant), run.spec->controller.value_or("none"), ctrl_w,
          run.spec->observer.value_or("-"), obs_w, study::StatusText(run), status_w);
      if (!run.metrics) {
        text += head + "\n";
        continue;
      }
      const auto& m = *run.metrics;
      std::string peak_values;
      for (Eigen::Index i = 0; i < m.peak_torque.size(); ++i) {
        peak_values += fmt::format(" {:>11.4g}", m.peak_torque(i));
      }
      text += fmt::format(
          "{} {:>8} {:>10.3g}{} {:>9.3g}\n", head, OptionalTime(m.position_settling_time),
          m.final_position_error.cwiseAbs().maxCoeff(), peak_values, m.control_energy);
    }
    text +=
        "ts_q: settling of the joint positions, s (each within 2 % of its initial error, at "
        "least 1e-3 rad);\n|q-q*|(T): the larger joint error at the end, rad; torques N m; "
        "energy integral |u|^2 dt, N^2 m^2 s\n";
    fmt::print("{}", text);
  }
  if (!failures.empty()) {
    throw NumericalRefusal(failures + (folder ? " (no file written)" : ""));
  }
  return kOk;
}

}  // namespace

void RegisterSimulateCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* simulate = app.add_subcommand("simulate", "run the scenario's closed-loop simulations");
  simulate->add_option("--only", args->only, "run only these simulations (repeatable)");
  AddOutOption(simulate, &args->out,
               "write one CSV per run into this folder (a new, empty or armctl-written "
               "folder, replaced whole; nothing is written when a run fails)");
  AddThreadsOption(simulate, &args->threads, "worker threads (default: all cores)");
  simulate->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(simulate, [&global, args] { return RunSimulate(global, *args); });
}

}  // namespace armctl::cli
