#include "armctl/scenario/scenario.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace armctl::scenario {
namespace {

void ExpectSameParameters(const model::ArmParameters& a, const model::ArmParameters& b) {
  for (const model::ParameterField& f : model::ArmParameterFields()) {
    EXPECT_EQ(a.*f.member, b.*f.member) << f.name;
  }
}

TEST(ScenarioTest, EmbeddedThesisIsTable22) {
  const Scenario s = ThesisScenario();
  EXPECT_EQ(s.name, "thesis");
  ExpectSameParameters(s.plant, model::ArmParameters{});
}

TEST(ScenarioTest, EmbeddedTextIsTheRepositoryFile) {
  const Scenario file = LoadScenarioFile(ARMCTL_SOURCE_DIR "/scenarios/thesis.toml");
  ExpectSameParameters(file.plant, ThesisScenario().plant);
}

TEST(ScenarioTest, EmptyFileGivesDefaults) {
  ExpectSameParameters(ParseScenario("", "empty.toml").plant, model::ArmParameters{});
}

TEST(ScenarioTest, IntegersAreAcceptedAsNumbers) {
  const Scenario s = ParseScenario("[plant]\nm1 = 20\nd1 = 0\n", "int.toml");
  EXPECT_EQ(s.plant.m1, 20.0);
  EXPECT_EQ(s.plant.d1, 0.0);
}

TEST(ScenarioTest, ResolvedTomlLoadsBackToTheSameStudy) {
  const Scenario s = ParseScenario(
      "name = \"odd\"\n[plant]\nm1 = 0.1\nlc2 = 0.30000000000000004\ng = 0\nI2 = 1e-9\n", "a");
  const Scenario back = ParseScenario(ToToml(s), "b");
  EXPECT_EQ(back.name, "odd");
  ExpectSameParameters(back.plant, s.plant);
  // And the thesis, through the printed form.
  ExpectSameParameters(ParseScenario(ToToml(ThesisScenario()), "c").plant, model::ArmParameters{});
}

struct BadInput {
  const char* label;
  const char* text;
  const char* expected;  // substring of what()
};

class ScenarioRefusalTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(ScenarioRefusalTest, NamesFileLineKeyAndReason) {
  const BadInput& c = GetParam();
  try {
    ParseScenario(c.text, "bad.toml");
    FAIL() << c.label << ": accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(c.expected), std::string::npos) << "got: " << what;
    EXPECT_EQ(what.rfind("bad.toml:", 0), 0u) << "got: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllRules, ScenarioRefusalTest,
    ::testing::Values(
        BadInput{"syntax", "[plant\nm1 = 1\n", "bad.toml:1: TOML syntax error"},
        BadInput{"unknown key", "[plant]\nm1 = 1\nmass1 = 2\n",
                 "bad.toml:3: plant.mass1: unknown key"},
        BadInput{"unknown table", "[plantt]\nm1 = 1\n", "bad.toml:1: plantt: unknown key"},
        BadInput{"wrong type", "[plant]\nm2 = \"heavy\"\n",
                 "bad.toml:2: plant.m2: expected a number, got string"},
        BadInput{"bool", "[plant]\nd1 = true\n", "plant.d1: expected a number, got boolean"},
        BadInput{"plant not table", "plant = 3\n", "bad.toml:1: plant: expected a table"},
        BadInput{"inf", "[plant]\nI1 = inf\n", "bad.toml:2: plant.I1: expected a finite number"},
        BadInput{"nan", "[plant]\ng = nan\n", "bad.toml:2: plant.g: expected a finite number"},
        BadInput{"m <= 0", "[plant]\nm1 = 0\n", "bad.toml:2: plant.m1: must be > 0 (got 0)"},
        BadInput{"m < 0", "[plant]\nm2 = -1.5\n", "plant.m2: must be > 0 (got -1.5)"},
        BadInput{"I <= 0", "[plant]\nI2 = 0.0\n", "plant.I2: must be > 0"},
        BadInput{"l <= 0", "[plant]\nl2 = -0.45\n", "plant.l2: must be > 0"},
        BadInput{"lc < 0", "[plant]\nlc1 = -0.01\n", "plant.lc1: must be >= 0"},
        BadInput{"g < 0", "[plant]\ng = -9.81\n", "plant.g: must be >= 0"},
        BadInput{"d < 0", "[plant]\n\nd2 = -5\n", "bad.toml:3: plant.d2: must be >= 0"},
        BadInput{"name type", "name = 3\n", "bad.toml:1: name: expected a string"},
        BadInput{"empty name", "name = \"\"\n", "name: must not be empty"}),
    [](const auto& info) {
      std::string s = info.param.label;
      for (char& ch : s) {
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return s;
    });

TEST(ScenarioTest, MissingFileIsAScenarioError) {
  EXPECT_THROW(LoadScenarioFile("/nonexistent/armctl.toml"), ScenarioError);
  try {
    LoadScenarioFile("/nonexistent/armctl.toml");
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/armctl.toml: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace armctl::scenario
