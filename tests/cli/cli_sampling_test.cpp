// End-to-end tests of `armctl sampling`: its JSON contract on the thesis, and bad input.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

TEST(CliSamplingTest, JsonContractOnTheThesis) {
  const auto r = RunCli("sampling --json --only lqr1 --only ts");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& all = j["sampling"];
  ASSERT_TRUE(all.contains("lqr1") && all.contains("lqr1+obs") && all.contains("ts"));
  for (const char* name : {"lqr1", "lqr1+obs", "ts"}) {
    for (const char* key :
         {"max_stable_sample_time", "method", "observer", "degraded_10pct_sample_time", "scan"}) {
      EXPECT_TRUE(all[name].contains(key)) << name << " lacks " << key;
    }
  }
  EXPECT_TRUE(all["lqr1"]["observer"].is_null());
  EXPECT_EQ(all["lqr1+obs"]["observer"], "obs");
  const double t_star = all["lqr1"]["max_stable_sample_time"].get<double>();
  EXPECT_GT(t_star, 1e-4);
  // The scan brackets T*: radius below 1 before it, at or above 1 after it.
  double previous_T = 0.0;
  for (const auto& point : all["lqr1"]["scan"]) {
    const double T = point[0].get<double>(), rho = point[1].get<double>();
    EXPECT_GT(T, previous_T);
    previous_T = T;
    if (T < t_star) {
      EXPECT_LT(rho, 1.0) << T;
    }
  }
  EXPECT_GE(all["lqr1"]["scan"].back()[1].get<double>(), 1.0);
  // The TS-PDC: certified on its discretised vertices by LMIs; its scan holds (T, certified),
  // certified below the limit and not at the first period beyond it.
  EXPECT_NE(all["ts"]["method"].get<std::string>().find("Tanaka-Wang"), std::string::npos);
  const double ts_limit = all["ts"]["max_stable_sample_time"].get<double>();
  for (const auto& point : all["ts"]["scan"]) {
    EXPECT_EQ(point[1].get<bool>(), point[0].get<double>() <= ts_limit) << point.dump();
  }
}

// --only takes the pair names the analysis prints; a PDC with its fuzzy observer has no T*
// (its vertex LMIs certify the state-feedback loop alone), with the reason, while the PDC's
// own entry keeps its certified period.
TEST(CliSamplingTest, PairsByNameAndNoPairTStarThatIgnoresItsObserver) {
  const auto r = RunCli("sampling --json --only lqr1+obs --only ts+tso");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["sampling"];
  std::set<std::string> names;
  for (const auto& [name, entry] : all.items()) names.insert(name);
  EXPECT_EQ(names, (std::set<std::string>{"lqr1+obs", "ts+tso"}));
  EXPECT_GT(all["lqr1+obs"]["max_stable_sample_time"].get<double>(), 0.0);
  EXPECT_TRUE(all["ts+tso"]["max_stable_sample_time"].is_null());
  EXPECT_NE(all["ts+tso"]["method"].get<std::string>().find("observer"), std::string::npos)
      << all["ts+tso"].dump();
  const auto ts = nlohmann::json::parse(RunCli("sampling --json --only ts").out)["sampling"];
  EXPECT_GT(ts["ts"]["max_stable_sample_time"].get<double>(), 0.0);
  EXPECT_TRUE(ts["ts+tso"]["max_stable_sample_time"].is_null());
}

