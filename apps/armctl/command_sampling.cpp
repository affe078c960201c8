// armctl sampling: how slowly each controller may sample (study/sampling.hpp).

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "armctl/report/json_export.hpp"
#include "armctl/study/sampling.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct SamplingArgs {
  std::vector<std::string> only;
  std::optional<double> delay;
  bool json = false;
};

std::string EntryText(const study::SamplingEntry& e) {
  if (e.skipped) return fmt::format("{:<18} not analysed: {}\n", e.name, *e.skipped);
  const auto& a = *e.analysis;
  if (e.design_sample_time) {
    const std::string radius =
        a.scan.empty() ? std::string() : fmt::format(" (spectral radius {:.6g})", a.scan[0].second);
    return fmt::format("{:<18} a discrete design at T = {:g} s: {} there{}\n", e.name,
                       *e.design_sample_time, a.max_stable_sample_time ? "stable" : "NOT stable",
                       radius);
  }
  const std::string t_max =
      !a.max_stable_sample_time ? std::string("unstable at every period scanned")
      : a.stable_over_scan
          ? fmt::format(">= {:.4g} s (stable over the scan)", *a.max_stable_sample_time)
          : fmt::format("{:.6g} s", *a.max_stable_sample_time);
  const std::string degraded =
      !a.max_stable_sample_time     ? std::string("not measured (no stable period)")
      : !e.simulation               ? std::string("no simulation runs it")
      : !e.continuous_settling_time ? fmt::format("{}: does not settle continuously", *e.simulation)
      : e.degraded_10pct_sample_time
          ? fmt::format("{:.4g} s on {}", *e.degraded_10pct_sample_time, *e.simulation)
          : fmt::format("not up to T* on {}", *e.simulation);
  return fmt::format("{:<18} T* = {:<32} settling +10 %: {}\n", e.name, t_max, degraded);
}

int RunSamplingCommand(const GlobalOptions& global, const SamplingArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  study::DesignSet designs;
  const std::vector<study::SamplingEntry> entries = NamingFlags({{"delay", "--delay"}}, [&] {
    return study::AnalyseSampling(s, {args.only, args.delay, 0}, &designs);
  });
  for (const auto& d : designs.controllers) RequireDesigned(d);
  for (const auto& d : designs.observers) RequireDesigned(d);
  if (args.json) {
    nlohmann::json out = {{"sampling", nlohmann::json::object()}};
    for (const auto& e : entries) out["sampling"][e.name] = report::ToJson(e);
    fmt::print("{}\n", out.dump(2));
    return kOk;
  }
  std::string text = fmt::format(
      "largest stable sample period T* of each sampled linearised loop{}, and the period at "
      "which the settling time on the nonlinear arm is 10 % longer\n",
      args.delay ? fmt::format(" (torques {} s after their sample)", *args.delay) : "");
  for (const auto& e : entries) text += EntryText(e);
  fmt::print("{}", text);
  return kOk;
}

}  // namespace

void RegisterSamplingCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<SamplingArgs>();
  CLI::App* sampling = app.add_subcommand(
      "sampling", "the largest stable sample period of each controller (and observer pair)");
  sampling->add_option(
      "--only", args->only,
      "analyse only these controllers (each with its pairs) or pairs, as controller+observer "
      "(repeatable)");
  sampling->add_option("--delay", args->delay,
                       "s: every torque applies this long after its sample (default 0)");
  sampling->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(sampling, [&global, args] { return RunSamplingCommand(global, *args); });
}

}  // namespace armctl::cli
