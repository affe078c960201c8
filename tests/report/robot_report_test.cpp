// The report of a [robot] scenario (issue 37): the folder contract of armctl reproduce on the
// 7-axis arm, summary.json against the runs' CSVs, the engines' agreement under one digital
// controller, and the 3-D player's embedded frames against the arm's forward kinematics at
// the runs' own angles.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "armctl/model/chain_dynamics.hpp"
#include "armctl/report/chain_player.hpp"
#include "armctl/report/reproduce.hpp"
#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::report {
namespace {

namespace fs = std::filesystem;

// The embedded JSON of the page's element `id`.
nlohmann::json EmbeddedJson(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const size_t a = html.find(open);
  if (a == std::string::npos) return nullptr;
  const size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// The last row of a CSV as numbers.
std::vector<double> LastRow(const std::string& csv) {
  std::istringstream lines(csv);
  std::string row, last;
  while (std::getline(lines, row)) last = row;
  std::vector<double> values;
  std::istringstream cells(last);
  for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stod(cell));
  return values;
}

TEST(RobotReportTest, ThePandaReportHoldsItsRunsAndTheirFrames) {
  // The shipped scenario with 8 sampled arms (a robustness run of the Panda costs 5 ms, some
  // 60 under the sanitizers), and --quick's short worst-case search.
  const std::string path = testing::SourceDir() + "/scenarios/panda.toml";
  std::string text = testing::ReadText(path);
  const size_t samples = text.find("samples = 100");
  ASSERT_NE(samples, std::string::npos);
  text.replace(samples, 13, "samples = 8");
  const scenario::Scenario s = scenario::ParseScenario(text, path);
  ReproduceOptions o;
  o.quick = true;
  o.out = fs::path(::testing::TempDir()) / "panda_report";
  fs::remove_all(o.out);
  const ReproduceResult r = Reproduce(s, o);  // no gnuplot: scripts and data only
  for (const char* file : {"report.md", "report.html", "summary.json"}) {
    EXPECT_TRUE(fs::is_regular_file(o.out / file)) << file;
  }
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadText((o.out / "summary.json").string()));
  EXPECT_EQ(summary["robot"]["nq"], 7);
  EXPECT_EQ(summary["controllers"]["lqr"]["K"].size(), 7u);
  EXPECT_EQ(summary["controllers"]["lqr"]["K"][0].size(), 14u);
  ASSERT_EQ(summary["simulations"].size(), s.simulations.size());
  for (const auto& [name, run] : summary["simulations"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(run["status"], "ok");
    const std::vector<double> last =
        LastRow(testing::ReadText((o.out / run["csv"].get<std::string>()).string()));
    const std::vector<double> final_state = run["final_state"].get<std::vector<double>>();
    ASSERT_EQ(final_state.size(), 14u);
    for (size_t i = 0; i < 14; ++i) EXPECT_EQ(last[i + 1], final_state[i]);
  }
  // One digital controller, two engines: the same final state to their integration errors.
  const auto final_of = [&](const char* name) {
    return summary["simulations"][name]["final_state"].get<std::vector<double>>();
  };
  const std::vector<double> chain = final_of("lqr_digital"), mujoco = final_of("lqr_mujoco");
  for (size_t i = 0; i < 7; ++i) EXPECT_NEAR(chain[i], mujoco[i], 1e-9);

  // The player's frames: each the base, the 7 joint origins and the tip, at the run's angles.
  const std::string html = testing::ReadText((o.out / "report.html").string());
  const nlohmann::json data = EmbeddedJson(html, "chain-data");
  ASSERT_TRUE(data.is_object());
  ASSERT_EQ(data["runs"].size(), s.simulations.size());
  model::ChainDynamics dynamics(s.robot->chain);
  for (const auto& run : data["runs"]) {
    SCOPED_TRACE(run["name"].get<std::string>());
    ASSERT_LE(run["points"].size(), static_cast<size_t>(kMaxPlayerFrames));
    const scenario::SimulationSpec* spec = s.FindSimulation(run["name"].get<std::string>());
    ASSERT_NE(spec, nullptr);
    const std::vector<double> first = run["points"][0].get<std::vector<double>>();
    ASSERT_EQ(first.size(), 3u * 9);
    const model::ChainPoses poses = dynamics.ForwardKinematics(spec->x0.head(7));
    for (size_t j = 0; j < 7; ++j) {
      for (size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(first[3 * (j + 1) + k], poses.origin[j](static_cast<Eigen::Index>(k)), 1e-6);
      }
    }
  }
  // The robustness study: every run but MuJoCo's on the [uncertainty]'s arms, each arm's
  // parameters inside its interval, the table in the report.
  const nlohmann::json& robustness = summary["robustness"];
  ASSERT_TRUE(robustness.is_object());
  EXPECT_EQ(robustness.size(), s.simulations.size() - 1);
  EXPECT_FALSE(robustness.contains("lqr_mujoco"));
  for (const auto& [name, entry] : robustness.items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(entry["samples"], s.uncertainty->samples);
    EXPECT_EQ(entry["certified_robust"], nullptr);
    for (const scenario::UncertainParameter& p : s.uncertainty->parameters) {
      const double v = entry["worst"]["parameters"][p.name].get<double>();
      EXPECT_GE(v, p.min);
      EXPECT_LE(v, p.max);
    }
  }
  // The comparison: every strategy from the common start under the file's efforts, its peak
  // torque that of its run's CSV (runs/common/), and a recommendation that says why.
  const nlohmann::json& comparison = summary["comparison"];
  ASSERT_EQ(comparison["initial_states"].size(), 1u);
  EXPECT_EQ(comparison["initial_states"][0].size(), 14u);
  ASSERT_EQ(comparison["strategies"].size(), 3u);
  for (const auto& [name, strategy] : comparison["strategies"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(strategy["limits"]["torque_limit"],
              nlohmann::json::parse("[87, 87, 87, 87, 12, 12, 12]"));
    std::istringstream csv(
        testing::ReadText((o.out / "runs" / "common" / (name + "_x1.csv")).string()));
    std::string row;
    std::getline(csv, row);  // the header: t, q1..q7, dq1..dq7, u1..u7, then an estimate's
    ASSERT_EQ(row.rfind("t,q1,", 0), 0u);
    ASSERT_NE(row.find(",u1,u2,u3,u4,u5,u6,u7"), std::string::npos);
    double peak = 0.0;
    while (std::getline(csv, row)) {
      std::istringstream cells(row);
      std::vector<double> v;
      for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
      ASSERT_GE(v.size(), 22u);
      for (size_t j = 15; j < 22; ++j) peak = std::max(peak, std::abs(v[j]));
    }
    EXPECT_NEAR(strategy["values"]["peak_torque"].get<double>(), peak, 1e-12 * peak);
  }
  EXPECT_FALSE(comparison["recommendation"]["sentence"].get<std::string>().empty());
  const std::string md = testing::ReadText((o.out / "report.md").string());
  EXPECT_NE(md.find("## Recommendation"), std::string::npos);
  EXPECT_NE(md.find("## Comparison: which strategy is better"), std::string::npos);
  EXPECT_NE(md.find("## Robustness: each strategy on arms that are not quite the model"),
            std::string::npos);
  EXPECT_NE(md.find("| lqr_observer_nonlinear | lqr | luenberger |"), std::string::npos);
  EXPECT_EQ(r.figures, 0);
  EXPECT_FALSE(r.missing.empty());  // "figures: not drawn"
}

}  // namespace
}  // namespace armctl::report
