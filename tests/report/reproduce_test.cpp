// End-to-end test of `armctl reproduce --quick`.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "armctl/io/json.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;

// The thesis's report of `reproduce --quick`: the one the ctest fixture reproduce.thesis_report
// wrote (tests/report/write_report.cmake; ARMCTL_THESIS_REPORT names its folder, which the
// browser test reads too), else one this suite writes. dir_ is the suite's own scratch folder.
class ReproduceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("reproduce"));
    if (const char* shared = std::getenv("ARMCTL_THESIS_REPORT"); shared != nullptr) {
      report_ = new fs::path(shared);
      result_ = new testing::CliResult(RecordedRun(*report_));
    } else {
      report_ = new fs::path(*dir_ / "report");
      result_ = new testing::CliResult(testing::RunCli("reproduce --quick --out report", *dir_));
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete report_;
    delete result_;
  }
  // The run the fixture recorded beside its report (REPORT.exit, .out, .err).
  static testing::CliResult RecordedRun(const fs::path& report) {
    testing::CliResult r;
    const std::string code = testing::ReadText(report.string() + ".exit");
    r.exit_code = code.empty() ? -1 : std::stoi(code);
    r.out = testing::ReadText(report.string() + ".out");
    r.err = testing::ReadText(report.string() + ".err");
    return r;
  }
  static fs::path* dir_;
  static fs::path* report_;
  static testing::CliResult* result_;
};
fs::path* ReproduceTest::dir_ = nullptr;
fs::path* ReproduceTest::report_ = nullptr;
testing::CliResult* ReproduceTest::result_ = nullptr;

TEST_F(ReproduceTest, WritesEveryPanelAsPngAndSvg) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path figures = *report_ / "figures";
  std::vector<std::string> panels = {"fig2_5a", "fig2_5b",     "fig2_5b_text",  "fig4_3a",
                                     "fig4_3b", "fig5_6a",     "fig5_6b",       "poles",
                                     "sweep",   "mujoco_diff", "fig3_8a_error", "fig3_6a_torque"};
  for (int f = 2; f <= 9; ++f) {
    for (char p : {'a', 'b'}) panels.push_back(fmt::format("fig3_{}{}", f, p));
  }
  for (int f = 2; f <= 5; ++f) {
    for (char p : {'a', 'b'}) panels.push_back(fmt::format("fig5_{}{}", f, p));
  }
  for (const auto& name : panels) {
    const std::string png = testing::ReadText(figures / (name + ".png"));
    ASSERT_GT(png.size(), 1000u) << name;
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << name;
    const std::string svg = testing::ReadText(figures / (name + ".svg"));
    EXPECT_NE(svg.find("<svg"), std::string::npos) << name;
    EXPECT_TRUE(fs::exists(figures / (name + ".gp"))) << name;  // the script that drew it
  }
}

