// What armctl may write and delete: only folders it wrote, or empty ones. Hostile paths, a
// missing or failing gnuplot, concurrent runs and signals, each tried the way a user would.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;
using testing::RunCliArgs;

// A folder with something precious in it.
fs::path WithSentinel(const fs::path& dir) {
  fs::create_directories(dir);
  testing::WriteText(dir / "sentinel.txt", "precious");
  return dir;
}

bool HasSentinel(const fs::path& dir) {
  return testing::ReadText(dir / "sentinel.txt") == "precious";
}

// Entries of `dir` whose name marks a staging folder.
std::vector<std::string> StagingLeftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) {
      out.push_back(e.path().filename().string());
    }
  }
  return out;
}

// A two-run scenario: what these tests try is where a report goes and how it gets there, which
// does not need the thesis's 31 runs (each reproduce --quick of those takes minutes under the
// sanitizers).
constexpr const char* kSmallScenario = R"(name = "small-arm"
[[controller]]
name = "k"
type = "lqr"
Q = [1e4, 1e4, 1e2, 1e2]
R = [1, 1]

[[simulation]]
name = "fig2_5a"
plant = "linear"
controller = "k"
x0 = [0.3, 0.2, 0, 0]
t_end = 1.0

[[simulation]]
name = "fig3_2a"
plant = "nonlinear"
controller = "k"
x0 = [0.3, 0.2, 0, 0]
t_end = 1.0
)";

class OutputSafetyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("safety");
    testing::WriteText(dir_ / "small.toml", kSmallScenario);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(OutputSafetyTest, ForeignFolderIsNeverDeletedWithOrWithoutForce) {
  WithSentinel(dir_ / "mine");
  for (const bool force : {false, true}) {
    std::vector<std::string> args = {"reproduce", "--quick", "--no-figures", "--out", "mine"};
    if (force) args.push_back("--force");
    const auto r = RunCliArgs(args, dir_);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("mine: exists and was not written by armctl"), std::string::npos) << r.err;
    EXPECT_TRUE(HasSentinel(dir_ / "mine"));
  }
  EXPECT_TRUE(StagingLeftovers(dir_).empty());
}

TEST_F(OutputSafetyTest, FilesSymlinksRootWorkingAndHomeFoldersAreRefused) {
  testing::WriteText(dir_ / "plain.txt", "a file");
  WithSentinel(dir_ / "real");
  fs::create_directory_symlink(dir_ / "real", dir_ / "link");
  const fs::path home = WithSentinel(dir_ / "home");
  const fs::path work = WithSentinel(testing::MakeTempDir("safety-work"));
  const std::vector<std::pair<std::string, std::string>> cases = {
      {(dir_ / "plain.txt").string(), "exists and is not a folder"},
      {(dir_ / "link").string(), "is a symbolic link"},
      {"/", "is the root folder"},
      {".", "is the working folder or one of its ancestors"},
      {"..", "is the working folder or one of its ancestors"},
      {home.string(), "is the home folder or one of its ancestors"},
      {dir_.string(), "is the home folder or one of its ancestors"},
  };
  for (const auto& [out, why] : cases) {
    for (const char* command : {"reproduce", "simulate", "sweep"}) {
      std::vector<std::string> args = {command, "--out", out};
      if (std::string(command) == "reproduce") args.insert(args.begin() + 1, "--no-figures");
      if (std::string(command) == "sweep") args.insert(args.begin() + 1, "--quick");
      const auto r = RunCliArgs(args, work, {"HOME=" + home.string()});
      EXPECT_EQ(r.exit_code, 2) << command << " " << out << ": " << r.err;
      EXPECT_NE(r.err.find(why), std::string::npos) << command << " " << out << ": " << r.err;
      EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
    }
  }
  EXPECT_EQ(testing::ReadText(dir_ / "plain.txt"), "a file");
  EXPECT_TRUE(HasSentinel(dir_ / "real"));
  EXPECT_TRUE(HasSentinel(home));
  EXPECT_TRUE(HasSentinel(work));
  fs::remove_all(work);
}

TEST_F(OutputSafetyTest, AnUnwritablePlaceIsBadInputNamingThePath) {
  for (const std::string out : {"/proc/armctl-out", "/sys/armctl-out"}) {
    const auto r = RunCliArgs({"simulate", "--only", "fig2_5a", "--out", out}, dir_);
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(fs::path(out).parent_path().string()), std::string::npos) << r.err;
  }
}

// A quote in --out reached a shell command line once: now no shell is involved at all.
TEST_F(OutputSafetyTest, QuotesInTheOutputPathRunNothing) {
  const std::string out = "q'; touch INJECTED; '";
  const auto r = RunCliArgs({"reproduce", "--scenario", "small.toml", "--out", out}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "INJECTED"));
  EXPECT_TRUE(fs::exists(dir_ / out / "figures" / "fig3_2a.png"));
  EXPECT_TRUE(fs::exists(dir_ / out / "report.html"));
}

