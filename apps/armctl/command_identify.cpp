// armctl identify: the base parameters of an arm from its measured motion (ident/).

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/ident/excitation.hpp"
#include "armctl/ident/identification.hpp"
#include "armctl/io/output_folder.hpp"
#include "armctl/report/json_export.hpp"
#include "armctl/study/identification.hpp"
#include "armctl/study/robustness.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct IdentifyArgs {
  std::vector<std::string> data;
  std::optional<int> window;
  std::string out;
  bool json = false;
  bool validate = false;
  unsigned threads = 0;
};

// 95 % interval half-width of a normal estimate.
constexpr double kZ95 = 1.959964;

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
    // A standard deviation of 0 (torques fitted exactly: no noise level, as with no torque at
    // all) or infinity (a singular regressor) says nothing about the value.
    if (!(id.std(i) > 0.0 && std::isfinite(id.std(i)))) {
      s += fmt::format("  {:<4} = not identifiable from these data (std {})\n", info.name,
                       std::isnan(id.std(i)) ? "undefined"
                       : id.std(i) > 0.0     ? "infinite"
                                             : "0: the torques are fitted exactly");
      continue;
    }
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
  const BuildInfo& build = TheBuildInfo();
  std::string s = fmt::format(
      "# The arm identified by armctl identify (armctl {}{}):\n# {} samples, condition number "
      "{:.3g}, torque residual {:.4g} / {:.4g} N m.\n# Beside each base parameter, its 95 % "
      "interval (value +- 1.96 std).\n",
      build.version, build.git_commit.empty() ? "" : ", git " + build.git_commit, id.samples,
      id.condition_number, id.residual_rms(0), id.residual_rms(1));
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

// IdentifiedToml, parsed before it is written: what is written must load as it is.
std::string CheckedIdentifiedToml(const ident::Identification& id, const model::ArmParameters& like,
                                  const std::vector<std::string>& files) {
  std::string toml = IdentifiedToml(id, like, files);
  try {
    (void)scenario::ParseScenario(toml, "identified.toml");
  } catch (const scenario::ScenarioError& e) {
    throw NumericalRefusal(fmt::format(
        "identify: the identified arm's scenario would not load ({}): nothing written", e.what()));
  }
  return toml;
}

// The recorded test as identify reads it (t,q1..qn,u1..un), shortest round-trip numbers.
std::string MotionCsv(const ident::MotionData& d) {
  const auto n = d.q.cols();
  std::string out = "t";
  for (const char* prefix : {"q", "u"}) {
    for (Eigen::Index j = 1; j <= n; ++j) out += fmt::format(",{}{}", prefix, j);
  }
  out += '\n';
  for (Eigen::Index k = 0; k < d.t.size(); ++k) {
    fmt::format_to(std::back_inserter(out), "{}", d.t(k));
    for (Eigen::Index j = 0; j < n; ++j) fmt::format_to(std::back_inserter(out), ",{}", d.q(k, j));
    for (Eigen::Index j = 0; j < n; ++j) fmt::format_to(std::back_inserter(out), ",{}", d.u(k, j));
    out += '\n';
  }
  return out;
}

std::string ValidationText(const study::IdentificationStudy& st) {
  const auto& spec = *st.spec;
  std::string s = fmt::format(
      "identification test on the true arm ({}): excitation of {} harmonics, {:g} s x {}, "
      "condition number {:.3g}; {} samples at {:g} s, encoders of {:.3g} rad; tracking error "
      "<= {:.3g} / {:.3g} rad\n",
      scenario::ToString(spec.plant), spec.harmonics, spec.duration, spec.periods,
      st.excitation.condition_number, st.data.t.size(), spec.sampling.sample_time,
      spec.sampling.sensor.q_resolution, st.tracking_error(0), st.tracking_error(1));
  s += "  parameter         truth      estimate  error / std\n";
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const auto& info = model::BaseParameterInfos()[static_cast<size_t>(i)];
    s += fmt::format("  {:<4} {:>16.6g} {:>13.6g} {:>+12.2f}\n", info.name, st.truth(i),
                     st.identification.value(i), st.error_in_std(i));
  }
  if (st.skipped) return s + "  closed loops not compared: " + *st.skipped + "\n";
  s += "  each simulation on the true arm, designed on: [plant] | the identified arm | the "
       "true arm\n";
  for (const auto& c : st.runs) {
    s += fmt::format("  {:<20} {} | {} | {}\n", c.simulation, study::OutcomeText(c.nominal),
                     study::OutcomeText(c.identified), study::OutcomeText(c.truth));
  }
  return s;
}