// A sampled run of a continuous design with a rate limit ([actuators]'s): the study's
// continuous twins drop the rate limit with the sampling (a continuous loop has none) and the
// sampled ones keep it, so the analysis and the +10 % search run.
TEST(CliSamplingTest, ARateLimitedDigitalRunIsAnalysed) {
  const auto dir = testing::MakeTempDir("sampling-rate");
  testing::WriteText(dir / "s.toml",
                     "[actuators]\ntorque_limit = [2000, 500]\nrate_limit = [1e5, 3e4]\n"
                     "[[controller]]\nname = \"pp\"\ntype = \"place\"\n"
                     "poles = [-8, -9, -10, -11]\n"
                     "[[simulation]]\nname = \"digital\"\ncontroller = \"pp\"\n"
                     "x0 = [0.2, 0.1, 0, 0]\nt_end = 2.0\nsample_time = 0.005\n");
  const auto r = RunCli("sampling --json --scenario s.toml", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json pp = nlohmann::json::parse(r.out)["sampling"]["pp"];
  EXPECT_GT(pp["max_stable_sample_time"].get<double>(), 0.005);
  EXPECT_EQ(pp["simulation"], "digital");
  std::filesystem::remove_all(dir);
}

// With a delay, T* moves (for pp1's fast poles it grows: the delay's phase happens to help at
// these periods), and the sampled simulation on the linear plant confirms it: stable just
// below T*, diverging just above.
TEST(CliSamplingTest, TheDelayedLimitIsWhereSimulatedRunsTurnUnstable) {
  const auto delayed = RunCli("sampling --json --only pp1 --delay 0.005");
  ASSERT_EQ(delayed.exit_code, 0) << delayed.err;
  const double t_star =
      nlohmann::json::parse(delayed.out)["sampling"]["pp1"]["max_stable_sample_time"];
  EXPECT_GE(t_star, 0.005);  // no period shorter than the delay is scanned
  const auto dir = testing::MakeTempDir("sampling-delay");
  std::string text =
      "[[controller]]\nname = \"pp1\"\ntype = \"place\"\npoles = [-50, -50, -5, -5]\n";
  for (const auto& [name, factor] : {std::pair{"below", 0.95}, std::pair{"above", 1.05}}) {
    const double T = factor * t_star;
    text += fmt::format(
        "[[simulation]]\nname = \"{}\"\nplant = \"linear\"\ncontroller = \"pp1\"\n"
        "x0 = [0.1, 0, 0, 0]\nt_end = {}\noutput_dt = {}\nsample_time = {}\ndelay = 0.005\n",
        name, 600 * T, T, T);
  }
  testing::WriteText(dir / "s.toml", text);
  // simulate exits 3 when a run diverges, naming it on stderr.
  const auto text_run = RunCli("simulate --scenario s.toml", dir);
  EXPECT_EQ(text_run.exit_code, 3) << text_run.out << text_run.err;
  EXPECT_NE(text_run.err.find("simulation 'above' diverged"), std::string::npos) << text_run.err;
  EXPECT_EQ(text_run.err.find("'below'"), std::string::npos) << text_run.err;
  std::filesystem::remove_all(dir);
}

TEST(CliSamplingTest, BadInputIsExitTwoOnOneLine) {
  for (const char* args : {"sampling --only nope", "sampling --delay -1", "sampling --delay x"}) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

// A direct discrete design: `sampling` analyses it at its own period only (design_sample_time
// in the JSON), and a simulation that would run it at another period is refused, exit 2, with
// the field named and nothing written.
TEST(CliSamplingTest, DiscreteDesignsAreAnalysedAtTheirPeriodAndRunOnlyThere) {
  const auto dir = testing::MakeTempDir("sampling-discrete");
  const std::string designs = R"(
[[controller]]
name = "k"
type = "lqr"
Q = [10, 10, 1, 1]
R = [1, 1]
sample_time = 0.005

[[observer]]
name = "o"
type = "place"
poles = [-30, -31, -32, -33]
sample_time = 0.005
)";
  testing::WriteText(dir / "ok.toml", designs + R"(
[[simulation]]
name = "run"
controller = "k"
observer = "o"
x0 = [0.1, 0, 0, 0]
t_end = 1
sample_time = 0.005
)");
  // A delay beyond the period is not analysed (the sampled loop holds at most one period), and
  // says so: not the spectral radius of a delay clamped to the period.
  const auto late = RunCli("sampling --json --scenario ok.toml --only k --delay 0.02", dir);
  ASSERT_EQ(late.exit_code, 0) << late.err;
  const nlohmann::json k = nlohmann::json::parse(late.out)["sampling"]["k"];
  EXPECT_TRUE(k["max_stable_sample_time"].is_null()) << late.out;
  EXPECT_NE(k["method"].get<std::string>().find("longer than its period"), std::string::npos)
      << late.out;
  const auto r = RunCli("sampling --json --scenario ok.toml", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["sampling"];
  for (const char* name : {"k", "k+o"}) {
    ASSERT_TRUE(all.contains(name)) << r.out;
    EXPECT_EQ(all[name]["design_sample_time"], 0.005) << name;
    EXPECT_EQ(all[name]["max_stable_sample_time"], 0.005) << name;
    ASSERT_EQ(all[name]["scan"].size(), 1u) << name;
    EXPECT_LT(all[name]["scan"][0][1].get<double>(), 1.0) << name;
    EXPECT_TRUE(all[name]["degraded_10pct_sample_time"].is_null()) << name;
  }
  testing::WriteText(dir / "bad.toml", designs + R"(
[[simulation]]
name = "run"
controller = "k"
x0 = [0.1, 0, 0, 0]
sample_time = 0.001
)");
  const auto bad = RunCli("simulate --scenario bad.toml --out runs", dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("simulation[1].sample_time: controller \"k\" is a discrete design at "
                         "0.005 s"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(testing::CountLines(bad.err), 1) << bad.err;
  EXPECT_TRUE(bad.out.empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "runs"));
}

}  // namespace
}  // namespace armctl