// Runs gnuplot on `scripts` in `dir` (no shell) and returns its stdout; -1 exit on failure.
std::pair<int, std::string> Gnuplot(const fs::path& dir, const std::vector<std::string>& scripts) {
  const fs::path out = dir / ".gnuplot.out";
  const pid_t pid = fork();
  if (pid == 0) {
    ::chdir(dir.c_str());
    ::freopen(out.c_str(), "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    std::vector<char*> argv = {const_cast<char*>("gnuplot")};
    for (const auto& s : scripts) argv.push_back(const_cast<char*>(s.c_str()));
    argv.push_back(nullptr);
    ::execvp("gnuplot", argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string text = testing::ReadText(out);
  fs::remove(out);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

// The figures' scripts (every .gp but all.gp).
std::vector<std::string> FigureNames(const fs::path& figures) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(figures)) {
    if (e.path().extension() == ".gp" && e.path().stem() != "all") {
      names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// What the reader sees: each figure drawn alone (its own gnuplot process) is byte-identical to
// the one the report shipped (drawn in a batch with others), and gnuplot's own account of every
// plot says that the data it plotted lie inside the axis ranges it drew, and that there were data.
// (The suite this replaces checked only that PNG files exist, while three figures were empty and
// every torque plot was clipped to the previous figure's range.)
TEST_F(ReproduceTest, EveryFigureAloneEqualsTheBatchAndShowsAllItsData) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path shipped = *report_ / "figures";
  const fs::path alone = *dir_ / "alone";
  fs::copy(shipped, alone, fs::copy_options::recursive);
  testing::WriteText(alone / "check.gp",
                     "set print '-'\n"
                     "print sprintf('%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g', "
                     "GPVAL_DATA_X_MIN, GPVAL_DATA_X_MAX, GPVAL_X_MIN, GPVAL_X_MAX, "
                     "GPVAL_DATA_Y_MIN, GPVAL_DATA_Y_MAX, GPVAL_Y_MIN, GPVAL_Y_MAX)\n");
  const std::vector<std::string> names = FigureNames(shipped);
  ASSERT_GE(names.size(), 70u);
  for (const std::string& name : names) {
    fs::remove(alone / (name + ".png"));
    const auto [code, printed] = Gnuplot(alone, {name + ".gp", "check.gp"});
    ASSERT_EQ(code, 0) << name;
    EXPECT_EQ(testing::ReadText(alone / (name + ".png")),
              testing::ReadText(shipped / (name + ".png")))
        << name << ": drawn alone, it differs from the report's";
    std::istringstream in(printed);
    double dx0, dx1, x0, x1, dy0, dy1, y0, y1;
    ASSERT_TRUE(in >> dx0 >> dx1 >> x0 >> x1 >> dy0 >> dy1 >> y0 >> y1) << name << ": " << printed;
    for (double v : {dx0, dx1, dy0, dy1}) EXPECT_TRUE(std::isfinite(v)) << name << ": no data";
    EXPECT_LT(dx0, dx1) << name;
    const auto inside = [](double lo, double hi, double a, double b) {
      const double slack = 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
      return std::min(a, b) - slack <= lo && hi <= std::max(a, b) + slack;
    };
    EXPECT_TRUE(inside(dx0, dx1, x0, x1)) << name << ": x data [" << dx0 << ", " << dx1
                                          << "] outside the axis [" << x0 << ", " << x1 << "]";
    EXPECT_TRUE(inside(dy0, dy1, y0, y1)) << name << ": y data [" << dy0 << ", " << dy1
                                          << "] outside the axis [" << y0 << ", " << y1 << "]";
    // Literal names and units on the axes.
    const std::string script = testing::ReadText(shipped / (name + ".gp"));
    EXPECT_EQ(script.find("reset session"), script.find('\n') + 1) << name;
    EXPECT_NE(script.find("pngcairo size 900,600 noenhanced"), std::string::npos) << name;
    EXPECT_NE(script.find("svg size 900,600 noenhanced"), std::string::npos) << name;
    const size_t ylabel = script.find("set ylabel '");
    ASSERT_NE(ylabel, std::string::npos) << name;
    EXPECT_NE(script.substr(ylabel, script.find('\n', ylabel) - ylabel).find('['),
              std::string::npos)
        << name << ": the y axis has no unit";
    const size_t xlabel = script.find("set xlabel '");
    if (name != "mujoco_diff") {  // its x axis is the list of runs
      EXPECT_NE(script.substr(xlabel, script.find('\n', xlabel) - xlabel).find('['),
                std::string::npos)
          << name << ": the x axis has no unit";
    }
  }
}

// all.gp redraws everything in one process: the same pictures again.
TEST_F(ReproduceTest, AllGpRedrawsTheSameFigures) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path shipped = *report_ / "figures";
  const fs::path batch = *dir_ / "batch";
  fs::copy(shipped, batch, fs::copy_options::recursive);
  for (const std::string& name : FigureNames(shipped)) fs::remove(batch / (name + ".png"));
  ASSERT_EQ(Gnuplot(batch, {"all.gp"}).first, 0);
  for (const std::string& name : FigureNames(shipped)) {
    EXPECT_EQ(testing::ReadText(batch / (name + ".png")),
              testing::ReadText(shipped / (name + ".png")))
        << name;
  }
}

// The pole map shows every pole of every linear design, named as the scenario names them.
TEST_F(ReproduceTest, PoleMapHasEveryPoleAndTheScenariosNames) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  const std::string data = testing::ReadText(*report_ / "figures" / "poles.dat");
  const std::string script = testing::ReadText(*report_ / "figures" / "poles.gp");
  int designs = 0;
  for (const auto& [name, c] : j["controllers"].items()) {
    if (!c.contains("closed_loop_poles")) continue;
    ++designs;
    EXPECT_NE(data.find("# " + name + "\n"), std::string::npos) << name;
    EXPECT_NE(script.find("t '" + name + "'"), std::string::npos) << name;
    for (const auto& pole : c["closed_loop_poles"]) {
      EXPECT_NE(data.find(fmt::format("{} {}\n", pole[0].get<double>(), pole[1].get<double>())),
                std::string::npos)
          << name;
    }
  }
  // Every design with a linear gain: the thesis's four and PD plus gravity's linearisation.
  EXPECT_EQ(designs, 5);
}

TEST_F(ReproduceTest, HtmlIsSelfContained) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string html = testing::ReadText(*report_ / "report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  // No address but the SVG namespace's name (an identifier, never fetched; the browser test
  // checks that the page makes no request at all).
  const auto count = [&](const std::string& what) {
    size_t n = 0;
    for (size_t at = html.find(what); at != std::string::npos; at = html.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("http://"), count("'http://www.w3.org/2000/svg'"));
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\"figures"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<iframe"), std::string::npos);
  // The anchors scripts rely on.
  EXPECT_NE(html.find("id=\"comparison\""), std::string::npos);
  EXPECT_NE(html.find("id=\"arm-player\""), std::string::npos);
  EXPECT_NE(html.find("id=\"claims\""), std::string::npos);
  EXPECT_NE(testing::ReadText(*report_ / "report.md").find("Where armctl departs from the thesis"),
            std::string::npos);
}

// The TS-fuzzy designs table: one well-formed row per ts-pdc controller of the scenario (the
// gains of an unbounded design are the solver's, so they are printed, never assumed).
TEST_F(ReproduceTest, ListsEveryTsDesignWithItsGainNorm) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string md = testing::ReadText(*report_ / "report.md");
  const size_t at = md.find("## TS-fuzzy designs");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  for (const std::string name : {"ts", "ts_sweep", "ts_mb"}) {
    const size_t row = section.find("\n| " + name + " |");
    ASSERT_NE(row, std::string::npos) << name;
    const std::string line = section.substr(row + 1, section.find('\n', row + 1) - row - 1);
    EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 11) << line;
    EXPECT_NE(line.find("| yes |"), std::string::npos) << line;
    EXPECT_EQ(line.find("nan"), std::string::npos) << line;
  }
}

// The sampled-data section: a T* row for every `sampling` entry, the 1 kHz and 100 Hz columns
// from the runs in summary.json, and those runs converging to the continuous one as T -> 0.
TEST_F(ReproduceTest, SamplingSectionTabulatesItsRuns) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string md = testing::ReadText(*report_ / "report.md");
  const size_t at = md.find("## Sampled-data control");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  ASSERT_GE(j["sampling"].size(), 8u);
  for (const auto& [name, e] : j["sampling"].items()) {
    const size_t row = section.find("\n| " + name + " |");
    ASSERT_NE(row, std::string::npos) << name;
    const std::string line = section.substr(row + 1, section.find('\n', row + 1) - row - 1);
    if (e["max_stable_sample_time"].is_number() && !e["stable_over_scan"].get<bool>()) {
      EXPECT_NE(line.find(fmt::format("| {:.4g} |", e["max_stable_sample_time"].get<double>())),
                std::string::npos)
          << line;
    }
  }
  ASSERT_GE(j["sample_periods"].size(), 10u);
  int compared = 0;
  for (const auto& [name, st] : j["sample_periods"].items()) {
    const nlohmann::json& sampled = st["sampled"];
    ASSERT_EQ(sampled.size(), 8u) << name;
    for (size_t k = 1; k < sampled.size(); ++k) {
      EXPECT_GT(sampled[k]["sample_time"].get<double>(),
                sampled[k - 1]["sample_time"].get<double>());
    }
    const size_t row = section.find("\n| " + name + " |");
    ASSERT_NE(row, std::string::npos) << name;
    const std::string line = section.substr(row + 1, section.find('\n', row + 1) - row - 1);
    for (const auto& run : sampled) {
      const double T = run["sample_time"].get<double>();
      if ((T == 1e-3 || T == 1e-2) && run["status"] == "ok" && run["settling_time"].is_number()) {
        EXPECT_NE(line.find(fmt::format("| {:.3f} |", run["settling_time"].get<double>())),
                  std::string::npos)
            << line << " at " << T;
      }
    }
    // At 5 kHz every run that settles continuously settles within 2 % of that time.
    const auto& fast = sampled[0];
    ASSERT_EQ(fast["sample_time"].get<double>(), 2e-4);
    if (st["continuous"]["settling_time"].is_number() && fast["settling_time"].is_number()) {
      const double tc = st["continuous"]["settling_time"].get<double>();
      EXPECT_NEAR(fast["settling_time"].get<double>(), tc, 0.02 * tc) << name;
      ++compared;
    }
  }
  EXPECT_GE(compared, 8);
  for (const char* figure : {"sampling_settling", "sampling_torque"}) {
    EXPECT_TRUE(fs::exists(*report_ / "figures" / (std::string(figure) + ".png"))) << figure;
  }
}

