// armctl excite: an excitation trajectory for identifying a real arm (ident/excitation.hpp).

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

#include "armctl/ident/excitation.hpp"
#include "armctl/io/output_folder.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

namespace {

struct ExciteArgs {
  double duration = ident::ExcitationOptions{}.duration;
  int harmonics = ident::ExcitationOptions{}.harmonics;
  double sample_time = ident::ExcitationOptions{}.sample_time;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> limits;
  std::string out;
  bool json = false;
};

// A whole string as a finite number.
std::optional<double> Number(std::string_view text) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

// --limits NAME=VALUE ...: q1, q2 as LO:HI or A (meaning -A:A) in rad; dq1, dq2 in rad/s; u1, u2
// in N m. What is not given keeps its default.
ident::ExcitationLimits ParseLimits(const std::vector<std::string>& items) {
  ident::ExcitationLimits limits;
  const auto fail = [](const std::string& item, std::string_view why) {
    throw std::invalid_argument(fmt::format("--limits {}: {}", item, why));
  };
  for (const std::string& item : items) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) fail(item, "expected NAME=VALUE (q1, q2, dq1, dq2, u1, u2)");
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (name == "q1" || name == "q2") {
      const int j = name == "q1" ? 0 : 1;
      const size_t colon = value.find(':');
      if (colon == std::string::npos) {
        const auto a = Number(value);
        if (!a || !(*a > 0.0)) fail(item, "expected LO:HI or a half-range A > 0 (rad)");
        limits.q_min(j) = -*a;
        limits.q_max(j) = *a;
      } else {
        const auto lo = Number(std::string_view(value).substr(0, colon));
        const auto hi = Number(std::string_view(value).substr(colon + 1));
        if (!lo || !hi) fail(item, "expected LO:HI in rad, two numbers");
        limits.q_min(j) = *lo;
        limits.q_max(j) = *hi;
      }
      continue;
    }
    const auto v = Number(value);
    if (!v) fail(item, "not a finite number");
    if (name == "dq1" || name == "dq2") {
      limits.qd_max(name == "dq1" ? 0 : 1) = *v;
    } else if (name == "u1" || name == "u2") {
      limits.u_max(name == "u1" ? 0 : 1) = *v;
    } else {
      fail(item, "unknown limit (expected q1, q2, dq1, dq2, u1 or u2)");
    }
  }
  if (std::string why = limits.Validate(); !why.empty()) {
    throw std::invalid_argument("--limits " + why);
  }
  return limits;
}

nlohmann::json ToJson(const ident::Excitation& e, const ident::ExcitationLimits& limits,
                      const std::string& file) {
  const auto pair = [](const Eigen::Vector2d& v) { return nlohmann::json{v(0), v(1)}; };
  const auto matrix = [](const Eigen::Matrix2Xd& m) {
    nlohmann::json rows = nlohmann::json::array();
    for (int j = 0; j < 2; ++j) {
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
            {"q_range", {pair({e.q_low(0), e.q_high(0)}), pair({e.q_low(1), e.q_high(1)})}},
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
  for (int j = 0; j < 2; ++j) {
    s += fmt::format(
        "  joint {}: q {:.4g} .. {:.4g} rad (limit {:g} .. {:g}), |dq| <= {:.4g} rad/s (limit "
        "{:g}), |u| <= {:.4g} N m (limit {:g})\n",
        j + 1, e.q_low(j), e.q_high(j), limits.q_min(j), limits.q_max(j), e.qd_peak(j),
        limits.qd_max(j), e.u_peak(j), limits.u_max(j));
  }
  s += fmt::format(
      "  start at rest at q = ({:.6g}, {:.6g}) rad; the torques are the scenario "
      "arm's feedforward\n",
      start.q(0), start.q(1));
  return s;
}

int RunExcite(const GlobalOptions& global, const ExciteArgs& args) {
  const scenario::Scenario s = LoadTwoLinkScenario(global, "armctl excite");
  const ident::ExcitationLimits limits = ParseLimits(args.limits);
  ident::ExcitationOptions options;
  options.duration = args.duration;
  options.harmonics = args.harmonics;
  options.sample_time = args.sample_time;
  if (args.seed) options.seed = *args.seed;
  const ProgressLines progress("excite");
  options.progress = [&progress](int done, int starts, double best) {
    progress(fmt::format("start {} of {} done, best condition number {}", done, starts,
                         std::isfinite(best) ? fmt::format("{:.4g}", best) : "none yet"));
  };
  if (std::string why = options.Validate(); !why.empty()) {
    throw std::invalid_argument(WithFlagName(why, {"duration", "harmonics", "sample_time"}));
  }
  // Checked before the search, and again when the file is written (which never replaces).
  if (std::string why = io::NewFileRefusal(args.out); !why.empty()) {
    throw io::FilesystemError(args.out, why);
  }
  const ident::Excitation e = ident::DesignExcitation(s.plant, limits, options);
  io::WriteNewFile(args.out, ident::ExcitationCsv(e, s.plant));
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
                  "NAME=VALUE ...: q1, q2 as LO:HI or A (rad, -A:A), dq1, dq2 (rad/s), u1, u2 "
                  "(N m); defaults q -1:1, dq 3, u1 100, u2 30");
  cmd->add_option("--harmonics", args->harmonics, "harmonics per joint")->capture_default_str();
  cmd->add_option("--sample-time", args->sample_time, "between the written rows, s")
      ->capture_default_str();
  AddSeedOption(cmd, "--seed", &args->seed,
                fmt::format("of the optimiser's starts ({})", ident::ExcitationOptions{}.seed));
  cmd->add_option("--out", args->out, "the reference to write (a new file)")->required();
  cmd->add_flag("--json", args->json, "one JSON object on stdout");
  commands.emplace_back(cmd, [&global, args] { return RunExcite(global, *args); });
}

}  // namespace armctl::cli
