// armctl robustness, roa and sweep under `mpirun -np 2` (loopback only) against the same
// commands as one process, on the 2-link arm and on a [robot]: JSON and CSV outputs equal byte for
// byte apart from the wall times; a rank killed mid-run ends the job with no output folder; bad
// input reported once.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::WithoutTimings;

// tests/data/scenarios/cluster.toml: a linear and a fuzzy controller, an observer pair, an arm
// of uncertain mass and damping (23 arms).
std::string ClusterScenario() {
  return testing::ReadText(fs::path(testing::SourceDir()) / "tests/data/scenarios/cluster.toml");
}

// mpirun with two ranks on this machine, over loopback and shared memory only.
std::vector<std::string> MpiRun(const std::vector<std::string>& args) {
  std::vector<std::string> out = {"-np",        "2",     "--oversubscribe",    "--mca", "btl",
                                  "self,vader", "--mca", "oob_tcp_if_include", "lo"};
  if (::geteuid() == 0) out.push_back("--allow-run-as-root");
  out.push_back(testing::CliPath());
  out.insert(out.end(), args.begin(), args.end());
  return out;
}

CliResult Alone(const std::vector<std::string>& args, const fs::path& cwd) {
  return testing::RunCliArgs(args, cwd);
}

CliResult OverTwoRanks(const std::vector<std::string>& args, const fs::path& cwd) {
  return testing::WaitProgram(testing::StartProgram(ARMCTL_MPIEXEC, MpiRun(args), cwd));
}

class CliMpiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    alone_ = testing::MakeTempDir("mpi-alone");
    ranks_ = testing::MakeTempDir("mpi-ranks");
    for (const fs::path& d : {alone_, ranks_}) testing::WriteText(d / "s.toml", ClusterScenario());
  }
  void TearDown() override {
    fs::remove_all(alone_);
    fs::remove_all(ranks_);
  }

  // Runs `args` alone and over two ranks, each in its own folder (so that relative paths in
  // the outputs agree), and checks stdout's JSON and every file of `out` alike.
  void ExpectSameOutputs(const std::vector<std::string>& args) {
    const CliResult one = Alone(args, alone_);
    const CliResult two = OverTwoRanks(args, ranks_);
    ASSERT_EQ(one.exit_code, 0) << one.err;
    ASSERT_EQ(two.exit_code, 0) << two.err;
    EXPECT_EQ(WithoutTimings(nlohmann::json::parse(two.out)),
              WithoutTimings(nlohmann::json::parse(one.out)));
    int files = 0;
    for (const auto& entry : fs::recursive_directory_iterator(alone_ / "out")) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || ext == ".png" || ext == ".svg") continue;  // drawn
      const fs::path rel = fs::relative(entry.path(), alone_);
      EXPECT_EQ(testing::ReadText(ranks_ / rel), testing::ReadText(entry.path())) << rel;
      ++files;
    }
    EXPECT_GE(files, 2);  // the marker and the samples at least
  }

  fs::path alone_, ranks_;
};

TEST_F(CliMpiTest, RobustnessOverTwoRanksEqualsOneProcess) {
  // The certificates' split is tested in one process (cluster_test): here they would cost
  // seconds of LMI solves.
  ExpectSameOutputs({"--scenario", "s.toml", "robustness", "--search-runs", "20", "--no-certify",
                     "--samples", "41", "--json", "--out", "out"});
  // The study ran: every simulation on every arm, the CSV a row each.
  EXPECT_EQ(testing::CountLines(testing::ReadText(ranks_ / "out" / "samples.csv")), 1 + 3 * 41);
}

TEST_F(CliMpiTest, RegionsOverTwoRanksEqualOneProcess) {
  ExpectSameOutputs(
      {"--scenario", "s.toml", "roa", "--samples", "60", "--grid", "4", "--json", "--out", "out"});
  // The three controllers and the pair, each with its 76 samples.
  EXPECT_EQ(testing::CountLines(testing::ReadText(ranks_ / "out" / "samples.csv")), 1 + 4 * 76);
}