// --validate: the [identification] table's test, identified and compared (study/identification).
int RunValidation(const scenario::Scenario& s, const IdentifyArgs& args) {
  if (!s.identification) {
    throw std::invalid_argument(
        "--validate: the scenario has no [identification] table (the true arm and the test)");
  }
  if (!args.data.empty()) throw std::invalid_argument("--validate: not used with --data");
  if (args.window) throw std::invalid_argument("--window: not used with --validate");
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "identify");  // checked before the work
  const study::IdentificationStudy st = [&] {
    try {
      return study::RunIdentificationStudy(s, args.threads);
    } catch (const std::runtime_error& e) {  // the true arm's plant failed during the test
      throw NumericalRefusal(fmt::format("identify --validate: {}", e.what()));
    }
  }();
  const ident::Identification& id = st.identification;
  if (args.json) {
    nlohmann::json j = report::ToJson(id, s.plant);
    j["validation"] = report::ToJson(st);
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("{}{}", Text(id), ValidationText(st));
  }
  if (id.ill_conditioned || !id.arm) {
    throw NumericalRefusal(
        fmt::format("identify: the test does not determine a physical arm "
                    "({}){}",
                    id.flags.front(), folder ? ": nothing written" : ""));
  }
  if (folder) {
    folder->Write("identified.toml", CheckedIdentifiedToml(id, s.plant, {st.data.source}));
    folder->Write("excitation.csv", ident::ExcitationCsv(st.excitation, s.plant));
    folder->Write("motion.csv", MotionCsv(st.data));
    folder->Commit();
  }
  return kOk;
}

// A robot's base parameters, one line each, with the fit's numbers.
std::string RobotText(const ident::Identification& id) {
  std::vector<std::string> rms;
  for (Eigen::Index j = 0; j < id.residual_rms.size(); ++j) {
    rms.push_back(fmt::format("{:.4g}", id.residual_rms(j)));
  }
  std::string s = fmt::format(
      "{} samples, differentiator window {}, condition number {}, residual [{}] N m per joint\n"
      "{} base parameters (the chain's, found numerically; each a parameter plus the "
      "combination of those it absorbs):\n",
      id.samples, 2 * id.half_windows.front() + 1,
      std::isfinite(id.condition_number) ? fmt::format("{:.3g}", id.condition_number)
                                         : std::string("infinite"),
      fmt::join(rms, ", "), id.names.size());
  for (size_t i = 0; i < id.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (!(id.std(k) > 0.0 && std::isfinite(id.std(k)))) {
      s += fmt::format("  {:<16} = not identifiable from these data\n", id.names[i]);
      continue;
    }
    s += fmt::format("  {:<16} = {:>12.6g} +- {:<10.3g} (95 %: {:.6g} .. {:.6g})\n", id.names[i],
                     id.value(k), id.std(k), id.value(k) - kZ95 * id.std(k),
                     id.value(k) + kZ95 * id.std(k));
  }
  for (const auto& flag : id.flags) s += "  ! " + flag + "\n";
  return s;
}

// The base parameters as CSV: name, value, std, the 95 % interval.
std::string BaseParametersCsv(const ident::Identification& id) {
  std::string out = "name,value,std,low95,high95\n";
  for (size_t i = 0; i < id.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    fmt::format_to(std::back_inserter(out), "{},{},{},{},{}\n", id.names[i], id.value(k), id.std(k),
                   id.value(k) - kZ95 * id.std(k), id.value(k) + kZ95 * id.std(k));
  }
  return out;
}

