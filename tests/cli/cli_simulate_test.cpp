// End-to-end tests of `armctl simulate`.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

TEST(CliSimulateTest, ThesisSetAsJsonWithCsvFiles) {
  const auto dir = testing::MakeTempDir("sim");
  const auto r = RunCli("simulate --json --out runs", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["simulations"].size(), scenario::ThesisScenario().simulations.size());
  for (const auto& [name, run] : j["simulations"].items()) {
    EXPECT_EQ(run["status"], "ok") << name;
    ASSERT_TRUE(run["csv"].is_string()) << name;
    EXPECT_TRUE(std::filesystem::exists(dir / run["csv"].get<std::string>())) << name;
    EXPECT_EQ(run["final_state"].size(), 4u);
    EXPECT_TRUE(run["metrics"].contains("settling_time"));
  }
  // The velocity limit holds in every chapter-3 file; observer runs have 11 columns.
  // Chapter 4's runs are there too, with the fuzzy controller.
  EXPECT_EQ(j["simulations"]["fig4_3b"]["controller"], "ts");
  const std::string csv = testing::ReadText(dir / "runs" / "fig3_8a.csv");
  EXPECT_EQ(csv.rfind("t,q1,q2,dq1,dq2,u1,u2,qh1,qh2,dqh1,dqh2\n", 0), 0u);
  EXPECT_EQ(testing::CountLines(csv), 2002);
  const auto& m = j["simulations"]["fig3_6a"]["metrics"];
  EXPECT_LE(m["peak_velocity"][0].get<double>(), 5.0);
  EXPECT_GT(m["time_at_velocity_limit"][1].get<double>(), 0.1);
  // LQR1 settles faster than LQR2 on the nonlinear plant (section 3.5).
  ASSERT_TRUE(m["norm_settling_time"].is_number());
  const auto& soft = j["simulations"]["fig3_6b"]["metrics"]["norm_settling_time"];
  EXPECT_TRUE(soft.is_null() || soft.get<double>() > m["norm_settling_time"].get<double>());
  // No temporary files are left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir / "runs")) {
    if (entry.path().filename() == ".armctl-output") continue;  // the folder's marker
    EXPECT_EQ(entry.path().extension(), ".csv") << entry.path();
  }
  std::filesystem::remove_all(dir);
}

// A run that diverges makes validate a refusal (exit 3) as it makes simulate one, the run still
// reported with its status.
TEST(CliSimulateTest, ValidateWithADivergedRunIsNoAnswer) {
  const auto dir = testing::MakeTempDir("validate-diverged");
  testing::WriteText(dir / "s.toml", R"([[controller]]
name = "k"
type = "lqr"
Q = [100, 100, 1, 1]
R = [1, 1]
[[simulation]]
name = "run"
controller = "k"
x0 = [0, 0, 1e300, 0]
t_end = 0.1
)");
  for (const char* command : {"validate", "validate --json", "simulate"}) {
    const auto r = RunCli(fmt::format("--scenario s.toml {}", command), dir);
    EXPECT_EQ(r.exit_code, 3) << command << ": " << r.err;
    EXPECT_NE(r.err.find("'run'"), std::string::npos) << command << ": " << r.err;
    EXPECT_NE(r.out.find("diverged"), std::string::npos) << command << ": " << r.out;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliSimulateTest, ResultsDoNotDependOnThreadCount) {
  const auto one = RunCli("simulate --json --threads 1");
  const auto two = RunCli("simulate --json --threads 2");
  ASSERT_EQ(one.exit_code, 0);
  ASSERT_EQ(two.exit_code, 0);
  EXPECT_EQ(one.out, two.out);
}

// A noisy, quantised digital controller: the CSVs are bit-identical on 1 and 2 threads for one
// seed, and another seed gives another run; the applied torque is held between samples.
TEST(CliSimulateTest, SampledNoisyRunsAreReproducibleBySeed) {
  const auto dir = testing::MakeTempDir("sim-sampled");
  const std::string sim = R"(
[[simulation]]
name = "{name}"
plant = "nonlinear"
controller = "lqr2"
x0 = [0.3, 0.2, 0, 0]
t_end = 1.0
output_dt = 0.001
sample_time = 0.005
delay = 0.001
[simulation.sensor]
q_resolution = 0.0005
noise_std = [0.001, 0.001, 0.01, 0.01]
seed = {seed}
)";
  std::string text =
      "[[controller]]\nname = \"lqr2\"\ntype = \"lqr\"\nQ = [100, 100, 1, 1]\nR = [1, 1]\n";
  for (const auto& [name, seed] : {std::pair{"a", 1}, std::pair{"b", 1}, std::pair{"c", 2}}) {
    text += fmt::format(fmt::runtime(sim), fmt::arg("name", name), fmt::arg("seed", seed));
  }
  testing::WriteText(dir / "s.toml", text);
  const auto one = RunCli("simulate --scenario s.toml --threads 1 --out one", dir);
  const auto two = RunCli("simulate --scenario s.toml --threads 2 --out two", dir);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  for (const char* run : {"a.csv", "b.csv", "c.csv"}) {
    EXPECT_EQ(testing::ReadText(dir / "one" / run), testing::ReadText(dir / "two" / run)) << run;
  }
  // Same seed, same noise: runs a and b are one run; c has other noise.
  const std::string a = testing::ReadText(dir / "one" / "a.csv");
  EXPECT_EQ(a, testing::ReadText(dir / "one" / "b.csv"));
  EXPECT_NE(a, testing::ReadText(dir / "one" / "c.csv"));
  // The torque changes only at arrivals, t = 0.001 + 0.005 k: rows (t, ..., u1, u2) between two
  // arrivals repeat the same u.
  std::istringstream lines(a);
  std::string line;
  std::getline(lines, line);  // header
  int changes = 0;
  std::string previous_u;
  while (std::getline(lines, line)) {
    const auto comma = [&](int k) {
      size_t at = 0;
      for (int i = 0; i < k; ++i) at = line.find(',', at) + 1;
      return at;
    };
    const std::string u = line.substr(comma(5));
    if (!previous_u.empty() && u != previous_u) ++changes;
    previous_u = u;
  }
  EXPECT_EQ(changes, 200) << "one change per arrival in (0, 1] s";
  std::filesystem::remove_all(dir);
}

