// Which units armctl export writes, their names, periods and limits; and that no text of the
// user's can break the C it is written into.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "armctl/codegen/c_export.hpp"
#include "codegen/compiled_unit.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using codegen::ExportRequest;
using codegen::PlanExport;

std::vector<std::string> Names(const std::vector<codegen::ExportUnit>& units) {
  std::vector<std::string> names;
  for (const auto& u : units) names.push_back(u.name);
  return names;
}

scenario::Scenario Digital() {
  return scenario::LoadScenarioFile(std::filesystem::path(testing::SourceDir()) /
                                    "scenarios/digital.toml");
}

TEST(ExportPlanTest, CIdentifiersOfScenarioNames) {
  EXPECT_EQ(codegen::CIdentifier("lqr1"), "lqr1");
  EXPECT_EQ(codegen::CIdentifier("pdc.v2-fast"), "pdc_v2_fast");
  EXPECT_EQ(codegen::CIdentifier("2dof"), "c_2dof");
}

TEST(ExportPlanTest, EveryControllerThenEveryPairTheSimulationsRun) {
  const auto units = PlanExport(scenario::ThesisScenario(), {});
  EXPECT_EQ(Names(units),
            (std::vector<std::string>{"lqr1", "lqr2", "pp1", "pp2", "ts", "ts_sweep", "ts_mb",
                                      "pdg", "lqr1_obs", "lqr2_obs", "pp1_obs", "pp2_obs", "ts_tso",
                                      "ts_mb_tso_mb"}));
  for (const auto& u : units) {
    // Alone: the full state; with the Luenberger observer: y = [q1, q2]; with the thesis's
    // fuzzy observers, whose premises come from the plant: the four numbers.
    const bool fuzzy_observer = u.observer && u.observer->rfind("tso", 0) == 0;
    EXPECT_EQ(u.readings, !u.observer || fuzzy_observer ? 4 : 2) << u.name;
    EXPECT_DOUBLE_EQ(u.sample_time, codegen::kDefaultSampleTime) << u.name;
    // The thesis's simulations and its [sweep] (ts_sweep's only run) say torque_limit =
    // "none", and so the units they run, alone or paired, have no limit.
    EXPECT_FALSE(u.torque_limit) << u.name;
  }
}

TEST(ExportPlanTest, OnlyNamesUnitsThreeWays) {
  const auto s = scenario::ThesisScenario();
  ExportRequest request;
  request.only = {"lqr1+obs", "pp2", "ts_tso", "pp2"};
  EXPECT_EQ(Names(PlanExport(s, request)), (std::vector<std::string>{"lqr1_obs", "pp2", "ts_tso"}));
  request.only = {"lqr9"};
  try {
    PlanExport(s, request);
    FAIL() << "an unknown name was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only: no controller or controller+observer pair 'lqr9'"),
              std::string::npos)
        << e.what();
    // The library names its field; the CLI says which flag sets it.
    EXPECT_EQ(std::string(e.what()).rfind("only: ", 0), 0u) << e.what();
  }
}

