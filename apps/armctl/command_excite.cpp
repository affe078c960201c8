// armctl excite: an excitation trajectory for identifying a real arm (ident/excitation.hpp).

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/ident/excitation.hpp"
#include "armctl/io/output_folder.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct ExciteArgs {
  double duration = ident::ExcitationOptions{}.duration;
  int harmonics = ident::ExcitationOptions{}.harmonics;
  double sample_time = ident::ExcitationOptions{}.sample_time;
  int starts = ident::ExcitationOptions{}.starts;
  int evaluations = ident::ExcitationOptions{}.evaluations;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> limits;
  std::string out;
  bool json = false;
};

// The joint a limit's name gives after its prefix ("q3" -> 2 of n), or -1.
int JointOf(std::string_view name, std::string_view prefix, int joints) {
  if (name.substr(0, prefix.size()) != prefix) return -1;
  const std::string_view digits = name.substr(prefix.size());
  int j = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), j);
  if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty() ||
      digits[0] == '0' || j < 1 || j > joints) {
    return -1;
  }
  return j - 1;
}

// --limits NAME=VALUE ...: qJ as LO:HI or A (meaning -A:A) in rad; dqJ in rad/s; uJ in N m, for
// J = 1..n. What is not given keeps its default (`defaults`: the arm's).
ident::ExcitationLimits ParseLimits(const std::vector<std::string>& items,
                                    ident::ExcitationLimits limits) {
  const int n = limits.joints();
  const std::string names =
      n == 2 ? "q1, q2, dq1, dq2, u1, u2" : fmt::format("q1..q{0}, dq1..dq{0}, u1..u{0}", n);
  const auto fail = [](const std::string& item, std::string_view why) {
    throw std::invalid_argument(fmt::format("--limits {}: {}", item, why));
  };
  std::set<std::string> given;
  for (const std::string& item : items) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) fail(item, fmt::format("expected NAME=VALUE ({})", names));
    const std::string name = item.substr(0, eq);
    if (!given.insert(name).second) fail(item, fmt::format("{} is given twice", name));
    const std::string value = item.substr(eq + 1);
    if (const int j = JointOf(name, "q", n); j >= 0) {
      const size_t colon = value.find(':');
      if (colon == std::string::npos) {
        const auto a = ParseFiniteNumber(value);
        if (!a || !(*a > 0.0)) fail(item, "expected LO:HI or a half-range A > 0 (rad)");
        limits.q_min(j) = -*a;
        limits.q_max(j) = *a;
      } else {
        const auto lo = ParseFiniteNumber(std::string_view(value).substr(0, colon));
        const auto hi = ParseFiniteNumber(std::string_view(value).substr(colon + 1));
        if (!lo || !hi) fail(item, "expected LO:HI in rad, two numbers");
        limits.q_min(j) = *lo;
        limits.q_max(j) = *hi;
      }
      continue;
    }
    const auto v = ParseFiniteNumber(value);
    if (!v) fail(item, "not a finite number");
    if (const int j = JointOf(name, "dq", n); j >= 0) {
      limits.qd_max(j) = *v;
    } else if (const int k = JointOf(name, "u", n); k >= 0) {
      limits.u_max(k) = *v;
    } else {
      fail(item, fmt::format("unknown limit (expected {})", names));
    }
  }
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(limits.u_max(j))) {
      throw std::invalid_argument(fmt::format(
          "--limits u{0}: the arm's file gives joint {0} no effort: give its torque limit", j + 1));
    }
  }
  if (std::string why = limits.Validate(); !why.empty()) {
    throw std::invalid_argument("--limits " + why);
  }
  return limits;
}

// [[low, high] per joint] of the range used.
nlohmann::json QRange(const ident::Excitation& e) {
  nlohmann::json range = nlohmann::json::array();
  for (long j = 0; j < e.q_low.size(); ++j) range.push_back({e.q_low(j), e.q_high(j)});
  return range;
}

nlohmann::json ToJson(const ident::Excitation& e, const ident::ExcitationLimits& limits,
                      const std::string& file) {
  const auto pair = [](const Eigen::VectorXd& v) {
    return nlohmann::json(std::vector<double>(v.data(), v.data() + v.size()));
  };
  const auto matrix = [](const Eigen::MatrixXd& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (long j = 0; j < m.rows(); ++j) {
      nlohmann::json row = nlohmann::json::array();
      for (long k = 0; k < m.cols(); ++k) row.push_back(m(j, k));
      rows.push_back(row);
    }
    return rows;
  };
  const ident::FourierTrajectory::Point start = e.trajectory.At(0.0);
  return {{"excitation",
           {{"file", file},
            {"condition_number", e.condition_number},
            {"duration", e.duration},
            {"sample_time", e.sample_time},
            {"samples", std::lround(e.duration / e.sample_time) + 1},
            {"harmonics", e.trajectory.a.cols()},
            {"start", pair(start.q)},
            {"q_range", QRange(e)},
            {"qd_peak", pair(e.qd_peak)},
            {"u_peak", pair(e.u_peak)},
            {"limits",
             {{"q_min", pair(limits.q_min)},
              {"q_max", pair(limits.q_max)},
              {"qd_max", pair(limits.qd_max)},
              {"u_max", pair(limits.u_max)}}},
            {"evaluations", e.evaluations},
            {"fourier",
             {{"wf", e.trajectory.wf},
              {"c", pair(e.trajectory.c)},
              {"a", matrix(e.trajectory.a)},
              {"b", matrix(e.trajectory.b)}}}}}};
}