TEST(CliSimulateTest, OnlySelectsRuns) {
  const auto r = RunCli("simulate --json --only fig2_5a --only fig3_2b");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["simulations"].size(), 2u);
  EXPECT_TRUE(j["simulations"]["fig2_5a"]["csv"].is_null());
  const auto bad = RunCli("simulate --only fig9_9");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no simulation named 'fig9_9'"), std::string::npos) << bad.err;
}

TEST(CliSimulateTest, BadEntryExitsTwo) {
  const auto dir = testing::MakeTempDir("sim-bad");
  testing::WriteText(dir / "s.toml", "[[simulation]]\nname = \"x\"\nt_end = -1\n");
  const auto r = RunCli("simulate --scenario s.toml --out runs", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("s.toml:3: simulation[1].t_end: must be > 0"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
  std::filesystem::remove_all(dir);
}

// The uncontrolled upright linear model grows like exp(3.13 t): the run diverges. The command
// still prints every run with its status, says on stderr which one failed (one line), exits 3
// and writes no file.
TEST(CliSimulateTest, DivergedRunExitsThreeWithEveryStatusAndNoFiles) {
  const auto dir = testing::MakeTempDir("sim-div");
  testing::WriteText(dir / "s.toml",
                     "[[simulation]]\nname = \"ok\"\nt_end = 1\n"
                     "[[simulation]]\nname = \"boom\"\nplant = \"linear\"\nx0 = [0.01, 0, 0, 0]\n"
                     "t_end = 100\n");
  const auto r = RunCli("simulate --scenario s.toml --out runs --json", dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("simulation 'boom' diverged at t = "), std::string::npos) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["simulations"]["ok"]["status"], "ok");
  EXPECT_EQ(j["simulations"]["boom"]["status"], "diverged");
  EXPECT_TRUE(j["simulations"]["boom"]["final_state"].is_null());
  EXPECT_TRUE(j["simulations"]["ok"]["csv"].is_null());
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
  // The table says the same.
  const auto t = RunCli("simulate --scenario s.toml", dir);
  EXPECT_EQ(t.exit_code, 3);
  EXPECT_NE(t.out.find("boom"), std::string::npos);
  EXPECT_NE(t.out.find("diverged"), std::string::npos) << t.out;
  std::filesystem::remove_all(dir);
}

// Placement does what it is asked, even unstable poles; the design says so and the run shows it.
TEST(CliSimulateTest, UnstablePlacementIsFlaggedAndItsRunDiverges) {
  const auto dir = testing::MakeTempDir("sim-unstable");
  testing::WriteText(dir / "s.toml",
                     "[[controller]]\nname = \"p\"\ntype = \"place\"\npoles = [1, 2, -3, -4]\n"
                     "[[simulation]]\nname = \"s\"\nplant = \"linear\"\ncontroller = \"p\"\n"
                     "x0 = [0.1, 0, 0, 0]\nt_end = 20\n");
  const auto d = RunCli("design --scenario s.toml --json", dir);
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const nlohmann::json j = nlohmann::json::parse(d.out);
  EXPECT_FALSE(j["controllers"]["p"]["stable"].get<bool>());
  ASSERT_EQ(j["controllers"]["p"]["warnings"].size(), 1u);
  EXPECT_NE(j["controllers"]["p"]["warnings"][0].get<std::string>().find("unstable"),
            std::string::npos);
  const auto r = RunCli("simulate --scenario s.toml", dir);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("simulation 's' diverged"), std::string::npos) << r.err;
  // The thesis's designs are all stable.
  const nlohmann::json thesis = nlohmann::json::parse(RunCli("design --json").out);
  for (const auto& [name, c] : thesis["controllers"].items()) EXPECT_TRUE(c["stable"]) << name;
  std::filesystem::remove_all(dir);
}