// The regions section ranks what summary.json holds: every controller and every simulated pair,
// the certified ones by volume, each basin drawn, and no certificate broken by a sampled run.
TEST_F(ReproduceTest, RegionsSectionRanksEveryStrategyByCertifiedVolume) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string md = testing::ReadText(*report_ / "report.md");
  const size_t at = md.find("## Regions of attraction");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  const nlohmann::json& roa = j["roa"];
  for (const char* name : {"lqr1", "lqr2", "pp1", "pp2", "ts", "lqr1+obs", "ts+tso"}) {
    ASSERT_TRUE(roa.contains(name)) << name;
  }
  // Rows in the order of the table, with the volume each shows.
  std::vector<std::pair<std::string, double>> certified;
  for (const auto& [name, e] : roa.items()) {
    EXPECT_EQ(e["certified_violations"], 0) << name;
    // --quick: 60 random states and a 7 x 7 grid per strategy.
    EXPECT_EQ(e["sampled"]["samples"], 60 + 7 * 7) << name;
    EXPECT_EQ(e["sampled"]["grid"], 7) << name;
    const size_t row = section.find(" | " + name + " | ");
    ASSERT_NE(row, std::string::npos) << name;
    if (e["certified"].is_object()) {
      const double v = e["certified"]["volume"].get<double>();
      EXPECT_NE(section.find(fmt::format(" | {} | {:.3g} | ", name, v)), std::string::npos) << name;
      certified.emplace_back(name, v);
    }
    if (e["observer"].is_string()) {
      EXPECT_TRUE(e["certified"].is_null()) << name;
      EXPECT_NE(e["reason"].get<std::string>().find("only the state-feedback loop"),
                std::string::npos)
          << name;
    }
    EXPECT_TRUE(fs::exists(*report_ / "figures" / ("roa_" + name + ".png"))) << name;
  }
  ASSERT_GE(certified.size(), 4u);
  std::sort(certified.begin(), certified.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  for (size_t k = 0; k + 1 < certified.size(); ++k) {
    EXPECT_LT(section.find(" | " + certified[k].first + " | "),
              section.find(" | " + certified[k + 1].first + " | "))
        << certified[k].first << " (volume " << certified[k].second << ") is ranked below "
        << certified[k + 1].first;
  }
  EXPECT_TRUE(fs::exists(*report_ / "figures" / "roa_certified.png"));
}

