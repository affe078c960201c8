// End-to-end tests of `armctl sweep` on the thesis scenario's [sweep], with the coarse grid.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

TEST(CliSweepTest, QuickSweepRanksEveryPairIndependentlyOfThreads) {
  const auto dir = testing::MakeTempDir("sweep");
  const auto one = RunCli("sweep --quick --json --threads 1 --out one", dir);
  const auto two = RunCli("sweep --quick --json --threads 2 --out two", dir);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const nlohmann::json j = nlohmann::json::parse(one.out);
  EXPECT_EQ(j["controller_decays"].size(), 11u);
  EXPECT_EQ(j["observer_decays"].size(), 11u);
  EXPECT_EQ(j["runs"], 11 + 11 * 11);
  EXPECT_EQ(j["certified_designs"], 22);
  ASSERT_TRUE(j["best_pair"].is_object());
  ASSERT_TRUE(j["best_without_observer"].is_object());
  const std::string csv = testing::ReadText(dir / "one" / "sweep.csv");
  EXPECT_EQ(csv.rfind("alpha_cl,alpha_obs,status,settling_time,iae_norm,peak_torque\n", 0), 0u);
  EXPECT_EQ(testing::CountLines(csv), 1 + 132);
  EXPECT_EQ(csv, testing::ReadText(dir / "two" / "sweep.csv"));  // identical for 1 and 2 threads
  std::filesystem::remove_all(dir);
}

TEST(CliSweepTest, NoSweepTableIsBadInput) {
  const auto dir = testing::MakeTempDir("sweep-none");
  testing::WriteText(dir / "s.toml", "name = \"plain\"\n");
  const auto r = RunCli("sweep --scenario s.toml", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no [sweep] table"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace armctl
