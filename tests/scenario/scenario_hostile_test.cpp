// Hostile and edge-case scenario input: names that would be paths, numbers that do not convert
// exactly, structures that overflow a recursive parser, arms nobody can compute with, runs
// whose output would not fit in memory. Every one is refused with file, line, key and reason;
// what loads round-trips through `armctl scenario` exactly.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl::scenario {
namespace {

namespace fs = std::filesystem;

const fs::path kRegressions = fs::path(testing::SourceDir()) / "tests/data/regressions";

std::string Refusal(const std::string& text) {
  try {
    ParseScenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

constexpr const char* kController =
    "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [1e3, 1e3, 1, 1]\nR = [1, 1]\n";

std::string Simulation(const std::string& name, const std::string& extra = "") {
  return std::string(kController) + "[[simulation]]\nname = \"" + name +
         "\"\ncontroller = \"k\"\nx0 = [0.1, 0, 0, 0]\nt_end = 0.2\n" + extra;
}

TEST(ScenarioNamesTest, PathsAreNotNames) {
  for (const std::string& name :
       std::vector<std::string>{"../escaped", "a/b", "/abs", "", ".hidden", "-dash", "a b",
                                "x'; system('touch p')", std::string(65, 'a')}) {
    const std::string why = Refusal(Simulation(name));
    EXPECT_NE(why.find("simulation[1].name"), std::string::npos) << name << ": " << why;
    EXPECT_EQ(why.rfind("bad.toml:", 0), 0u) << why;
  }
  EXPECT_EQ(Refusal(Simulation("fig3_2a.v-2")), "accepted");
  EXPECT_EQ(Refusal(Simulation(std::string(64, 'a'))), "accepted");
}

TEST(ScenarioNamesTest, ControllerAndObserverNamesToo) {
  EXPECT_NE(Refusal("[[controller]]\nname = \"../k\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\n"
                    "R = [1, 1]\n")
                .find("bad.toml:2: controller[1].name: \"../k\" is not a name"),
            std::string::npos);
  EXPECT_NE(Refusal("[[observer]]\nname = \"o/1\"\ntype = \"lqr\"\nQ = [1, 1, 1, 1]\nR = [1, 1]\n")
                .find("observer[1].name"),
            std::string::npos);
  EXPECT_NE(Refusal(std::string(kController) + kController).find("duplicate controller name \"k\""),
            std::string::npos);
}

TEST(ScenarioNumbersTest, IntegersBeyond2To53AreRefusedNotZero) {
  const std::string big = "9007199254740993";
  EXPECT_NE(Refusal("[plant]\nm1 = " + big + "\n").find("plant.m1: integer beyond 2^53"),
            std::string::npos);
  EXPECT_NE(Refusal("[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [" + big +
                    ", 1, 1, 1]\nR = [1, 1]\n")
                .find("controller[1].Q: element 1 is an integer beyond 2^53"),
            std::string::npos);
  EXPECT_NE(
      Refusal(Simulation("s", "").replace(Simulation("s").find("x0 = [0.1"), 9, "x0 = [" + big))
          .find("simulation[1].x0"),
      std::string::npos);
  // 2^53 itself is exact.
  const Scenario exact = ParseScenario(
      "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [9007199254740992, 1, 1, 1]\nR = [1, 1]\n",
      "ok");
  EXPECT_EQ(std::get<LqrSpec>(exact.controllers[0].kind).Q(0, 0), 9007199254740992.0);
}

TEST(ScenarioStructureTest, DeepKeysAndNestingAreRefusedBeforeParsing) {
  std::string dotted = "a";
  for (int i = 0; i < 35000; ++i) dotted += ".a";
  EXPECT_NE(Refusal(dotted + " = 1\n").find("bad.toml:1: a dotted key or table name of more than"),
            std::string::npos);
  EXPECT_NE(Refusal("[" + dotted + "]\n").find("more than 16 parts"), std::string::npos);
  EXPECT_NE(Refusal("x = " + std::string(5000, '[') + "\n").find("nested deeper than 32"),
            std::string::npos);
  // Dots and brackets inside strings and values are not structure.
  EXPECT_EQ(Refusal("description = \"" + dotted + std::string(100, '[') + "\"\n"), "accepted");
  EXPECT_NE(Refusal(std::string(kMaxScenarioBytes + 1, ' ')).find("larger than"),
            std::string::npos);
}

TEST(ScenarioFileTest, FoldersDevicesAndHugeFilesAreNotScenarios) {
  const auto dir = testing::MakeTempDir("scenario-file");
  const auto what = [](const fs::path& p) {
    try {
      LoadScenarioFile(p);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(what(dir).find("is a folder"), std::string::npos);
  EXPECT_NE(what("/dev/zero").find("not a regular file"), std::string::npos);
  EXPECT_NE(what(dir / "missing.toml").find("cannot open it"), std::string::npos);
  testing::WriteText(dir / "big.toml", std::string(kMaxScenarioBytes + 10, '#'));
  EXPECT_NE(what(dir / "big.toml").find("a scenario is at most"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ScenarioPlantTest, ArmsWithoutAComputableMassMatrixAreRefused) {
  const std::string huge = Refusal("[plant]\nm1 = 1e300\nm2 = 1e300\nl1 = 1e300\n");
  EXPECT_NE(huge.find("bad.toml:1: plant: these masses, lengths and inertias give a mass matrix "
                      "that is not finite"),
            std::string::npos)
      << huge;
  const std::string tiny = Refusal("[plant]\nm1 = 1e-300\nm2 = 1e-300\nI1 = 1e-300\nI2 = 1e-300\n");
  EXPECT_NE(tiny.find("plant: these masses"), std::string::npos) << tiny;
  EXPECT_NE(tiny.find("singular"), std::string::npos) << tiny;
}

TEST(ScenarioRunBoundsTest, RunsThatCannotFitOrFinishAreRefused) {
  EXPECT_NE(
      Refusal(Simulation("r", "").replace(Simulation("r").find("t_end = 0.2"), 11, "t_end = 1e9"))
          .find("simulation[1].t_end: t_end / output_dt = 1e+12 output samples, more "
                "than the bound"),
      std::string::npos);
  for (const char* dt : {"1e-15", "1e-300", "0.5", "0"}) {
    const std::string why =
        Refusal(Simulation("r", std::string("plant = \"mujoco\"\nmujoco_timestep = ") + dt + "\n"));
    EXPECT_NE(why.find("simulation[1].mujoco_timestep: must be in [1e-06, 0.01] s"),
              std::string::npos)
        << dt << ": " << why;
  }
  EXPECT_NE(Refusal(Simulation("r", "integrator = \"rk4\"\ndt = 1e-12\noutput_dt = 1e-3\n"))
                .find("simulation[1].dt"),
            std::string::npos);
}

TEST(ScenarioTypesTest, UnknownTypeListsEveryKind) {
  EXPECT_NE(Refusal("[[controller]]\nname = \"c\"\ntype = \"pid\"\n")
                .find("unknown type \"pid\" (expected \"lqr\", \"place\", \"ts-pdc\", "
                      "\"pd-gravity\", \"computed-torque\", \"sliding-mode\", \"adaptive\", "
                      "\"passivity\", \"mpc\" or \"nmpc\")"),
            std::string::npos);
  EXPECT_NE(Refusal("[[observer]]\nname = \"o\"\ntype = \"kalman\"\n")
                .find("unknown type \"kalman\" (expected \"lqr\", \"place\" or \"ts\")"),
            std::string::npos);
}

TEST(ScenarioDecayTest, MaxIsForControllersOnly) {
  EXPECT_NE(Refusal("[[observer]]\nname = \"o\"\ntype = \"ts\"\ndecay = \"max\"\n")
                .find("observer[1].decay: \"max\" is for controllers"),
            std::string::npos);
}

// Every regression input is refused cleanly or loads; what loads prints TOML that loads back to
// the same scenario, and prints the same TOML again (a fixed point).
TEST(ScenarioRegressionTest, CorpusIsRefusedOrRoundTrips) {
  int loaded = 0, refused = 0;
  for (const auto& folder : {"scenarios", "roundtrip", "newer-commands"}) {
    for (const auto& entry : fs::directory_iterator(kRegressions / folder)) {
      if (entry.path().extension() == ".csv" || entry.path().extension() == ".md") continue;
      Scenario s;
      try {
        s = LoadScenarioFile(entry.path());
      } catch (const ScenarioError& e) {
        ++refused;
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << entry.path();
        continue;
      }
      ++loaded;
      const std::string once = ToToml(s);
      Scenario back;
      ASSERT_NO_THROW(back = ParseScenario(once, "once")) << entry.path() << "\n" << once;
      EXPECT_EQ(back.name, s.name) << entry.path();
      EXPECT_EQ(back.description, s.description) << entry.path();
      EXPECT_EQ(back.simulations.size(), s.simulations.size()) << entry.path();
      EXPECT_EQ(ToToml(back), once) << entry.path();
    }
  }
  EXPECT_GE(loaded, 20);   // the round-trip corpus loads
  EXPECT_GE(refused, 19);  // the hostile scenarios do not (newer-commands/: all ten)
}

// Integer keys take TOML integers in their range: the largest seed loads and is written back
// as it was; a float, even a whole one, is refused (1e19 printed an integer that did not load).
TEST(ScenarioNumbersTest, SeedsAreIntegersInRange) {
  const std::string sampled =
      "[[simulation]]\nname = \"s\"\nsample_time = 0.01\n"
      "[simulation.sensor]\nseed = ";
  const Scenario max = ParseScenario(sampled + "9223372036854775807\n", "max.toml");
  EXPECT_EQ(max.simulations[0].options.sampling->sensor.seed, 9223372036854775807ULL);
  EXPECT_EQ(ToToml(ParseScenario(ToToml(max), "rt")), ToToml(max));
  for (const char* bad : {"-1", "1e19", "1e300", "9007199254740994.0", "3.0", "\"7\""}) {
    const std::string why = Refusal(sampled + bad + "\n");
    EXPECT_NE(why.find("bad.toml:5: simulation[1].sensor.seed: "), std::string::npos)
        << bad << ": " << why;
  }
  EXPECT_NE(Refusal("[uncertainty]\nm1 = { rel = 0.1 }\nsamples = 0\n")
                .find("uncertainty.samples: must be in [1, 1000000] (got 0)"),
            std::string::npos);
}

TEST(ScenarioRegressionTest, StringsWithQuotesAndNewlinesRoundTrip) {
  Scenario s;
  s.name = "x\n'''y";
  s.description = "\nlead \"q\" \\ tab\t ''' [[simulation]]\nname = 'x' \x01 \x7f é";
  const Scenario back = ParseScenario(ToToml(s), "rt");
  EXPECT_EQ(back.name, s.name);
  EXPECT_EQ(back.description, s.description);
  EXPECT_TRUE(back.simulations.empty());
}

}  // namespace
}  // namespace armctl::scenario