TEST_F(OutputSafetyTest, AnArmctlFolderIsReplacedWhole) {
  ASSERT_EQ(RunCliArgs({"simulate", "--only", "fig2_5a", "--out", "runs"}, dir_).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir_ / "runs" / "fig2_5a.csv"));
  const auto r = RunCliArgs({"simulate", "--only", "fig3_2a", "--out", "runs"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "runs" / "fig3_2a.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "runs" / "fig2_5a.csv"));  // the old folder went, whole
  EXPECT_TRUE(StagingLeftovers(dir_).empty());
}

TEST_F(OutputSafetyTest, ConcurrentRunsLeaveOneCompleteReport) {
  std::vector<std::thread> runs;
  std::vector<int> codes(2, -1);
  for (int k = 0; k < 2; ++k) {
    runs.emplace_back([&, k] {
      codes[static_cast<size_t>(k)] =
          RunCliArgs({"reproduce", "--scenario", "small.toml", "--no-figures", "--threads", "1",
                      "--out", "same"},
                     dir_)
              .exit_code;
    });
  }
  for (auto& t : runs) t.join();
  EXPECT_EQ(codes[0], 0);
  EXPECT_EQ(codes[1], 0);
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadText(dir_ / "same" / "summary.json"));
  EXPECT_EQ(summary["simulations"].size(), 2u);
  EXPECT_TRUE(fs::exists(dir_ / "same" / ".armctl-output"));
  EXPECT_TRUE(StagingLeftovers(dir_).empty());
}

// Starts `armctl reproduce --out OUT` in `dir` with the `ignored` signals ignored (as a shell
// leaves INT and QUIT for a background job, or nohup HUP) and returns once its staging folder
// exists. `cli` is read before the fork: the child only execs.
pid_t StartReproduce(const std::string& cli, const fs::path& dir, const char* out,
                     std::initializer_list<int> ignored) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    for (const int sig : ignored) ::signal(sig, SIG_IGN);
    ::chdir(dir.c_str());
    ::freopen("/dev/null", "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execl(cli.c_str(), "armctl", "reproduce", "--out", out, static_cast<char*>(nullptr));
    ::_exit(127);
  }
  for (int i = 0; pid > 0 && i < 200 && StagingLeftovers(dir).empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pid;
}

// Every signal that ends a process by default (INT, TERM, HUP, QUIT, USR1, USR2): the run
// removes its staging folder, also where the shell ignores INT and QUIT (a background job's).
// SIGKILL cannot be caught: the next run removes the stale folder of the dead process.
TEST_F(OutputSafetyTest, SignalsLeaveNoTemporaryFolders) {
  const std::string cli = testing::CliPath();  // before the fork: the child only execs
  for (const int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGKILL}) {
    // INT and QUIT ignored, as for `armctl ... &` from a script.
    const pid_t pid = StartReproduce(cli, dir_, "killed", {SIGINT, SIGQUIT});
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_FALSE(fs::exists(dir_ / "killed")) << sig;
    if (sig == SIGKILL) {
      EXPECT_EQ(StagingLeftovers(dir_).size(), 1u);
      const auto r = RunCliArgs({"simulate", "--only", "fig2_5a", "--out", "killed"}, dir_);
      EXPECT_EQ(r.exit_code, 0) << r.err;
    } else {
      EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    }
    EXPECT_TRUE(StagingLeftovers(dir_).empty()) << sig;
    fs::remove_all(dir_ / "killed");
  }
}

// nohup's meaning holds: a hangup the parent ignores does not end the run.
TEST_F(OutputSafetyTest, AnIgnoredHangupIsIgnored) {
  const std::string cli = testing::CliPath();
  const pid_t pid = StartReproduce(cli, dir_, "kept", {SIGHUP});  // as nohup does
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGHUP);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended on an ignored SIGHUP";
  ::kill(pid, SIGTERM);
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_TRUE(StagingLeftovers(dir_).empty());
}

TEST_F(OutputSafetyTest, MissingGnuplotIsFoundBeforeAnyWork) {
  const fs::path bin = dir_ / "bin";  // a PATH without gnuplot
  fs::create_directories(bin);
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = RunCliArgs({"reproduce", "--out", "rep"}, dir_, {"PATH=" + bin.string()});
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("gnuplot-nox"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--no-figures"), std::string::npos) << r.err;
  EXPECT_LT(seconds, 1.0);  // the full job takes seconds: nothing was computed
  EXPECT_FALSE(fs::exists(dir_ / "rep"));
  // Without figures the job runs and ships the scripts and data, no pictures.
  const auto n =
      RunCliArgs({"reproduce", "--scenario", "small.toml", "--no-figures", "--out", "rep"}, dir_,
                 {"PATH=" + bin.string()});
  ASSERT_EQ(n.exit_code, 0) << n.err;
  EXPECT_TRUE(fs::exists(dir_ / "rep" / "figures" / "fig3_2a.gp"));
  EXPECT_TRUE(fs::exists(dir_ / "rep" / "figures" / "fig3_2a.dat"));
  EXPECT_FALSE(fs::exists(dir_ / "rep" / "figures" / "fig3_2a.png"));
}

TEST_F(OutputSafetyTest, FailingGnuplotIsExitThreeNamingTheScript) {
  const fs::path bin = dir_ / "bin";
  fs::create_directories(bin);
  testing::WriteText(bin / "gnuplot",
                     "#!/bin/sh\necho '\"fig2_5a.gp\" line 7: invalid command' >&2\nexit 1\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const auto r = RunCliArgs({"reproduce", "--scenario", "small.toml", "--out", "rep"}, dir_,
                            {"PATH=" + bin.string() + ":/usr/bin:/bin"});
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("gnuplot failed on fig2_5a.gp (line 7): invalid command"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "rep"));
  EXPECT_TRUE(StagingLeftovers(dir_).empty());
}

TEST(CliVersionTest, NamesTheLibraries) {
  const auto r = RunCliArgs({"--version"}, fs::temp_directory_path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("armctl 0.", 0), 0u) << r.out;
  for (const char* what : {"MuJoCo 2.", "CSDP 6.", "DSDP 5.", "Eigen 3."}) {
    EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace armctl