// docs/thesis-notes.md: every printed gain reproduced (2 printed decimals, some truncated).
// The comparison in summary.json re-checked from its own values: the best on each axis is the
// extreme of the working strategies' values, the Pareto set is the brute-force one over them,
// a strategy that does not settle from every start does not compete, and each strategy's
// settling time is the worst of its common runs' CSVs (re-measured from runs/common/).
TEST_F(ReproduceTest, ComparisonIsConsistentWithItsValuesAndRuns) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path rep = *report_;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(rep / "summary.json"));
  const nlohmann::json& c = j["comparison"];
  const size_t starts = c["initial_states"].size();
  ASSERT_EQ(starts, 2u);  // [pi/2, pi/2, 0, 0] and [0.5, 0.5, 0, 0]
  ASSERT_GE(c["strategies"].size(), 10u);
  for (const char* axis :
       {"settling_time", "iae", "peak_torque", "control_energy", "certified_volume",
        "measured_fraction", "max_sample_period", "design_seconds"}) {
    EXPECT_TRUE(c["best"].contains(axis)) << axis;
  }
  EXPECT_FALSE(c["best"].contains("success_rate")) << "the thesis has no [uncertainty]";
  // A value: null on a settling axis of a strategy that does not settle from every start is
  // +infinity; any other null is no value.
  const auto value = [&](const nlohmann::json& s,
                         const nlohmann::json& axis) -> std::optional<double> {
    const auto& x = s["values"][axis["key"].get<std::string>()];
    if (!x.is_null()) return x.get<double>();
    if (axis["key"] == "settling_time" && s["settled_starts"] < starts) {
      return std::numeric_limits<double>::infinity();
    }
    return std::nullopt;
  };
  const auto works = [](const nlohmann::json& s) { return s["excluded"].is_null(); };
  for (const auto& [name, s] : c["strategies"].items()) {
    if (s["settled_starts"] < starts) {
      EXPECT_FALSE(works(s)) << name;
    }
    if (!works(s)) {
      EXPECT_FALSE(s["pareto"].get<bool>()) << name;
    }
  }
  for (const auto& axis : c["axes"]) {
    const bool higher = axis["better"] == "higher";
    std::optional<double> best;
    for (const auto& [name, s] : c["strategies"].items()) {
      if (!works(s)) continue;
      const auto x = value(s, axis);
      if (x && std::isfinite(*x) && (!best || (higher ? *x > *best : *x < *best))) best = x;
    }
    for (const auto& name : c["best"][axis["key"].get<std::string>()]) {
      EXPECT_TRUE(works(c["strategies"][name.get<std::string>()])) << name;
      EXPECT_DOUBLE_EQ(*value(c["strategies"][name.get<std::string>()], axis), *best)
          << axis["key"] << " " << name;
    }
  }
  std::set<std::string> pareto;
  for (const auto& [name, s] : c["strategies"].items()) {
    if (!works(s)) continue;
    bool dominated = false;
    for (const auto& [other, o] : c["strategies"].items()) {
      if (!works(o)) continue;
      bool no_worse = true, better = false;
      for (const auto& axis : c["axes"]) {
        const auto a = value(o, axis), b = value(s, axis);
        if (!axis["in_pareto"].get<bool>() || !a || !b) continue;
        const bool higher = axis["better"] == "higher";
        const double scale = 1e-9 * std::max(std::abs(*a), std::abs(*b));
        const bool tie =
            *a == *b || (std::isfinite(*a) && std::isfinite(*b) && std::abs(*a - *b) <= scale);
        if (tie) continue;
        no_worse = no_worse && (higher ? *a > *b : *a < *b);
        better = better || (higher ? *a > *b : *a < *b);
      }
      dominated = dominated || (other != name && no_worse && better);
    }
    if (!dominated) pareto.insert(name);
    EXPECT_EQ(s["pareto"].get<bool>(), !dominated) << name;
  }
  EXPECT_FALSE(pareto.empty());
  // lqr1's settling time from the common starts, re-measured from its CSVs: both joints stay
  // within 2 % of their initial errors (at least 1e-3 rad) from the settling time on, and not
  // from the sample before.
  double worst = 0.0;
  for (size_t k = 1; k <= starts; ++k) {
    std::istringstream csv(
        testing::ReadText(rep / "runs" / "common" / fmt::format("lqr1_x{}.csv", k)));
    std::string line;
    std::getline(csv, line);
    std::vector<double> t, q1, q2;
    while (std::getline(csv, line)) {
      std::istringstream row(line);
      std::string cell;
      std::vector<double> v;
      while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
      t.push_back(v[0]);
      q1.push_back(v[1]);  // lqr1's target is upright: q* = 0
      q2.push_back(v[2]);
    }
    for (const std::vector<double>* q : {&q1, &q2}) {
      const double band = std::max(0.02 * std::abs(q->front()), 1e-3);
      size_t last_out = 0;
      for (size_t i = 0; i < q->size(); ++i) {
        if (std::abs((*q)[i]) > band) last_out = i;
      }
      ASSERT_LT(last_out + 1, t.size()) << "lqr1 does not settle from start " << k;
      worst = std::max(worst, t[last_out + 1]);
    }
  }
  const double reported = c["strategies"]["lqr1"]["values"]["settling_time"].get<double>();
  EXPECT_GE(reported, worst - 1e-3) << "interpolated inside the last sample interval";
  EXPECT_LE(reported, worst + 1e-12);
  // Every strategy has its sentence, naming it first.
  for (const auto& [name, s] : c["strategies"].items()) {
    EXPECT_EQ(s["summary"].get<std::string>().rfind(name + ": ", 0), 0u) << s["summary"];
  }
}

