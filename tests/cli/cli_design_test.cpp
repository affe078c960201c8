// End-to-end tests of `armctl design`.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armctl/io/json.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

TEST(CliDesignTest, JsonHasEveryThesisDesign) {
  const auto r = RunCli("design --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const char* name : {"lqr1", "lqr2", "pp1", "pp2"}) {
    ASSERT_TRUE(j["controllers"].contains(name)) << name;
    const auto& c = j["controllers"][name];
    EXPECT_EQ(io::MatrixFromJson(c["K"]).rows(), 2);
    EXPECT_EQ(io::MatrixFromJson(c["K"]).cols(), 4);
    EXPECT_EQ(c["closed_loop_poles"].size(), 4u);
    for (const auto& p : c["closed_loop_poles"]) EXPECT_LT(p[0].get<double>(), 0.0);
  }
  EXPECT_EQ(j["controllers"]["lqr1"]["type"], "lqr");
  EXPECT_NEAR(j["controllers"]["lqr1"]["K"][0][0].get<double>(), 31663.09, 0.011);
  EXPECT_NEAR(j["controllers"]["pp2"]["K"][0][0].get<double>(), 10117.04, 0.011);
  EXPECT_LT(j["controllers"]["lqr2"]["riccati_residual"].get<double>(), 1e-10);
  // The fuzzy designs (section 4): certified, with the computed premise bounds.
  const auto& ts = j["controllers"]["ts"];
  EXPECT_EQ(ts["rules"], 32);
  EXPECT_EQ(ts["F"].size(), 32u);
  EXPECT_EQ(ts["vertices"].size(), 32u);
  EXPECT_TRUE(ts["certified"].get<bool>());
  EXPECT_NEAR(ts["premise_bounds"][0][0].get<double>(), -2.515, 1e-3);
  EXPECT_NEAR(ts["decay"].get<double>(), 0.51, 1e-12);
  EXPECT_EQ(j["observers"]["tso"]["K"].size(), 32u);
  const auto& obs = j["observers"]["obs"];
  EXPECT_NEAR(obs["L"][2][0].get<double>(), 253.99, 0.011);
  EXPECT_EQ(obs["poles"].size(), 4u);
}

TEST(CliDesignTest, OnlySelectsOneDesign) {
  const auto r = RunCli("design --only pp1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["controllers"].size(), 1u);
  EXPECT_TRUE(j["observers"].empty());
  const auto text = RunCli("design --only obs");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("observer 'obs'"), std::string::npos);
  EXPECT_EQ(text.out.find("controller"), std::string::npos);
}

TEST(CliDesignTest, UnknownOnlyNameIsBadInput) {
  const auto r = RunCli("design --only lqr9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no controller or observer named 'lqr9'"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliDesignTest, BadScenarioEntryExitsTwo) {
  const auto dir = testing::MakeTempDir("design-bad");
  testing::WriteText(dir / "s.toml", "[[controller]]\nname = \"x\"\ntype = \"lqg\"\n");
  const auto r = RunCli("design --scenario s.toml", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("s.toml:3: controller[1].type: unknown type"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::filesystem::remove_all(dir);
}

// The gain-norm objective from a scenario file: the JSON carries the certified bound, which
// every rule's gain respects; the thesis's design states none.
TEST(CliDesignTest, GainObjectiveReportsItsBound) {
  const auto dir = testing::MakeTempDir("design-gain");
  testing::WriteText(dir / "s.toml",
                     "[[controller]]\nname = \"tg\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                     "decay = 0.3\ngain_bound = \"min\"\n");
  const auto r = RunCli("design --json --scenario s.toml", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto& tg = j["controllers"]["tg"];
  ASSERT_TRUE(tg["gain_bound"].is_number()) << tg.dump();
  const double bound = tg["gain_bound"].get<double>();
  EXPECT_LE(tg["max_gain_norm"].get<double>(), bound * (1.0 + 1e-6));
  EXPECT_GT(tg["lmi_solves"].get<int>(), 2);
  const nlohmann::json thesis = nlohmann::json::parse(RunCli("design --json --only ts").out);
  EXPECT_TRUE(thesis["controllers"]["ts"]["gain_bound"].is_null()) << thesis.dump();
  std::filesystem::remove_all(dir);
}

// Without gravity and damping the arm is a pair of double integrators: its zero eigenvalues
// stay on the axis when Q = 0, so no stabilising Riccati solution exists (exit 3).
TEST(CliDesignTest, NumericalRefusalExitsThree) {
  const auto dir = testing::MakeTempDir("design-refuse");
  testing::WriteText(
      dir / "s.toml",
      "[plant]\ng = 0\nd1 = 0\nd2 = 0\n"
      "[[controller]]\nname = \"ok\"\ntype = \"place\"\npoles = [-1, -2, -3, -4]\n"
      "[[controller]]\nname = \"lazy\"\ntype = \"lqr\"\nQ = [0, 0, 0, 0]\nR = [1, 1]\n");
  const auto r = RunCli("design --json --scenario s.toml", dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("controller 'lazy'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stability boundary"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "half-written output: " << r.out;
  std::filesystem::remove_all(dir);
}

// Scripts grep for "infeasible"; "max" capped by the search bound says so.
TEST(CliDesignTest, InfeasibleAndCappedDesignsSaySo) {
  const auto dir = testing::MakeTempDir("design-lmi");
  testing::WriteText(dir / "inf.toml",
                     "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                     "decay = 0.5\ninput_bound = 1e-3\nx0 = [0.4, 0.4, 0, 0]\n");
  const auto inf = testing::RunCli("design --scenario inf.toml", dir);
  EXPECT_EQ(inf.exit_code, 3);
  EXPECT_NE(inf.err.find("infeasible"), std::string::npos) << inf.err;
  EXPECT_EQ(testing::CountLines(inf.err), 1) << inf.err;
  testing::WriteText(dir / "max.toml",
                     "[[controller]]\nname = \"t\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                     "decay = \"max\"\n");
  const auto max = testing::RunCli("design --scenario max.toml --json", dir);
  ASSERT_EQ(max.exit_code, 0) << max.err;
  const nlohmann::json j = nlohmann::json::parse(max.out);
  EXPECT_EQ(j["controllers"]["t"]["decay"].get<double>(), 5.0);
  ASSERT_EQ(j["controllers"]["t"]["warnings"].size(), 1u);
  EXPECT_EQ(j["controllers"]["t"]["warnings"][0], "decay: at least 5: the upper end of the search");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armctl