// A fit of the files `data` on stdout: its JSON with each file's ignored columns, or the
// columns not used and its text.
void PrintFit(bool json, const std::vector<ident::MotionData>& data, nlohmann::json j,
              const std::string& text) {
  if (json) {
    nlohmann::json ignored = nlohmann::json::object();
    for (const auto& file : data) ignored[file.source] = file.ignored_columns;
    j["ignored_columns"] = ignored;
    fmt::print("{}\n", j.dump(2));
    return;
  }
  for (const auto& file : data) {
    if (!file.ignored_columns.empty()) {
      fmt::print("{}: columns not used: {}\n", file.source, fmt::join(file.ignored_columns, ","));
    }
  }
  fmt::print("{}", text);
}

// On a [robot]: its base parameters (ident::FindBaseParameters) from motion files of its n
// joints; --out writes DIR/base_parameters.csv.
int RunRobotIdentify(const scenario::Scenario& s, const IdentifyArgs& args,
                     const std::vector<ident::MotionData>& data) {
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "identify");  // checked before the fit
  model::ChainDynamics dynamics(s.robot->chain);
  const ident::ChainBaseParameters base = ident::FindBaseParameters(dynamics);
  ident::IdentifyOptions options;
  options.half_window = args.window;
  const ident::Identification id =
      ident::IdentifyBase(data, ident::ChainRegressorModel(dynamics, base), options);
  PrintFit(args.json, data, report::ToJson(id), RobotText(id));
  if (id.ill_conditioned) {
    throw NumericalRefusal(
        fmt::format("identify: the data do not determine the base parameters "
                    "({}){}",
                    id.flags.front(), folder ? ": nothing written" : ""));
  }
  if (folder) {
    folder->Write("base_parameters.csv", BaseParametersCsv(id));
    folder->Commit();
  }
  return kOk;
}

std::string RobotValidationText(const study::RobotIdentificationStudy& st) {
  const auto& spec = *st.spec;
  std::vector<std::string> tracking;
  for (Eigen::Index j = 0; j < st.tracking_error.size(); ++j) {
    tracking.push_back(fmt::format("{:.3g}", st.tracking_error(j)));
  }
  std::string s = fmt::format(
      "identification test on the arm's file ({}): excitation of {} harmonics, {:g} s x {}, "
      "condition number {:.3g}; {} samples at {:g} s, encoders of {:.3g} rad; tracking error "
      "(of the angles read) <= [{}] rad\n",
      scenario::ToString(spec.plant), spec.harmonics, spec.duration, spec.periods,
      st.excitation.condition_number, st.data.t.size(), spec.sampling.sample_time,
      spec.sampling.sensor.q_resolution, fmt::join(tracking, ", "));
  s += "  parameter                  truth      estimate  error / std\n";
  for (size_t i = 0; i < st.base.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    s += fmt::format("  {:<16} {:>14.6g} {:>13.6g} {:>+12.2f}\n", st.base.names[i], st.truth(k),
                     st.identification.value(k), st.error_in_std(k));
  }
  return s + "  closed loops not compared: a base set alone is not an arm to design on\n";
}

nlohmann::json RobotValidationJson(const study::RobotIdentificationStudy& st) {
  const auto list = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  const auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  nlohmann::json parameters = nlohmann::json::array();
  for (size_t i = 0; i < st.base.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    parameters.push_back({{"name", st.base.names[i]},
                          {"truth", st.truth(k)},
                          {"estimate", st.identification.value(k)},
                          {"std", finite(st.identification.std(k))},
                          {"error_in_std", finite(st.error_in_std(k))}});
  }
  return {{"plant", scenario::ToString(st.spec->plant)},
          {"condition_number", st.excitation.condition_number},
          {"samples", st.data.t.size()},
          {"tracking_error", list(st.tracking_error)},
          {"parameters", parameters},
          {"within_3_std", st.error_in_std.cwiseAbs().maxCoeff() <= 3.0},
          {"closed_loops", nullptr},
          {"closed_loops_reason", "a base set alone is not an arm to design on"}};
}