// The recommendation of a report re-derived from its own summary.json: which strategies
// qualify (they work and meet every constraint, the values against the constraints), the
// winner and the runner-up by the stated priority order and tolerance, the numbers the sentence
// cites, and the report opening with it. `expected` is the strategy the test's scenario
// recommends, re-derived here and pinned so that a change of the answer is seen.
void ExpectRecommendationFollowsItsNumbers(const fs::path& report, const std::string& expected) {
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(report / "summary.json"));
  const nlohmann::json& c = j["comparison"];
  const nlohmann::json& r = c["recommendation"];
  ASSERT_TRUE(r["strategy"].is_string()) << r.dump(1);
  const nlohmann::json& k = r["constraints"];
  std::map<std::string, bool> higher;
  for (const auto& axis : c["axes"]) higher[axis["key"]] = axis["better"] == "higher";
  const auto value = [&](const std::string& name, const std::string& key) -> std::optional<double> {
    const auto& x = c["strategies"][name]["values"][key];
    return x.is_null() ? std::nullopt : std::optional(x.get<double>());
  };
  std::vector<std::string> ranked;
  for (const auto& key : r["priority"]) {
    if (higher.count(key)) ranked.push_back(key);
  }
  ASSERT_FALSE(ranked.empty());
  // Which qualify, from the values.
  std::vector<std::string> qualify;
  for (const auto& [name, s] : c["strategies"].items()) {
    bool ok = s["excluded"].is_null();
    if (!k["peak_torque"].is_null()) {
      const double most =
          std::max(k["peak_torque"][0].get<double>(), k["peak_torque"][1].get<double>());
      ok = ok && value(name, "peak_torque") && *value(name, "peak_torque") <= most * (1 + 1e-9);
    }
    if (!k["sample_time"].is_null()) {
      const auto t = value(name, "max_sample_period");
      ok = ok && t && *t >= k["sample_time"].get<double>() * (1 - 1e-9);
    }
    for (const auto& [constraint, key] : {std::pair{"min_success_rate", "success_rate"},
                                          std::pair{"min_region_fraction", "measured_fraction"}}) {
      if (k[constraint].is_null()) continue;
      const auto x = value(name, key);
      ok = ok && x && *x >= k[constraint].get<double>() * (1 - 1e-9);
    }
    for (const auto& key : ranked) ok = ok && value(name, key).has_value();
    EXPECT_EQ(ok, !r["excluded"].contains(name)) << name << ": " << r["excluded"].dump();
    if (ok) qualify.push_back(name);
  }
  // The ranking, by the priority order and tolerance the recommendation states.
  const double tolerance = r["tolerance"].get<double>();
  const auto pick = [&](std::vector<std::string> in) -> std::optional<std::string> {
    if (in.empty()) return std::nullopt;
    for (size_t n = 0; n < ranked.size(); ++n) {
      const std::string& key = ranked[n];
      const bool up = higher[key];
      std::string best = in.front();
      for (const auto& name : in) {
        if (up ? *value(name, key) > *value(best, key) : *value(name, key) < *value(best, key)) {
          best = name;
        }
      }
      if (n + 1 == ranked.size()) return best;
      const double b = *value(best, key), slack = std::max(tolerance, 1e-9) * std::abs(b);
      std::erase_if(in, [&](const std::string& name) {
        return up ? *value(name, key) < b - slack : *value(name, key) > b + slack;
      });
    }
    return std::nullopt;
  };
  const auto winner = pick(qualify);
  ASSERT_TRUE(winner.has_value());
  EXPECT_EQ(r["strategy"], *winner);
  EXPECT_EQ(*winner, expected);
  std::erase(qualify, *winner);
  const auto runner_up = pick(qualify);
  EXPECT_EQ(r["runner_up"], runner_up ? nlohmann::json(*runner_up) : nlohmann::json());
  // The numbers it cites: the winner's on the first ranked axis in the reason, both strategies'
  // on every ranked axis in the cost; the sentence holds both.
  const auto cited = [&](const std::string& name, const std::string& key) {
    const double x = *value(name, key);
    return fmt::format("{:.3g}", key == "max_sample_period" ? 1e3 * x : x);
  };
  const std::string reason = r["reason"], cost = r["cost"], sentence = r["sentence"];
  EXPECT_NE(reason.find(cited(*winner, ranked.front())), std::string::npos) << reason;
  for (const auto& key : ranked) {
    if (!runner_up) break;
    EXPECT_NE(cost.find(cited(*winner, key) + " "), std::string::npos) << key << ": " << cost;
    EXPECT_NE(cost.find("against " + cited(*runner_up, key)), std::string::npos)
        << key << ": " << cost;
  }
  EXPECT_EQ(sentence.rfind("Use " + *winner + ": " + reason, 0), 0u) << sentence;
  for (const auto& [name, why] : r["excluded"].items()) {
    EXPECT_NE(sentence.find(name), std::string::npos) << name << " left out without a word";
  }
  // The report opens with it: the first section of report.html, its sentence escaped as text.
  const std::string html = testing::ReadText(report / "report.html");
  const size_t first = html.find("class=\"section\"");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(html.find("class=\"section\" id=\"recommendation\""), first);
  EXPECT_NE(html.find("Use " + *winner + ":"), std::string::npos);
}

