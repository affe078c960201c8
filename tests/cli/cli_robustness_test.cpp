// End-to-end tests of `armctl robustness`: its JSON and CSV contract, a row of samples.csv
// re-run by hand as a plain simulation, seeds and threads, and bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

constexpr const char* kScenario = R"(
[[controller]]
name = "pp1"
type = "place"
poles = [-50, -50, -5, -5]

[[controller]]
name = "lqr"
type = "lqr"
Q = [1e4, 1e4, 1e2, 1e2]
R = [1, 1]

[[simulation]]
name = "pp1_run"
plant = "nonlinear"
controller = "pp1"
x0 = [0.5, 0.5, 0.0, 0.0]
t_end = 2.0

[[simulation]]
name = "lqr_run"
plant = "nonlinear"
controller = "lqr"
x0 = [0.5, 0.5, 0.0, 0.0]
torque_limit = [300.0, 300.0]
t_end = 2.0
)";

constexpr const char* kUncertainty = R"(
[uncertainty]
m1 = { rel = 0.10 }
d1 = { min = 2.0, max = 8.0 }
payload = { min = 0.0, max = 2.0 }
samples = 60
seed = 1
)";

// The CSV as rows of named fields.
std::vector<std::map<std::string, std::string>> ParseCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::istringstream h(line);
    for (std::string f; std::getline(h, f, ',');) header.push_back(f);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> row;
    std::istringstream r(line);
    for (size_t k = 0; k < header.size(); ++k) {
      std::string f;
      std::getline(r, f, ',');
      row[header[k]] = f;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

TEST(CliRobustnessTest, JsonAndCsvContract) {
  const auto dir = testing::MakeTempDir("robust-contract");
  testing::WriteText(dir / "s.toml", std::string(kScenario) + kUncertainty);
  const auto r = RunCli("--scenario s.toml robustness --json --out out", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["robustness"];
  ASSERT_EQ(all.size(), 2u);
  for (const char* name : {"pp1_run", "lqr_run"}) {
    const nlohmann::json& e = all[name];
    EXPECT_EQ(e["samples"], 60) << name;
    EXPECT_EQ(e["seed"], 1) << name;
    EXPECT_NEAR(e["success_rate"].get<double>(), e["succeeded"].get<double>() / 60.0, 1e-15);
    for (const char* metric : {"settling_time", "iae", "peak_torque"}) {
      const nlohmann::json& m = e["metrics"][metric];
      ASSERT_TRUE(m["median"].is_number()) << name << " " << metric;
      EXPECT_LE(m["median"].get<double>(), m["p95"].get<double>()) << name << " " << metric;
      EXPECT_LE(m["p95"].get<double>(), m["max"].get<double>()) << name << " " << metric;
    }
    for (const char* p : {"m1", "d1", "payload"}) {
      EXPECT_TRUE(e["worst"]["parameters"][p].is_number()) << name << " " << p;
    }
    EXPECT_TRUE(e["worst"]["final_error_norm"].is_number()) << name;
    // The local search, and the certified robust stability (a boolean, with its certificate or
    // the reason there is none).
    EXPECT_LE(e["worst_case"]["runs"].get<int>(), 200) << name;
    EXPECT_TRUE(e["worst_case"]["parameters"]["payload"].is_number()) << name;
    ASSERT_TRUE(e["certified_robust"].is_boolean()) << name;
    if (e["certified_robust"].get<bool>()) {
      EXPECT_TRUE(e["certificate_reason"].is_null()) << name;
      EXPECT_GT(e["certificate"]["certificate"]["min_eigenvalue"].get<double>(), 0.0) << name;
      EXPECT_GT(e["certificate"]["volume"].get<double>(), 0.0) << name;
      EXPECT_EQ(e["certificate"]["P"].size(), 4u) << name;
      EXPECT_NE(e["certificate"]["method"].get<std::string>().find("every arm"), std::string::npos)
          << name;
    } else {
      EXPECT_FALSE(e["certificate_reason"].get<std::string>().empty()) << name;
    }
  }
  // pp1 holds every arm of this box with one Lyapunov matrix (its Monte Carlo runs all succeed).
  EXPECT_TRUE(all["pp1_run"]["certified_robust"].get<bool>());
  const std::string csv = testing::ReadText(dir / "out" / "samples.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "simulation,sample,m1,d1,payload,status,success,settling_time,iae,peak_torque,"
            "final_error_norm");
  auto rows = ParseCsv(csv);
  ASSERT_EQ(rows.size(), 120u);
  // The same arm for sample i in every simulation; the distribution and reduction agree with
  // the rows.
  for (size_t i = 0; i < 60; ++i) {
    EXPECT_EQ(rows[i]["m1"], rows[60 + i]["m1"]);
    EXPECT_EQ(rows[i]["payload"], rows[60 + i]["payload"]);
    EXPECT_GE(std::stod(rows[i]["m1"]), 23.902 * 0.9 - 1e-12);
    EXPECT_LE(std::stod(rows[i]["payload"]), 2.0);
  }
  // Each simulation's statistics are those of its successful rows (nearest rank), and no
  // failed row counts.
  for (const auto& [first, name] :
       {std::pair<size_t, const char*>{0, "pp1_run"}, {60, "lqr_run"}}) {
    int succeeded = 0;
    std::map<std::string, std::vector<double>> values;
    for (size_t i = first; i < first + 60; ++i) {
      EXPECT_EQ(rows[i]["simulation"], name);
      if (rows[i]["success"] != "1") continue;
      ++succeeded;
      for (const char* metric : {"settling_time", "iae", "peak_torque"}) {
        values[metric].push_back(std::stod(rows[i][metric]));
      }
    }
    EXPECT_EQ(succeeded, all[name]["succeeded"].get<int>()) << name;
    for (auto& [metric, v] : values) {
      std::sort(v.begin(), v.end());
      const auto rank = [&](double p) {
        return v[static_cast<size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1];
      };
      const nlohmann::json& m = all[name]["metrics"][metric];
      EXPECT_EQ(m["median"].get<double>(), rank(0.5)) << name << " " << metric;
      EXPECT_EQ(m["p95"].get<double>(), rank(0.95)) << name << " " << metric;
      EXPECT_EQ(m["max"].get<double>(), v.back()) << name << " " << metric;
    }
  }
  std::filesystem::remove_all(dir);
}

// Any row of samples.csv, its parameters written into [plant], is the same run again.
TEST(CliRobustnessTest, ARowReRunByHandReproducesItsMetrics) {
  const auto dir = testing::MakeTempDir("robust-rerun");
  testing::WriteText(dir / "s.toml", std::string(kScenario) + kUncertainty);
  ASSERT_EQ(RunCli("--scenario s.toml robustness --no-certify --out out", dir).exit_code, 0);
  auto rows = ParseCsv(testing::ReadText(dir / "out" / "samples.csv"));
  // [simulation.arm] after the scenario belongs to its last simulation, lqr_run (rows 60-119).
  for (const size_t pick : {size_t{60 + 7}, size_t{60 + 41}}) {
    auto row = rows[pick];
    // The designs on the nominal arm, the run's plant the sampled one.
    testing::WriteText(dir / "again.toml",
                       std::string(kScenario) + "[simulation.arm]\nm1 = " + row["m1"] +
                           "\nd1 = " + row["d1"] + "\npayload = " + row["payload"] + "\n");
    const auto r = RunCli("--scenario again.toml simulate --json --only " + row["simulation"], dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json m =
        nlohmann::json::parse(r.out)["simulations"][row["simulation"]]["metrics"];
    const auto near = [](double a, double b) {
      return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
    };
    EXPECT_TRUE(near(m["position_settling_time"].get<double>(), std::stod(row["settling_time"])))
        << row["simulation"];
    EXPECT_TRUE(near(m["final_error_norm"].get<double>(), std::stod(row["final_error_norm"])))
        << row["simulation"];
    const double peak =
        std::max(m["peak_torque"][0].get<double>(), m["peak_torque"][1].get<double>());
    EXPECT_TRUE(near(peak, std::stod(row["peak_torque"]))) << row["simulation"];
  }
  std::filesystem::remove_all(dir);
}

TEST(CliRobustnessTest, SameSeedSameResultsOnAnyThreadCount) {
  const auto dir = testing::MakeTempDir("robust-seed");
  testing::WriteText(dir / "s.toml", std::string(kScenario) + kUncertainty);
  ASSERT_EQ(
      RunCli("--scenario s.toml robustness --no-certify --threads 1 --out one", dir).exit_code, 0);
  ASSERT_EQ(
      RunCli("--scenario s.toml robustness --no-certify --threads 2 --out two", dir).exit_code, 0);
  ASSERT_EQ(
      RunCli("--scenario s.toml robustness --no-certify --seed 2 --samples 30 --out other", dir)
          .exit_code,
      0);
  const std::string one = testing::ReadText(dir / "one" / "samples.csv");
  EXPECT_EQ(one, testing::ReadText(dir / "two" / "samples.csv"));
  const std::string other = testing::ReadText(dir / "other" / "samples.csv");
  EXPECT_EQ(testing::CountLines(other), 1 + 2 * 30);
  EXPECT_NE(one.substr(0, 400), other.substr(0, 400));
  std::filesystem::remove_all(dir);
}

TEST(CliRobustnessTest, BadInputExitsTwoWithOneLineAndNoOutput) {
  const auto dir = testing::MakeTempDir("robust-bad");
  testing::WriteText(dir / "plain.toml", kScenario);
  testing::WriteText(dir / "s.toml", std::string(kScenario) + kUncertainty);
  testing::WriteText(dir / "neg.toml",
                     std::string(kScenario) + "[uncertainty]\nm2 = { min = -1.0, max = 2.0 }\n");
  for (const char* args : {"--scenario plain.toml robustness --out out",
                           "--scenario s.toml robustness --samples 0 --out out",
                           "--scenario s.toml robustness --seed -1 --out out",
                           "--scenario s.toml robustness --only nosuch --out out",
                           "--scenario neg.toml robustness --out out",
                           "--scenario s.toml robustness --search-runs -1 --out out",
                           "--scenario s.toml robustness --search-runs many --out out"}) {
    const auto r = RunCli(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << args;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armctl