// Figure 4.3 (b) starts on the corner of the TS model's box and leaves it: the run finishes, but
// the metrics and the table say when it left, since the PDC guarantees nothing outside.
TEST(CliSimulateTest, LeavingTheTsBoxIsReported) {
  const auto r = RunCli("simulate --json --only fig4_3b --only fig3_6a");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& left = j["simulations"]["fig4_3b"]["metrics"]["left_box_time"];
  ASSERT_TRUE(left.is_number());
  EXPECT_GT(left.get<double>(), 0.0);
  EXPECT_LT(left.get<double>(), 1.0);
  EXPECT_GT(std::abs(j["simulations"]["fig4_3b"]["final_state"][1].get<double>()), 0.5);
  EXPECT_TRUE(j["simulations"]["fig3_6a"]["metrics"]["left_box_time"].is_null());  // no TS model
  const auto t = RunCli("simulate --only fig4_3b");
  EXPECT_NE(t.out.find("left TS box at"), std::string::npos) << t.out;
}

// Every shipped scenario designs and runs cleanly; the digital example makes the point its
// comment makes: the stiff designs' emulations need short periods (T* below 10 ms), their direct
// discrete designs at 100 Hz are stable and every run settles.
TEST(CliSimulateTest, ShippedScenariosDesignAndRun) {
  const std::filesystem::path dir = std::filesystem::path(testing::SourceDir()) / "scenarios";
  const std::filesystem::path cwd = testing::MakeTempDir("shipped");
  int scenarios = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml" || entry.path().filename() == "thesis.toml") continue;
    ++scenarios;
    const std::string file = entry.path().string();
    const auto design = testing::RunCliArgs({"--scenario", file, "design", "--json"}, cwd);
    ASSERT_EQ(design.exit_code, 0) << file << ": " << design.err;
    const nlohmann::json designs = nlohmann::json::parse(design.out);
    for (const auto& [name, d] : designs["controllers"].items()) {
      EXPECT_TRUE(d["stable"].get<bool>()) << file << ": " << name;
    }
    const auto run = testing::RunCliArgs({"--scenario", file, "simulate", "--json"}, cwd);
    ASSERT_EQ(run.exit_code, 0) << file << ": " << run.err;
    const nlohmann::json runs = nlohmann::json::parse(run.out);
    for (const auto& [name, r] : runs["simulations"].items()) {
      EXPECT_EQ(r["status"], "ok") << file << ": " << name;
      // A regulation settles; a run that follows a reference is measured by its tracking error.
      if (r.contains("reference") && !r["reference"].is_null()) {
        EXPECT_LT(r["metrics"]["rms_tracking_error"][0].get<double>(), 0.5) << file << ": " << name;
      } else {
        EXPECT_TRUE(r["metrics"]["norm_settling_time"].is_number()) << file << ": " << name;
      }
    }
  }
  EXPECT_GE(scenarios, 1);
  const std::string digital = (dir / "digital.toml").string();
  const auto sampling =
      testing::RunCliArgs({"--scenario", digital, "sampling", "--json", "--only", "lqr1", "--only",
                           "pp2", "--only", "lqr1_100hz", "--only", "pp2_100hz"},
                          cwd);
  ASSERT_EQ(sampling.exit_code, 0) << sampling.err;
  const nlohmann::json all = nlohmann::json::parse(sampling.out)["sampling"];
  for (const char* emulated : {"lqr1", "pp2"}) {
    EXPECT_LT(all[emulated]["max_stable_sample_time"].get<double>(), 0.01) << emulated;
  }
  for (const char* direct : {"lqr1_100hz", "pp2_100hz"}) {
    EXPECT_EQ(all[direct]["design_sample_time"], 0.01) << direct;
    EXPECT_EQ(all[direct]["max_stable_sample_time"], 0.01) << direct;
  }
  std::filesystem::remove_all(cwd);
}

}  // namespace
}  // namespace armctl