// The thesis under the motors of scenarios/thesis.toml ([80, 15] N m), by the defaults.
TEST_F(ReproduceTest, OpensWithARecommendationUnderTheArmsMotors) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  const nlohmann::json& c = j["comparison"];
  EXPECT_EQ(c["recommendation"]["constraints"]["source"], "defaults");
  for (const auto& [name, s] : c["strategies"].items()) {
    EXPECT_EQ(s["limits"]["torque_limit"], nlohmann::json({80.0, 15.0})) << name;
    // Under those motors no run's torque exceeds them.
    EXPECT_LE(s["values"]["peak_torque"].get<double>(), 80.0 * (1 + 1e-12)) << name;
  }
  // Its figures keep the thesis's unlimited input.
  EXPECT_TRUE(j["simulations"]["fig3_6a"]["limits"]["torque_limit"].is_null());
  // The TS-PDCs are outside their model at [pi/2, pi/2, 0, 0], not failures.
  EXPECT_EQ(c["strategies"]["ts"]["excluded"].get<std::string>().rfind("outside its model", 0), 0u);
  ExpectRecommendationFollowsItsNumbers(*report_, "pp2");
}

// The claims checklist: every claim marked with one of the three words, and two verdicts
// re-derived from the runs' own metrics in summary.json.
TEST_F(ReproduceTest, ClaimsChecklistFollowsTheRuns) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path rep = *report_;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(rep / "summary.json"));
  const nlohmann::json& claims = j["comparison"]["thesis_claims"];
  ASSERT_GE(claims.size(), 12u);
  std::map<std::string, int> counts;
  for (const auto& c : claims) ++counts[c["verdict"].get<std::string>()];
  EXPECT_EQ(counts["reproduced"] + counts["contradicted"] + counts["not reproducible"],
            static_cast<int>(claims.size()));
  EXPECT_GT(counts["reproduced"], 0);
  EXPECT_GT(counts["contradicted"], 0);
  const auto settling = [&](const char* run) {
    return j["simulations"][run]["metrics"]["norm_settling_time"].get<double>();
  };
  const auto verdict_of = [&](const std::string& where, const std::string& words) {
    for (const auto& c : claims) {
      if (c["where"] == where && c["words"].get<std::string>().find(words) != std::string::npos) {
        return c["verdict"].get<std::string>();
      }
    }
    return std::string("absent");
  };
  // Section 3.6: "perform slightly better [...] on the linear system than on the nonlinear one":
  // Klqr1's linear run (fig3_2a) against its nonlinear one (fig3_6a).
  EXPECT_EQ(verdict_of("Section 3.6", "on the linear system"),
            settling("fig3_2a") < settling("fig3_6a") ? "reproduced" : "contradicted");
  // Section 3.5: "similar using either of the two gains Kpp1 and Kpp2": within 20 %.
  const double r = settling("fig3_3a") / settling("fig3_3b");
  if (std::max(r, 1 / r) > 1.2) {
    EXPECT_EQ(verdict_of("Section 3.5", "Kpp1 and Kpp2"), "contradicted");
  }
  const std::string md = testing::ReadText(rep / "report.md");
  EXPECT_NE(md.find("| contradicted |"), std::string::npos);
}

TEST_F(ReproduceTest, SummaryHasTheThesisGains) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  for (const auto& [label, entry] : j["thesis_gain_comparison"].items()) {
    EXPECT_LT(entry["largest_entry_difference"].get<double>(), 0.011) << label;
  }
  EXPECT_EQ(j["thesis_gain_comparison"].size(), 5u);
  EXPECT_NEAR(io::MatrixFromJson(j["controllers"]["lqr1"]["K"])(0, 0), 31663.09, 0.011);
  EXPECT_NEAR(io::MatrixFromJson(j["observers"]["obs"]["L"])(2, 0), 253.99, 0.011);
  EXPECT_TRUE(j["missing"].empty()) << j["missing"].dump();
}

// summary.json is the studies' data, built by one function: a key per study the thesis
// scenario runs (no [uncertainty] or [identification] table: no robustness, no identification),
// and nothing else.
TEST_F(ReproduceTest, SummaryHoldsEveryStudyOfTheScenarioAndNothingElse) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*report_ / "summary.json"));
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) keys.insert(key);
  EXPECT_EQ(keys, (std::set<std::string>{"comparison", "controllers", "linearization", "missing",
                                         "mujoco_version", "observers", "roa", "sample_periods",
                                         "sampling", "scenario", "simulations", "sweep",
                                         "thesis_gain_comparison", "validation"}));
  EXPECT_TRUE(j["comparison"].contains("thesis_claims"));
  // Every strategy of the comparison is a region entry, PD plus gravity's an energy set.
  for (const auto& [name, entry] : j["comparison"]["strategies"].items()) {
    EXPECT_TRUE(j["roa"].contains(name)) << name;
  }
  ASSERT_TRUE(j["roa"]["pdg"]["certified"].is_object()) << j["roa"]["pdg"].dump();
  EXPECT_EQ(j["roa"]["pdg"]["certified"]["region"], "energy");
  EXPECT_EQ(j["roa"]["lqr1"]["certified"]["region"], "ellipsoid");
}

TEST(ReproduceRefusalTest, ForeignFolderIsRefused) {
  const auto dir = testing::MakeTempDir("reproduce-foreign");
  fs::create_directories(dir / "mine");
  testing::WriteText(dir / "mine" / "notes.txt", "precious");
  const auto r = testing::RunCli("reproduce --quick --out mine", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("was not written by armctl"), std::string::npos) << r.err;
  EXPECT_EQ(testing::ReadText(dir / "mine" / "notes.txt"), "precious");
  fs::remove_all(dir);
}

