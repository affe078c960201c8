// armctl design: every controller and observer of the scenario, each as its brief report.

#include <fmt/format.h>

#include "armctl/report/brief_report.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/design.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

int RunDesign(const GlobalOptions& global, const std::string& only, bool json) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  if (!only.empty() && s.FindController(only) == nullptr && s.FindObserver(only) == nullptr) {
    throw std::invalid_argument(
        fmt::format("--only: no controller or observer named '{}' in {}", only, s.source));
  }
  const auto wanted = [&only](const std::string& name) { return only.empty() || name == only; };

  // Design first, print after: a refusal leaves nothing half-printed.
  std::vector<study::ControllerDesign> controllers;
  std::vector<study::ObserverDesign> observers;
  for (const auto& spec : s.controllers) {
    if (!wanted(spec.name)) continue;
    controllers.push_back(study::DesignController(s, spec));
    RequireDesigned(controllers.back());
  }
  for (const auto& spec : s.observers) {
    if (!wanted(spec.name)) continue;
    observers.push_back(study::DesignObserver(s, spec));
    RequireDesigned(observers.back());
  }

  if (json) {
    nlohmann::json out = {{"controllers", nlohmann::json::object()},
                          {"observers", nlohmann::json::object()}};
    for (const auto& d : controllers) out["controllers"][d.name] = report::ToJson(d);
    for (const auto& d : observers) out["observers"][d.name] = report::ToJson(d);
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }
  std::string text;
  for (const auto& d : controllers) text += report::ToText(study::Brief(d)) + "\n";
  for (const auto& d : observers) text += report::ToText(study::Brief(d)) + "\n";
  if (text.empty()) text = "the scenario defines no controllers or observers\n";
  fmt::print("{}", text);
  return kOk;
}

}  // namespace

void RegisterDesignCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto only = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* design =
      app.add_subcommand("design", "design every controller and observer of the scenario");
  design->add_option("--only", *only, "design only the controller or observer of this name");
  design->add_flag("--json", *json, "one JSON object on stdout");
  commands.emplace_back(design, [&global, only, json] { return RunDesign(global, *only, *json); });
}

}  // namespace armctl::cli