TEST(ExportPlanTest, TwoNamesThatBecomeOneCNameAreRefused) {
  const auto s = scenario::ParseScenario(
      "[[controller]]\nname = \"a-b\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
      "[[controller]]\nname = \"a_b\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n",
      "clash.toml");
  EXPECT_THROW(
      {
        try {
          PlanExport(s, {});
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("'a-b' and 'a_b' both become the C name 'a_b'"),
                    std::string::npos)
              << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST(ExportPlanTest, ANameOfAStandardHeaderIsRefused) {
  const auto s = scenario::ParseScenario(
      "[[controller]]\nname = \"math\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n", "math.toml");
  EXPECT_THROW(PlanExport(s, {}), std::invalid_argument);
}

TEST(ExportPlanTest, PeriodOfADiscreteDesignASimulationOrTheOption) {
  const auto s = Digital();
  const auto units = PlanExport(s, {});
  const auto find = [&](const std::string& name) {
    for (const auto& u : units) {
      if (u.name == name) return u;
    }
    throw std::invalid_argument(name);
  };
  EXPECT_DOUBLE_EQ(find("lqr1_100hz").sample_time, 0.01);  // its design's
  EXPECT_DOUBLE_EQ(find("lqr1_100hz_obs_100hz").sample_time, 0.01);
  EXPECT_DOUBLE_EQ(find("lqr1").sample_time, 0.001);  // emulated at 1 kHz by a simulation
  EXPECT_NE(find("lqr1").sample_time_from.find("lqr1_emulated_1khz"), std::string::npos);
  ExportRequest request;
  request.only = {"lqr1"};
  request.sample_time = 0.004;
  EXPECT_DOUBLE_EQ(PlanExport(s, request)[0].sample_time, 0.004);
  request.only = {"lqr1_100hz"};
  EXPECT_THROW(PlanExport(s, request), std::invalid_argument);  // runs at no other period
  request.sample_time = 0.01;
  EXPECT_DOUBLE_EQ(PlanExport(s, request)[0].sample_time, 0.01);
  for (const double bad : {0.0, -1e-3, 11.0, std::nan("")}) {
    request.sample_time = bad;
    EXPECT_THROW(PlanExport(s, request), std::invalid_argument) << bad;
  }
}

TEST(ExportPlanTest, TorqueLimitOfASimulationOrTheOption) {
  const auto s = scenario::LoadScenarioFile(std::filesystem::path(testing::SourceDir()) /
                                            "tests/data/scenarios/export.toml");
  ExportRequest request;
  request.only = {"lqr-tilted+obs_tilted", "lqr-tilted"};
  auto units = PlanExport(s, request);
  ASSERT_TRUE(units[0].torque_limit);
  EXPECT_EQ(*units[0].torque_limit, Eigen::Vector2d(150.0, 60.0));
  // No simulation runs it alone: the limits of its controller's first simulation (the pair's),
  // as the regions study runs it.
  ASSERT_TRUE(units[1].torque_limit);
  EXPECT_EQ(*units[1].torque_limit, Eigen::Vector2d(150.0, 60.0));
  EXPECT_NE(units[1].torque_limit_from.find("as a study running the unit alone"), std::string::npos)
      << units[1].torque_limit_from;
  request.torque_limit = Eigen::Vector2d(10.0, 20.0);
  units = PlanExport(s, request);
  EXPECT_EQ(*units[1].torque_limit, Eigen::Vector2d(10.0, 20.0));
  // +inf frees its joint (the CLI's "none"); NaN, -inf and 0 are refused.
  request.torque_limit = Eigen::Vector2d(10.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(*PlanExport(s, request)[1].torque_limit, *request.torque_limit);
  for (const double bad : {std::nan(""), -std::numeric_limits<double>::infinity(), 0.0}) {
    request.torque_limit = Eigen::Vector2d(10.0, bad);
    EXPECT_THROW(PlanExport(s, request), std::invalid_argument) << bad;
  }
}

// A controller nothing runs clips at the scenario's [actuators], torque and rate, as the regions
// study runs it (study::MotorsOf).
TEST(ExportPlanTest, AControllerNothingRunsHasTheActuatorsLimits) {
  const auto s = scenario::ParseScenario(R"(
[actuators]
torque_limit = [30.0, 4.0]
rate_limit = [1000.0, 200.0]
[[controller]]
name = "k"
type = "lqr"
Q = [10, 10, 1, 1]
R = [1, 1]
)",
                                         "export test");
  const auto units = PlanExport(s, {});
  ASSERT_EQ(units.size(), 1u);
  ASSERT_TRUE(units[0].torque_limit && units[0].rate_limit);
  EXPECT_EQ(*units[0].torque_limit, Eigen::Vector2d(30.0, 4.0));
  EXPECT_EQ(*units[0].rate_limit, Eigen::Vector2d(1000.0, 200.0));
  EXPECT_NE(units[0].torque_limit_from.find("[actuators]"), std::string::npos);
}

// An MPC's QP is bounded by the limits it was designed with ([actuators]): a unit clipped at
// other limits would not be the design, and is refused with the reason.
TEST(ExportPlanTest, AnMpcIsNotExportedUnderAnotherTorqueLimit) {
  const auto s = scenario::LoadScenarioFile(std::filesystem::path(testing::SourceDir()) /
                                            "scenarios/mpc.toml");
  ExportRequest request;
  request.only = {"mpc_100hz"};
  ASSERT_EQ(PlanExport(s, request).at(0).torque_limit, Eigen::VectorXd(s.actuators->torque_limit));
  request.torque_limit = Eigen::Vector2d(10.0, 1.0);
  try {
    PlanExport(s, request);
    FAIL() << "an mpc unit under another limit was planned";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plans within [actuators]'s torque limit ([80, 15] N m)"),
              std::string::npos)
        << e.what();
  }
  request.torque_limit = Eigen::VectorXd(s.actuators->torque_limit);  // the same: accepted
  EXPECT_NO_THROW(PlanExport(s, request));
}

// The scenario's path and its text reach the header's comment: a path holding a comment's end,
// a trigraph and bytes that are not ASCII leaves C that still compiles under -Werror.
TEST(ExportPlanTest, NoUserTextEndsTheHeaderComment) {
  const auto s = scenario::ThesisScenario();
  ExportRequest request;
  request.only = {"pp1"};
  const auto unit = PlanExport(s, request)[0];
  const auto designs = study::DesignController(s.plant, *s.FindController("pp1"));
  const codegen::CFiles files = codegen::ExportC(
      unit, s, designs, nullptr, {"armctl */ int broken; /*", "/tmp/x*/?\?/\n#error \xc3\xa9"});
  EXPECT_EQ(files.header.find("*/ int broken"), std::string::npos);
  EXPECT_EQ(files.header.find("?\?/"), std::string::npos);
  const auto dir = testing::MakeTempDir("codegen-comment");
  testing::WriteUnit(dir, unit.name, files);
  std::vector<std::string> args = testing::kStrictC99;
  args.insert(args.end(), {"-c", "pp1.c", "-o", "pp1.o"});
  EXPECT_NO_THROW(testing::RunCompiler(ARMCTL_TEST_GCC, args, dir));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armctl