std::string Text(const ident::Excitation& e, const ident::ExcitationLimits& limits,
                 const std::string& file) {
  const ident::FourierTrajectory::Point start = e.trajectory.At(0.0);
  std::string s = fmt::format(
      "{}: {} harmonics over {:g} s at {:g} s, condition number {:.4g} (scaled regressor; "
      "Nelder-Mead, {} evaluations)\n",
      file, e.trajectory.a.cols(), e.duration, e.sample_time, e.condition_number, e.evaluations);
  for (long j = 0; j < e.q_low.size(); ++j) {
    s += fmt::format(
        "  joint {}: q {:.4g} .. {:.4g} rad (limit {:g} .. {:g}), |dq| <= {:.4g} rad/s (limit "
        "{:g}), |u| <= {:.4g} N m (limit {:g})\n",
        j + 1, e.q_low(j), e.q_high(j), limits.q_min(j), limits.q_max(j), e.qd_peak(j),
        limits.qd_max(j), e.u_peak(j), limits.u_max(j));
  }
  std::string at;
  for (long j = 0; j < start.q.size(); ++j)
    at += fmt::format("{}{:.6g}", j > 0 ? ", " : "", start.q(j));
  s += fmt::format(
      "  start at rest at q = ({}) rad; the torques are the scenario arm's feedforward\n", at);
  return s;
}

// What the excitation is designed for: the thesis arm's model, or a robot's chain with its base
// parameters found numerically (its dynamics kept alive here), and the arm's default limits.
struct ExcitedArm {
  std::optional<model::ChainDynamics> dynamics;
  ident::ExcitationModel model;
  ident::ExcitationLimits defaults;
};

void Describe(const scenario::Scenario& s, ExcitedArm* arm) {
  if (!s.robot) {
    arm->model = ident::TwoLinkExcitationModel(s.plant);
    return;
  }
  const Eigen::VectorXd efforts = s.robot->efforts().value_or(
      Eigen::VectorXd::Constant(s.robot->dof(), std::numeric_limits<double>::quiet_NaN()));
  arm->defaults = ident::ChainExcitationLimits(s.robot->chain, efforts);
  arm->dynamics.emplace(s.robot->chain);
  arm->model =
      ident::ChainExcitationModel(*arm->dynamics, ident::FindBaseParameters(*arm->dynamics));
}

int RunExcite(const GlobalOptions& global, const ExciteArgs& args) {
  const scenario::Scenario s = LoadSelectedScenario(global);
  ExcitedArm arm;
  Describe(s, &arm);
  const ident::ExcitationLimits limits = ParseLimits(args.limits, arm.defaults);
  ident::ExcitationOptions options;
  options.duration = args.duration;
  options.harmonics = args.harmonics;
  options.sample_time = args.sample_time;
  options.starts = args.starts;
  options.evaluations = args.evaluations;
  if (args.seed) options.seed = *args.seed;
  const ProgressLines progress("excite");
  options.progress = [&progress](int done, int starts, double best) {
    progress(fmt::format("start {} of {} done, best condition number {}", done, starts,
                         std::isfinite(best) ? fmt::format("{:.4g}", best) : "none yet"));
  };
  if (std::string why = options.Validate(); !why.empty()) {
    throw std::invalid_argument(
        WithFlagName(why, {"duration", "harmonics", "sample_time", "starts", "evaluations"}));
  }
  // Checked before the search, and again when the file is written (which never replaces).
  if (std::string why = io::NewFileRefusal(args.out); !why.empty()) {
    throw io::FilesystemError(args.out, why);
  }
  const ident::Excitation e = ident::DesignExcitation(arm.model, limits, options);
  io::WriteNewFile(args.out, ident::ExcitationCsv(e, arm.model));
  if (args.json) {
    fmt::print("{}\n", ToJson(e, limits, args.out).dump(2));
  } else {
    fmt::print("{}", Text(e, limits, args.out));
  }
  return kOk;
}

}  // namespace

void RegisterExciteCommands(CLI::App& app, const GlobalOptions& global,
                            std::vector<std::pair<CLI::App*, CommandBody>>& commands) {
  auto args = std::make_shared<ExciteArgs>();
  CLI::App* cmd = app.add_subcommand(
      "excite", "an excitation trajectory for identifying the arm (CSV t,q,dq,ddq,u to follow)");
  cmd->add_option("--duration", args->duration, "one period of the Fourier series, s")
      ->capture_default_str();
  cmd->add_option("--limits", args->limits,
                  "NAME=VALUE ...: qJ as LO:HI or A (rad, -A:A), dqJ (rad/s), uJ (N m) for "
                  "joint J; defaults q -1:1, dq 3, u1 100, u2 30 (a [robot]: its file's travel, "
                  "velocities and efforts)");
  cmd->add_option("--harmonics", args->harmonics, "harmonics per joint")->capture_default_str();
  cmd->add_option("--sample-time", args->sample_time, "between the written rows, s")
      ->capture_default_str();
  cmd->add_option("--starts", args->starts, "the optimiser's random starts")->capture_default_str();
  cmd->add_option("--evaluations", args->evaluations,
                  "evaluations of the condition number per start (the search stops at the end "
                  "of the iteration that reaches them)")
      ->capture_default_str();
  AddSeedOption(cmd, "--seed", &args->seed,
                fmt::format("of the optimiser's starts ({})", ident::ExcitationOptions{}.seed));
  cmd->add_option("--out", args->out, "the reference to write (a new file)")->required();
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunExcite(global, *args); });
}

}  // namespace armctl::cli
