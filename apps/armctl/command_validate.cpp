// armctl mjcf and armctl validate: the MuJoCo plant of chapter 5.

#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/study/validate.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

int RunMjcf(const GlobalOptions& global, double timestep) {
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl mjcf");
  if (!(timestep >= scenario::kMinMujocoTimestep && timestep <= scenario::kMaxMujocoTimestep)) {
    throw std::invalid_argument(fmt::format("--timestep: must be in [{:g}, {:g}] s (got {:g})",
                                            scenario::kMinMujocoTimestep,
                                            scenario::kMaxMujocoTimestep, timestep));
  }
  const std::string xml = mujoco::ArmMjcf(s.plant, timestep);
  mujoco::MujocoModel check(s.plant, timestep);  // it must compile before it is printed
  fmt::print("{}", xml);
  return kOk;
}

int RunValidate(const GlobalOptions& global, bool json) {
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl validate");
  const study::DesignSet designs = study::DesignAll(s);
  for (const auto& d : designs.controllers) RequireDesigned(d);
  for (const auto& d : designs.observers) RequireDesigned(d);
  const auto entries = study::RunValidation(s, designs);
  // A run that did not finish on either plant makes the command a refusal (exit 3), as for
  // simulate: every entry is still reported.
  std::string failures;
  for (const auto& e : entries) {
    if (e.status != study::RunStatus::kOk) {
      failures += fmt::format("{}simulation '{}' {}: {}", failures.empty() ? "" : "; ", e.name,
                              study::ToString(e.status), e.message);
    }
  }
  const auto finish = [&] {
    if (!failures.empty()) throw NumericalRefusal(failures);
    return kOk;
  };
  if (json) {
    nlohmann::json out = {{"mujoco_version", mujoco::MujocoVersion()},
                          {"validation", nlohmann::json::object()}};
    for (const auto& e : entries) {
      out["validation"][e.name] = {
          {"status", study::ToString(e.status)},
          {"message", e.message},
          {"sample_time", e.sample_time},
          {"max_abs_diff",
           e.max_abs_diff ? nlohmann::json(*e.max_abs_diff) : nlohmann::json(nullptr)},
          {"sampling_diff",
           e.sampling_diff ? nlohmann::json(*e.sampling_diff) : nlohmann::json(nullptr)}};
    }
    fmt::print("{}\n", out.dump(2));
    return finish();
  }
  std::string text = fmt::format(
      "MuJoCo {} against the Euler-Lagrange model, both under the same sampled controller: "
      "largest |difference| over each run; the last two columns are what sampling alone changes "
      "on the model (sampled against continuous)\n"
      "{:<14} {:<7} {:>9} {:>11} {:>11} {:>11} {:>11} {:>12} {:>12}\n",
      mujoco::MujocoVersion(), "simulation", "status", "T [s]", "q1 [rad]", "q2 [rad]",
      "dq1 [rad/s]", "dq2 [rad/s]", "ZOH q [rad]", "ZOH dq [r/s]");
  for (const auto& e : entries) {
    if (e.max_abs_diff) {
      const auto& d = *e.max_abs_diff;
      const auto& z = e.sampling_diff;
      // A discrete design has no continuous run to compare with.
      const std::string zoh = z ? fmt::format("{:>12.3e} {:>12.3e}", std::max((*z)[0], (*z)[1]),
                                              std::max((*z)[2], (*z)[3]))
                                : fmt::format("{:>12} {:>12}", "discrete", "design");
      text +=
          fmt::format("{:<14} {:<7} {:>9.3g} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {}\n", e.name,
                      study::ToString(e.status), e.sample_time, d[0], d[1], d[2], d[3], zoh);
    } else {
      text += fmt::format("{:<14} {:<7} {}\n", e.name, study::ToString(e.status), e.message);
    }
  }
  fmt::print("{}", text);
  return finish();
}

}  // namespace

void RegisterValidateCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto timestep = std::make_shared<double>(1e-4);
  CLI::App* mjcf = app.add_subcommand("mjcf", "print the arm as a MuJoCo MJCF model");
  mjcf->add_option("--timestep", *timestep, "physics time step, s (default 1e-4)");
  commands.emplace_back(mjcf, [&global, timestep] { return RunMjcf(global, *timestep); });
  auto json = std::make_shared<bool>(false);
  CLI::App* validate = app.add_subcommand(
      "validate", "every nonlinear run on the analytic model and on MuJoCo, side by side");
  validate->add_flag("--json", *json, "one JSON object on stdout");
  commands.emplace_back(validate, [&global, json] { return RunValidate(global, *json); });
}

}  // namespace armctl::cli