// --validate on a [robot]: the test on the file's arm, identified against its base parameters.
int RunRobotValidation(const scenario::Scenario& s, const IdentifyArgs& args) {
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "identify");  // checked before the work
  const study::RobotIdentificationStudy st = [&] {
    try {
      return study::RunRobotIdentificationStudy(s);
    } catch (const std::runtime_error& e) {
      throw NumericalRefusal(fmt::format("identify --validate: {}", e.what()));
    }
  }();
  const ident::Identification& id = st.identification;
  if (args.json) {
    nlohmann::json j = report::ToJson(id);
    j["validation"] = RobotValidationJson(st);
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print("{}{}", RobotText(id), RobotValidationText(st));
  }
  if (id.ill_conditioned) {
    throw NumericalRefusal(
        fmt::format("identify: the test does not determine the base "
                    "parameters ({}){}",
                    id.flags.front(), folder ? ": nothing written" : ""));
  }
  if (folder) {
    model::ChainDynamics dynamics(s.robot->chain);
    folder->Write("base_parameters.csv", BaseParametersCsv(id));
    folder->Write("excitation.csv", ident::ExcitationCsv(st.excitation, ident::ChainExcitationModel(
                                                                            dynamics, st.base)));
    folder->Write("motion.csv", MotionCsv(st.data));
    folder->Commit();
  }
  return kOk;
}

int RunIdentify(const GlobalOptions& global, const IdentifyArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  if (args.validate) {
    if (s.robot) {
      if (!s.identification) {
        throw std::invalid_argument(
            "--validate: the scenario has no [identification] table (the test)");
      }
      if (!args.data.empty()) throw std::invalid_argument("--validate: not used with --data");
      if (args.window) throw std::invalid_argument("--window: not used with --validate");
      return RunRobotValidation(s, args);
    }
    return RunValidation(s, args);
  }
  if (args.data.empty()) throw std::invalid_argument("--data: give at least one motion file");
  if (args.window && !(*args.window >= 3 && *args.window <= 10000)) {
    throw std::invalid_argument(fmt::format(
        "--window: the half-width must be in [3, 10000] samples (got {})", *args.window));
  }
  std::vector<ident::MotionData> data;
  for (const auto& file : args.data) data.push_back(ident::ReadMotionCsv(file, s.joints()));
  if (s.robot) return RunRobotIdentify(s, args, data);
  std::optional<io::OutputFolder> folder;
  if (!args.out.empty()) folder.emplace(args.out, "identify");  // checked before the fit
  ident::IdentifyOptions options;
  options.half_window = args.window;
  const ident::Identification id = ident::Identify(data, s.plant, options);
  PrintFit(args.json, data, report::ToJson(id, s.plant), Text(id));
  if (id.ill_conditioned || !id.arm) {
    throw NumericalRefusal(fmt::format("identify: the data do not determine a physical arm ({}){}",
                                       id.flags.front(), folder ? ": nothing written" : ""));
  }
  if (folder) {
    folder->Write("identified.toml", CheckedIdentifiedToml(id, s.plant, args.data));
    folder->Commit();
  }
  return kOk;
}

}  // namespace

void RegisterIdentifyCommands(CLI::App& app, const GlobalOptions& global,
                              std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "identify", "the arm's base parameters from measured motion (CSV t,q1..qn,u1..un)");
  cmd->add_option("--data", args->data, "a motion file (repeatable: identified together)");
  cmd->add_flag("--validate", args->validate,
                "simulate the scenario's [identification] test on its true arm, identify it, "
                "compare with the truth and the designs on each arm");
  AddThreadsOption(cmd, &args->threads, kThreadsHelp);
  cmd->add_option("--window", args->window,
                  "the differentiator's half-width in samples (default: chosen from the data)");
  AddOutOption(cmd, &args->out,
               "write DIR/identified.toml, a scenario of the identified arm (a [robot]'s: "
               "DIR/base_parameters.csv)");
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunIdentify(global, *args); });
}

}  // namespace armctl::cli