TEST_F(CliMpiTest, ARobotsStudiesOverTwoRanksEqualOneProcess) {
  // scenarios/planar3.toml with its arm beside it: every rank reads the URDF (and MuJoCo's
  // runs, the MJCF written from it) from the scenario's folder.
  const fs::path shipped = fs::path(testing::SourceDir()) / "scenarios";
  for (const fs::path& d : {alone_, ranks_}) {
    fs::create_directories(d / "arms");
    fs::copy_file(shipped / "planar3.toml", d / "robot.toml");
    fs::copy_file(shipped / "arms" / "planar3.urdf", d / "arms" / "planar3.urdf");
  }
  ExpectSameOutputs({"--scenario", "robot.toml", "robustness", "--search-runs", "10", "--samples",
                     "9", "--json", "--out", "out"});
  EXPECT_EQ(testing::CountLines(testing::ReadText(ranks_ / "out" / "samples.csv")), 1 + 8 * 9);
  fs::remove_all(alone_ / "out");
  fs::remove_all(ranks_ / "out");
  ExpectSameOutputs(
      {"--scenario", "robot.toml", "roa", "--samples", "30", "--json", "--out", "out"});
}

TEST_F(CliMpiTest, SweepOverTwoRanksEqualsOneProcess) {
  ExpectSameOutputs({"sweep", "--quick", "--json", "--out", "out"});
}

TEST_F(CliMpiTest, BadInputIsReportedOnceWithTheExitCode) {
  testing::WriteText(ranks_ / "bad.toml", "[plant]\nm1 = -1\n");
  const CliResult bad = OverTwoRanks({"--scenario", "bad.toml", "robustness"}, ranks_);
  EXPECT_EQ(bad.exit_code, 2);
  const std::string message = "bad.toml:2: plant.m1: must be > 0 (got -1)";
  const size_t first = bad.err.find(message);
  ASSERT_NE(first, std::string::npos) << bad.err;
  EXPECT_EQ(bad.err.find(message, first + 1), std::string::npos) << "reported twice:\n" << bad.err;

  // A folder that rank 0 may not write: refused before any work, no rank writes anything.
  const CliResult folder = OverTwoRanks({"--scenario", "s.toml", "roa", "--out", "s.toml"}, ranks_);
  EXPECT_EQ(folder.exit_code, 2) << folder.err;
  EXPECT_EQ(testing::ReadText(ranks_ / "s.toml"), ClusterScenario());

  // A command that does not share its work refuses to run as several copies.
  const CliResult design = OverTwoRanks({"design"}, ranks_);
  EXPECT_EQ(design.exit_code, 2);
  EXPECT_NE(design.err.find("runs as one process"), std::string::npos) << design.err;
}

// The pid of the process whose command line holds `marker` and whose environment says it is
// MPI rank `rank`, or -1.
int RankPid(const std::string& marker, int rank) {
  const std::string wanted = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string cmdline = testing::ReadText(entry.path() / "cmdline");
    if (cmdline.find(marker) == std::string::npos) continue;
    const std::string environ = testing::ReadText(entry.path() / "environ");
    std::istringstream vars(environ);
    for (std::string var; std::getline(vars, var, '\0');) {
      if (var == wanted) return std::stoi(name);
    }
  }
  return -1;
}

TEST_F(CliMpiTest, ARankKilledMidRunEndsTheJobWithoutOutput) {
  // Long enough to be killed while it runs: 4000 arms per simulation.
  const std::string out = "killed-" + std::to_string(::getpid());
  const testing::StartedProgram job = testing::StartProgram(
      ARMCTL_MPIEXEC,
      MpiRun({"--scenario", "s.toml", "robustness", "--samples", "4000", "--out", out}), ranks_);
  // Wait for rank 0 to stage its folder (the run has begun), then kill rank 1.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int victim = -1;
  bool staged = false;
  while (std::chrono::steady_clock::now() < deadline && (victim < 0 || !staged)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    victim = RankPid(out, 1);
    for (const auto& entry : fs::directory_iterator(ranks_)) {
      staged |= entry.path().filename().string().rfind("." + out + ".tmp-", 0) == 0;
    }
  }
  ASSERT_GT(victim, 0) << "rank 1 never started";
  ASSERT_TRUE(staged) << "rank 0 never staged its folder";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  const CliResult r = testing::WaitProgram(job);
  EXPECT_NE(r.exit_code, 0) << r.err;
  // No output folder, and no staging folder left behind.
  for (const auto& entry : fs::directory_iterator(ranks_)) {
    EXPECT_EQ(entry.path().filename().string().find(out), std::string::npos)
        << entry.path() << " left behind\n"
        << r.err;
  }
}

}  // namespace
}  // namespace armctl
