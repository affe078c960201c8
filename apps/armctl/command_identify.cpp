// armctl identify: the base parameters of an arm from its measured motion (ident/).

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "armctl/ident/identification.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl_build_info.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct IdentifyArgs {
  std::vector<std::string> data;
  std::optional<int> window;
  std::string out;
  bool json = false;
};

// A number, or null where it is not finite (an unexcited parameter's deviation).
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// 95 % interval half-width of a normal estimate.
constexpr double kZ95 = 1.959964;

nlohmann::json ToJson(const ident::Identification& id, const model::ArmParameters& like) {
  nlohmann::json base = nlohmann::json::object(), plant = nlohmann::json::object();
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    base[std::string(info.name)] = {
        {"value", id.value(i)}, {"std", Finite(id.std(i))}, {"unit", info.unit}};
    plant[std::string(info.name)] = id.value(i);
  }
  plant["l2"] = like.l2;
  plant["g"] = like.g;
  nlohmann::json arm = nullptr;
  if (id.arm) {
    arm = nlohmann::json::object();
    for (const auto& f : model::ArmParameterFields())
      arm[std::string(f.name)] = (*id.arm).*f.member;
  }
  return {{"identification",
           {{"base_parameters", base},
            {"plant", plant},
            {"arm", arm},
            {"condition_number", Finite(id.condition_number)},
            {"residual_rms", std::sqrt(id.residual_rms.squaredNorm() / 2.0)},
            {"residual_rms_per_joint", {id.residual_rms(0), id.residual_rms(1)}},
            {"samples", id.samples},
            {"half_window", id.half_windows.empty() ? 0 : id.half_windows.front()},
            {"ill_conditioned", id.ill_conditioned},
            {"flags", id.flags}}}};
}

std::string Text(const ident::Identification& id) {
  std::string s = fmt::format(
      "{} samples, differentiator window {}, condition number {}, "
      "residual {:.4g} / {:.4g} N m (joint 1 / 2)\n",
      id.samples, 2 * id.half_windows.front() + 1,
      std::isfinite(id.condition_number) ? fmt::format("{:.3g}", id.condition_number)
                                         : std::string("infinite"),
      id.residual_rms(0), id.residual_rms(1));
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    s += fmt::format("  {:<4} = {:>12.6g} +- {:<10.3g} {:<10} (95 %: {:.6g} .. {:.6g})\n",
                     info.name, id.value(i), id.std(i), info.unit, id.value(i) - kZ95 * id.std(i),
                     id.value(i) + kZ95 * id.std(i));
  }
  for (const auto& flag : id.flags) s += "  ! " + flag + "\n";
  return s;
}

// The identified arm as a scenario that loads as it is: [plant] by its base parameters.
std::string IdentifiedToml(const ident::Identification& id, const model::ArmParameters& like,
                           const std::vector<std::string>& files) {
  const std::string commit = ARMCTL_GIT_COMMIT;
  std::string s = fmt::format(
      "# The arm identified by armctl identify (armctl {}{}):\n# {} samples, condition number "
      "{:.3g}, torque residual {:.4g} / {:.4g} N m.\n# Beside each base parameter, its 95 % "
      "interval (value +- 1.96 std).\n",
      ARMCTL_VERSION, commit.empty() ? "" : ", git " + commit, id.samples, id.condition_number,
      id.residual_rms(0), id.residual_rms(1));
  s += "name = \"identified\"\n";
  // JSON's string escapes are TOML's: the file names arrive quoted and escaped.
  s += "description = " +
       nlohmann::json("identified from " + fmt::format("{}", fmt::join(files, ", "))).dump() +
       "\n\n[plant]\n";
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    s += fmt::format("{} = {}  # {}, {:.6g} .. {:.6g}\n", info.name, id.value(i), info.unit,
                     id.value(i) - kZ95 * id.std(i), id.value(i) + kZ95 * id.std(i));
  }
  s += fmt::format("l2 = {}  # m, not identifiable from joint motion: as given\n", like.l2);
  s += fmt::format("g = {}  # m/s^2\n", like.g);
  // The robustness study's arms: each parameter normal about its estimate with its standard
  // deviation ([uncertainty]'s normal has sigma = (max - min) / 6), truncated at 3 sigma.
  s += "\n# The estimate's uncertainty, for armctl robustness: normal, sigma = the std.\n"
       "[uncertainty]\n";
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    const double lo =
        i >= 5 ? std::max(0.0, id.value(i) - 3.0 * id.std(i)) : id.value(i) - 3.0 * id.std(i);
    s += fmt::format("{} = {{ min = {}, max = {} }}\n", info.name, lo,
                     id.value(i) + 3.0 * id.std(i));
  }
  s += "distribution = \"normal\"\nsamples = 1000\n";
  return s;
}

int RunIdentify(const GlobalOptions& global, const IdentifyArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  if (args.data.empty()) throw std::invalid_argument("--data: give at least one motion file");
  if (args.window && !(*args.window >= 3 && *args.window <= 10000)) {
    throw std::invalid_argument(fmt::format(
        "--window: the half-width must be in [3, 10000] samples (got {})", *args.window));
  }
  std::vector<ident::MotionData> data;
  for (const auto& file : args.data) data.push_back(ident::ReadMotionCsv(file));
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "identify");  // checked before the fit
  ident::IdentifyOptions options;
  options.half_window = args.window;
  const ident::Identification id = ident::Identify(data, s.plant, options);
  if (args.json) {
    fmt::print("{}\n", ToJson(id, s.plant).dump(2));
  } else {
    fmt::print("{}", Text(id));
  }
  if (id.ill_conditioned || !id.arm) {
    throw NumericalRefusal(fmt::format("identify: the data do not determine a physical arm ({}){}",
                                       id.flags.front(), folder ? ": nothing written" : ""));
  }
  if (folder) {
    const std::string toml = IdentifiedToml(id, s.plant, args.data);
    try {  // what is written must load as it is
      (void)scenario::ParseScenario(toml, "identified.toml");
    } catch (const scenario::ScenarioError& e) {
      throw NumericalRefusal(
          fmt::format("identify: the identified arm's scenario would not load "
                      "({}): nothing written",
                      e.what()));
    }
    folder->Write("identified.toml", toml);
    folder->Commit();
  }
  return kOk;
}

}  // namespace

void RegisterIdentifyCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify", "the arm's base parameters from measured motion (CSV t,q1,q2,u1,u2)");
  cmd->add_option("--data", args->data, "a motion file (repeatable: identified together)")
      ->required();
  cmd->add_option("--window", args->window,
                  "the differentiator's half-width in samples (default: chosen from the data)");
  cmd->add_option("--out", args->out,
                  "write DIR/identified.toml, a scenario of the identified arm");
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunIdentify(global, *args); });
}

}  // namespace armctl::cli
