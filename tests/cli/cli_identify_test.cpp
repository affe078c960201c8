// End-to-end tests of `armctl identify`: its JSON contract, the identified scenario it writes
// (which loads as it is, with the arm's dynamics), and bad input.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "armctl/model/base_parameters.hpp"
#include "armctl/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCliArgs;

TEST(CliIdentifyTest, JsonContractAndAScenarioThatLoads) {
  const auto dir = testing::MakeTempDir("cli-identify");
  const model::ArmParameters arm = testing::OtherArm();
  testing::WriteText(dir / "a.csv", testing::FourierMotionCsv(arm, 6.0, 500.0, 0.0, 0.0, 1));
  testing::WriteText(dir / "b.csv", testing::FourierMotionCsv(arm, 6.0, 500.0, 0.0, 0.0, 2));
  const auto r = RunCliArgs(
      {"identify", "--data", "a.csv", "--data", "b.csv", "--json", "--out", "ident"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["identification"];
  const model::BaseParameters truth = model::BaseOf(arm);
  for (int i = 0; i < model::kBaseParameterCount; ++i) {
    const std::string name(model::BaseParameterInfos()[static_cast<size_t>(i)].name);
    ASSERT_TRUE(j["base_parameters"].contains(name)) << name;
    EXPECT_NEAR(j["base_parameters"][name]["value"].get<double>(), truth(i), 1e-6 * truth(i))
        << name;
    EXPECT_TRUE(j["base_parameters"][name]["std"].is_number()) << name;
    EXPECT_DOUBLE_EQ(j["plant"][name].get<double>(),
                     j["base_parameters"][name]["value"].get<double>());
  }
  for (const char* key : {"condition_number", "residual_rms", "samples"}) {
    EXPECT_TRUE(j[key].is_number()) << key;
  }
  EXPECT_LT(j["condition_number"].get<double>(), 1e3);
  EXPECT_EQ(j["samples"].get<long>(), 2 * (3000 - 2 * j["half_window"].get<long>()));
  EXPECT_FALSE(j["ill_conditioned"].get<bool>());
  // The scenario loads as it is, and its arm has the identified dynamics.
  const scenario::Scenario s = scenario::LoadScenarioFile(dir / "ident/identified.toml");
  EXPECT_EQ(s.name, "identified");
  EXPECT_NE(s.description.find("a.csv, b.csv"), std::string::npos);
  EXPECT_LE((model::BaseOf(s.plant) - truth).cwiseQuotient(truth).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir / "ident/.armctl-output"));
  // Its [uncertainty]: each base parameter normal about its estimate with its std.
  ASSERT_TRUE(s.uncertainty);
  EXPECT_EQ(s.uncertainty->distribution, scenario::Distribution::kNormal);
  ASSERT_EQ(s.uncertainty->parameters.size(), 7u);
  for (const auto& p : s.uncertainty->parameters) {
    const auto& estimate = j["base_parameters"][p.name];
    EXPECT_NEAR(0.5 * (p.min + p.max), estimate["value"].get<double>(),
                1e-9 * std::abs(estimate["value"].get<double>()))
        << p.name;
    EXPECT_NEAR((p.max - p.min) / 6.0, estimate["std"].get<double>(),
                1e-9 * estimate["std"].get<double>() +
                    1e-15 * std::abs(estimate["value"].get<double>()))  // min, max rounded
        << p.name;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliIdentifyTest, BadFilesAndDataThatDetermineNothing) {
  const auto dir = testing::MakeTempDir("cli-identify-bad");
  std::string bad = "t,q1,q2,u1,u2\n";
  for (int k = 0; k < 60; ++k)
    bad += k == 30 ? "0.3,0.1,nan,1,2\n" : fmt::format("{},0.1,0.2,1,2\n", k * 0.01);
  testing::WriteText(dir / "bad.csv", bad);
  auto r = RunCliArgs({"identify", "--data", "bad.csv", "--out", "ident"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:32: column q2: nan is not finite"), std::string::npos) << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "ident"));
  r = RunCliArgs({"identify", "--data", "missing.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;
  // An arm held still: printed, flagged, refused (exit 3), nothing written.
  std::string still = "t,q1,q2,u1,u2\n";
  for (int k = 0; k < 2000; ++k) {
    still += fmt::format("{},{},{},{},{}\n", k * 1e-3, 0.3 + 1e-5 * ((k * 7919) % 13 - 6),
                         -0.2 + 1e-5 * ((k * 104729) % 11 - 5), 10.0 + 0.01 * ((k * 31) % 7 - 3),
                         1.0 + 0.01 * ((k * 17) % 5 - 2));
  }
  testing::WriteText(dir / "still.csv", still);
  r = RunCliArgs({"identify", "--data", "still.csv", "--json", "--out", "ident"}, dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["identification"]["ill_conditioned"].get<bool>());
  EXPECT_NE(r.err.find("do not determine a physical arm"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "ident"));
  std::filesystem::remove_all(dir);
}

// armctl excite: the JSON contract, a reference within the limits asked for, and a file that
// is never replaced.
TEST(CliExciteTest, ReferenceWithinTheLimitsAndNeverReplaced) {
  const auto dir = testing::MakeTempDir("cli-excite");
  auto r = RunCliArgs({"excite", "--out", "ref.csv", "--duration", "6", "--harmonics", "4",
                       "--limits", "q1=-0.6:0.9", "q2=0.7", "u1=60", "dq2=2", "--json"},
                      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["excitation"];
  EXPECT_EQ(j["file"], "ref.csv");
  EXPECT_LT(j["condition_number"].get<double>(), 100.0);
  EXPECT_EQ(j["harmonics"].get<int>(), 4);
  EXPECT_GE(j["q_range"][0][0].get<double>(), -0.6 - 1e-12);
  EXPECT_LE(j["q_range"][0][1].get<double>(), 0.9 + 1e-12);
  EXPECT_LE(j["q_range"][1][1].get<double>(), 0.7 + 1e-12);
  EXPECT_LE(j["qd_peak"][1].get<double>(), 2.0 + 1e-12);
  EXPECT_LE(j["u_peak"][0].get<double>(), 60.0 * (1 + 1e-12));
  const std::string csv = testing::ReadText(dir / "ref.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,q1,q2,dq1,dq2,ddq1,ddq2,u1,u2");
  EXPECT_EQ(testing::CountLines(csv), 1 + j["samples"].get<long>());
  // The file is there: a second run refuses to replace it, and leaves it as it was.
  r = RunCliArgs({"excite", "--out", "ref.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("ref.csv: exists"), std::string::npos) << r.err;
  EXPECT_EQ(testing::ReadText(dir / "ref.csv"), csv);
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--limits", "q1=1:-1"},
                                              {"--limits", "u3=1"},
                                              {"--limits", "dq1=fast"},
                                              {"--duration", "nan"},
                                              {"--harmonics", "1"},
                                              {"--limits", "q1=0.1:0.2", "u1=1"}}) {
    std::vector<std::string> args = {"excite", "--out", "new.csv"};
    args.insert(args.end(), bad.begin(), bad.end());
    r = RunCliArgs(args, dir);
    EXPECT_EQ(r.exit_code, 2) << bad.back() << ": " << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "new.csv")) << bad.back();
  }
  std::filesystem::remove_all(dir);
}

// identify --validate on the shipped scenario: the estimate within 3 sigma of the true arm,
// the comparison of designs, and the files of the test, which identify reads back to the same
// estimate.
TEST(CliIdentifyTest, ValidateInTheLoopWritesTheTestAndItsIdentification) {
  const auto dir = testing::MakeTempDir("cli-identify-validate");
  const std::string scenario = testing::SourceDir() + "/scenarios/identification.toml";
  auto r =
      RunCliArgs({"--scenario", scenario, "identify", "--validate", "--json", "--out", "v"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& v = j["validation"];
  EXPECT_TRUE(v["within_3_std"].get<bool>()) << v["error_in_std"].dump();
  EXPECT_TRUE(v["skipped"].is_null());
  for (const char* run : {"lqr_tilted_run", "pdc_run"}) {
    for (const char* on : {"nominal", "identified", "truth"}) {
      EXPECT_TRUE(v["simulations"][run][on]["succeeded"].is_boolean()) << run << " " << on;
    }
    EXPECT_TRUE(v["simulations"][run]["identified"]["succeeded"].get<bool>()) << run;
  }
  EXPECT_FALSE(v["simulations"]["lqr_tilted_run"]["nominal"]["succeeded"].get<bool>());
  for (const char* file : {"identified.toml", "excitation.csv", "motion.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "v" / file)) << file;
  }
  r = RunCliArgs({"identify", "--data", "v/motion.csv", "--json"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json again = nlohmann::json::parse(r.out)["identification"];
  for (const auto& [name, estimate] : j["identification"]["base_parameters"].items()) {
    EXPECT_NEAR(again["base_parameters"][name]["value"].get<double>(),
                estimate["value"].get<double>(), 1e-9 * std::abs(estimate["value"].get<double>()))
        << name;
  }
  // Without an [identification] table: exit 2, one line.
  r = RunCliArgs({"identify", "--validate"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("[identification]"), std::string::npos) << r.err;
  // Limits no excitation fits (holding the arm tilted needs more torque): exit 2, one line,
  // nothing written.
  testing::WriteText(dir / "tight.toml",
                     "[identification]\nlimits = { q1 = [0.9, 1.1], u1 = 10.0 }\n");
  r = RunCliArgs({"--scenario", "tight.toml", "identify", "--validate", "--out", "w"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("limits: holding the arm"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "w"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armctl
