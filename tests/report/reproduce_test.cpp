// End-to-end test of `armctl reproduce --quick`.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armctl/io/json.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;

class ReproduceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("reproduce"));
    result_ = new testing::CliResult(testing::RunCli("reproduce --quick --out report", *dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete result_;
  }
  static fs::path* dir_;
  static testing::CliResult* result_;
};
fs::path* ReproduceTest::dir_ = nullptr;
testing::CliResult* ReproduceTest::result_ = nullptr;

TEST_F(ReproduceTest, WritesEveryPanelAsPngAndSvg) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const fs::path figures = *dir_ / "report" / "figures";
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

TEST_F(ReproduceTest, HtmlIsSelfContained) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string html = testing::ReadText(*dir_ / "report" / "report.html");
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\"figures"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(testing::ReadText(*dir_ / "report" / "report.md")
                .find("Where armctl departs from the thesis"),
            std::string::npos);
}

// The TS-fuzzy designs table: one well-formed row per ts-pdc controller of the scenario (the
// gains of an unbounded design are the solver's, so they are printed, never assumed).
TEST_F(ReproduceTest, ListsEveryTsDesignWithItsGainNorm) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const std::string md = testing::ReadText(*dir_ / "report" / "report.md");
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

// THESIS_NOTES.md: every printed gain reproduced (2 printed decimals, some truncated).
TEST_F(ReproduceTest, SummaryHasTheThesisGains) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const nlohmann::json j =
      nlohmann::json::parse(testing::ReadText(*dir_ / "report" / "summary.json"));
  for (const auto& [label, entry] : j["thesis_gain_comparison"].items()) {
    EXPECT_LT(entry["largest_entry_difference"].get<double>(), 0.011) << label;
  }
  EXPECT_EQ(j["thesis_gain_comparison"].size(), 5u);
  EXPECT_NEAR(io::MatrixFromJson(j["controllers"]["lqr1"]["K"])(0, 0), 31663.09, 0.011);
  EXPECT_NEAR(io::MatrixFromJson(j["observers"]["obs"]["L"])(2, 0), 253.99, 0.011);
  EXPECT_TRUE(j["missing"].empty()) << j["missing"].dump();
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
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::chdir(dir.c_str());
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execl(ARMCTL_CLI_PATH, "armctl", "reproduce", "--out", "killed", static_cast<char*>(nullptr));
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