// Killed midway, the run leaves no DIR (only its temporary folder, which the next run removes).
TEST(ReproduceRefusalTest, KilledRunLeavesNoFolder) {
  const auto dir = testing::MakeTempDir("reproduce-kill");
  const std::string cli = testing::CliPath();  // before the fork: the child only execs
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::chdir(dir.c_str());
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execl(cli.c_str(), "armctl", "reproduce", "--out", "killed", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(dir / "killed"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armctl

namespace armctl {
namespace {

// A scenario that is not the thesis gets a report about itself alone: its own title, no thesis
// tables, captions or claims, even when its names are the thesis's.
TEST(ReproduceOtherScenarioTest, ComparesWithNothingItDoesNotHave) {
  const auto dir = testing::MakeTempDir("reproduce-other");
  testing::WriteText(dir / "other.toml",
                     "name = \"bench-arm\"\n[plant]\nm1 = 2.5\nm2 = 1.7\nl1 = 0.8\nlc1 = 0.35\n"
                     "lc2 = 0.27\nI1 = 0.14\nI2 = 0.05\nd1 = 0.4\nd2 = 0.9\n"
                     "[[controller]]\nname = \"lqr1\"\ntype = \"lqr\"\nQ = [1e9, 1e9, 1e3, 1e3]\n"
                     "R = [1, 1]\n"
                     "[[simulation]]\nname = \"fig3_2a\"\ncontroller = \"lqr1\"\n"
                     "x0 = [0.3, 0.2, 0, 0]\nt_end = 1.0\n");
  const auto r = testing::RunCli("reproduce --no-figures --scenario other.toml --out rep", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = testing::ReadText(dir / "rep" / "report.md");
  EXPECT_EQ(md.rfind("# armctl: bench-arm\n", 0), 0u) << md.substr(0, 200);
  for (const char* thesis_only : {"thesis", "Figure 3.2", "Kpp1", "Simscape", "0.51"}) {
    EXPECT_EQ(md.find(thesis_only), std::string::npos) << thesis_only;
  }
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(dir / "rep" / "summary.json"));
  EXPECT_FALSE(j.contains("thesis_gain_comparison"));
  EXPECT_EQ(j["simulations"]["fig3_2a"]["status"], "ok");
  // Its own comparison: its one strategy, from its own initial state; no thesis claims.
  ASSERT_TRUE(j.contains("comparison"));
  EXPECT_EQ(j["comparison"]["strategies"].size(), 1u);
  EXPECT_TRUE(j["comparison"]["strategies"].contains("lqr1"));
  EXPECT_EQ(j["comparison"]["initial_states"], nlohmann::json::parse("[[0.3, 0.2, 0, 0]]"));
  EXPECT_FALSE(j["comparison"].contains("thesis_claims"));
  EXPECT_EQ(md.find("id=\"claims\""), std::string::npos);
  const std::string html = testing::ReadText(dir / "rep" / "report.html");
  EXPECT_NE(html.find("id=\"comparison\""), std::string::npos);
  EXPECT_NE(html.find("id=\"arm-player\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "rep" / "runs" / "fig3_2a.csv"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "runs" / "common" / "lqr1_x1.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armctl

namespace armctl {
namespace {

namespace fs = std::filesystem;

// The report of scenarios/robustness.toml (reproduce --quick), written once for the suite.
class ReproduceRobustnessTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("reproduce-robust"));
    const std::string file = testing::SourceDir() + "/scenarios/robustness.toml";
    result_ = new testing::CliResult(
        testing::RunCliArgs({"--scenario", file, "reproduce", "--quick", "--out", "out"}, *dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete result_;
  }
  static fs::path* dir_;
  static testing::CliResult* result_;
};
fs::path* ReproduceRobustnessTest::dir_ = nullptr;
testing::CliResult* ReproduceRobustnessTest::result_ = nullptr;

// Its [comparison]: a 500 Hz board, 95 % of the sampled arms.
TEST_F(ReproduceRobustnessTest, OpensWithARecommendationUnderItsConstraints) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(*dir_ / "out" / "summary.json"));
  const nlohmann::json& r = j["comparison"]["recommendation"];
  EXPECT_EQ(r["constraints"]["source"], "scenario");
  EXPECT_EQ(r["constraints"]["sample_time"], 0.002);
  EXPECT_EQ(r["constraints"]["min_success_rate"], 95.0);
  // The PDC compensates the nominal arm's gravity only: it misses the band on most arms.
  ASSERT_TRUE(r["excluded"].contains("pdc"));
  EXPECT_NE(r["excluded"]["pdc"].get<std::string>().find("below the constraint's 95 %"),
            std::string::npos);
  ExpectRecommendationFollowsItsNumbers(*dir_ / "out", "pp2");
}

// Every Markdown table keeps its columns: a '|' inside a cell ("peak |u|") is escaped, so each
// row has as many unescaped separators as the header.
TEST_F(ReproduceRobustnessTest, EveryTableRowHasTheHeadersColumns) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  std::istringstream md(testing::ReadText(*dir_ / "out" / "report.md"));
  const auto separators = [](const std::string& line) {
    int n = 0;
    for (size_t k = 0; k < line.size(); ++k) n += line[k] == '|' && (k == 0 || line[k - 1] != '\\');
    return n;
  };
  int header = -1, tables = 0;
  for (std::string line; std::getline(md, line);) {
    if (line.rfind("|", 0) != 0) {
      header = -1;
      continue;
    }
    if (header < 0) {
      header = separators(line);
      ++tables;
    } else {
      EXPECT_EQ(separators(line), header) << line;
    }
  }
  EXPECT_GE(tables, 3);
}

// The robustness section shows what the study computed: each run's success rate as in
// summary.json (the `robustness --json` entries), and the settling figure's curve ending at it.
TEST_F(ReproduceRobustnessTest, SectionAndFigureShowTheStudy) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path dir = *dir_;
  const std::string md = testing::ReadText(dir / "out" / "report.md");
  const size_t at = md.find("## Robustness");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  const nlohmann::json all =
      nlohmann::json::parse(testing::ReadText(dir / "out" / "summary.json"))["robustness"];
  ASSERT_EQ(all.size(), 4u);
  // The curve of each run: its last point's y is the run's success rate in percent.
  std::map<std::string, double> last;
  {
    std::istringstream data(testing::ReadText(dir / "out" / "figures" / "robustness_settling.dat"));
    std::string name;
    for (std::string line; std::getline(data, line);) {
      if (line.rfind("# ", 0) == 0) {
        name = line.substr(2);
      } else if (!line.empty() && !name.empty()) {
        std::istringstream xy(line);
        double t = 0.0, y = 0.0;
        xy >> t >> y;
        last[name] = y;
      }
    }
  }
  for (const auto& [name, e] : all.items()) {
    EXPECT_EQ(e["samples"], 100) << name;  // --quick: at most 100 arms
    const double rate = e["success_rate"].get<double>();
    EXPECT_NE(section.find(fmt::format("| {} | ", name)), std::string::npos) << name;
    EXPECT_NE(section.find(fmt::format(" | {:.1f} % | ", 100.0 * rate)), std::string::npos) << name;
    if (rate > 0.0) {
      EXPECT_NEAR(last[name], 100.0 * rate, 1e-9) << name;
    }
  }
  EXPECT_GT(fs::file_size(dir / "out" / "figures" / "robustness_settling.png"), 1000u);
}

// The identification section shows the study: the table's errors are summary.json's, and the
// figure's fitted torques follow the measured ones over the first period of the excitation.
TEST(ReproduceIdentificationTest, SectionAndFigureShowTheStudy) {
  const auto dir = testing::MakeTempDir("reproduce-ident");
  const std::string file = testing::SourceDir() + "/scenarios/identification.toml";
  const auto r =
      testing::RunCliArgs({"--scenario", file, "reproduce", "--quick", "--out", "out"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = testing::ReadText(dir / "out" / "report.md");
  const size_t at = md.find("## Identification");
  ASSERT_NE(at, std::string::npos);
  const std::string section = md.substr(at, md.find("\n## ", at + 1) - at);
  const nlohmann::json id =
      nlohmann::json::parse(testing::ReadText(dir / "out" / "summary.json"))["identification"];
  for (const auto& [name, z] : id["validation"]["error_in_std"].items()) {
    EXPECT_LE(std::abs(z.get<double>()), 3.0) << name;
    EXPECT_NE(section.find(fmt::format(" | {:+.2f} |", z.get<double>())), std::string::npos)
        << name;
  }
  EXPECT_NE(section.find("| lqr_tilted_run | ends "), std::string::npos) << section;
  // The figure: t over the first period, the fit within the measured torques' noise.
  std::istringstream data(testing::ReadText(dir / "out" / "figures" / "identification_fit.dat"));
  double t_min = 1e9, t_max = -1e9, sum = 0.0, scale = 0.0;
  int rows = 0;
  for (std::string line; std::getline(data, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    double t, u1, u2, f1, f2;
    row >> t >> u1 >> u2 >> f1 >> f2;
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
    sum += (u1 - f1) * (u1 - f1);
    scale += u1 * u1;
    ++rows;
  }
  EXPECT_LT(t_min, 0.2);
  EXPECT_GT(t_max, 9.5);
  EXPECT_LE(t_max, 10.0);
  EXPECT_GT(rows, 1500);
  EXPECT_LT(std::sqrt(sum / scale), 0.2);  // the fit explains the measured torque
  EXPECT_GT(fs::file_size(dir / "out" / "figures" / "identification_fit.png"), 1000u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armctl

namespace armctl {
namespace {

namespace fs = std::filesystem;

// scenarios/light_arm.toml: a light arm on small motors, a 1 kHz board, 98 % of the arms.
TEST(ReproduceLightArmTest, OpensWithARecommendationUnderItsConstraints) {
  const fs::path dir = testing::MakeTempDir("reproduce-light");
  const std::string file = testing::SourceDir() + "/scenarios/light_arm.toml";
  const testing::CliResult run =
      testing::RunCliArgs({"--scenario", file, "reproduce", "--quick", "--out", "out"}, dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadText(dir / "out" / "summary.json"));
  const nlohmann::json& c = j["comparison"];
  EXPECT_EQ(c["recommendation"]["constraints"]["sample_time"], 0.001);
  EXPECT_EQ(c["recommendation"]["priority"], nlohmann::json({"settling_time", "control_energy"}));
  for (const auto& [name, s] : c["strategies"].items()) {
    EXPECT_EQ(s["limits"]["torque_limit"], nlohmann::json({20.0, 3.0})) << name;
    EXPECT_EQ(s["limits"]["velocity_limit"], nlohmann::json({6.0, 6.0})) << name;
  }
  ExpectRecommendationFollowsItsNumbers(dir / "out", "lqr");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace armctl
