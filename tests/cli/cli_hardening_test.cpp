// The hostile inputs that broke the newer commands (tests/data/regressions/newer-commands/, with
// its README): each is refused with a one-line message naming the field or cause and the
// documented exit code, or handled as it should be, and nothing is left behind.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;
using testing::RunCliArgs;

fs::path Regression(const std::string& name) {
  return fs::path(testing::SourceDir()) / "tests/data/regressions/newer-commands" / name;
}

// The entries of `dir` but `keep`, as a sorted list (leftovers of a refused run).
std::vector<std::string> Entries(const fs::path& dir, const std::vector<std::string>& keep = {}) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The refusal: its exit code, one line on stderr naming `expect`, and nothing on stdout.
void ExpectRefused(const testing::CliResult& r, int exit_code, const std::string& expect,
                   const std::string& what) {
  EXPECT_EQ(r.exit_code, exit_code) << what << ": " << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << what << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
}

class HardeningTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("hardening"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// F1: a window that leaves too few rows after differentiation crashed (0 stacked equations)
// or read past the matrix (2 rows); under --out it left a staging folder.
TEST_F(HardeningTest, IdentifyWindowIsBoundedByTheData) {
  const std::string data = Regression("ident_rows1000.csv").string();
  for (const char* window : {"495", "496"}) {
    const auto r = RunCliArgs({"identify", "--data", data, "--window", window, "--out", "o"}, dir_);
    ExpectRefused(r, 2, "use a narrower window or more samples", window);
    EXPECT_NE(r.err.find(fmt::format("window of {} samples", 2 * std::stoi(window) + 1)),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(Entries(dir_).empty()) << window;
  }
  // A window of 20001 samples on 1000: refused before any work, in memory linear in it.
  ExpectRefused(RunCliArgs({"identify", "--data", data, "--window", "10000"}, dir_), 2,
                "too few for a differentiator window of 20001", "10000");
}

// F2: a million threads ended in "internal error: Resource temporarily unavailable".
TEST_F(HardeningTest, ThreadsHaveOneBoundEverywhere) {
  const std::string robustness = fs::path(testing::SourceDir()) / "scenarios/robustness.toml";
  const std::vector<std::vector<std::string>> commands = {
      {"roa", "--only", "pp1", "--samples", "3", "--grid", "0"},
      {"--scenario", robustness, "robustness", "--samples", "3"},
      {"simulate", "--only", "fig2_5a"},
      {"sweep"},
      {"reproduce", "--quick", "--out", "r"}};
  for (auto args : commands) {
    args.insert(args.end(), {"--threads", "1000000"});
    ExpectRefused(RunCliArgs(args, dir_), 2, "--threads", args[0]);
  }
  const auto ok = RunCliArgs(
      {"roa", "--only", "pp1", "--samples", "3", "--grid", "0", "--threads", "256", "--json"},
      dir_);
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(Entries(dir_).empty());
}

// A study option out of range named the library's field ("samples: ..."), not the flag the
// user typed: the message names the flag.
TEST_F(HardeningTest, StudyOptionsAreRefusedByTheirFlag) {
  const std::string robustness = fs::path(testing::SourceDir()) / "scenarios/robustness.toml";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"roa", "--samples", "-1"}, "--samples: must be in [0, "},
      {{"roa", "--grid", "1"}, "--grid: must be 0 or in [2, "},
      {{"sampling", "--delay", "-1"}, "--delay: must be in [0, "},
      {{"--scenario", robustness, "robustness", "--search-runs", "-1"}, "--search-runs: must be"},
      {{"--scenario", robustness, "robustness", "--samples", "0"}, "--samples: must be in [1, "}};
  for (const auto& [args, expect] : cases) {
    ExpectRefused(RunCliArgs(args, dir_), 2, expect, expect);
  }
  EXPECT_TRUE(Entries(dir_).empty());
}

// F3: 2^64 ran with 2^63 - 1; excite took -1, 2^64 - 1 and 2^64 as one seed.
TEST_F(HardeningTest, SeedsAreReadExactlyOrRefused) {
  for (const char* seed : {"18446744073709551616", "-1", "1e3", "+5", "0x10", ""}) {
    ExpectRefused(
        RunCliArgs({"roa", "--only", "pp1", "--samples", "5", "--grid", "0", "--seed", seed}, dir_),
        2, "--seed: must be an integer in [0, 18446744073709551615]", seed);
    ExpectRefused(RunCliArgs({"excite", "--out", "a.csv", "--seed", seed}, dir_), 2, "--seed",
                  seed);
  }
  EXPECT_TRUE(Entries(dir_).empty());
  // The largest seed is a seed of its own: its file differs from seed 0's.
  ASSERT_EQ(
      RunCliArgs({"excite", "--out", "max.csv", "--seed", "18446744073709551615"}, dir_).exit_code,
      0);
  ASSERT_EQ(RunCliArgs({"excite", "--out", "zero.csv", "--seed", "0"}, dir_).exit_code, 0);
  EXPECT_NE(testing::ReadText(dir_ / "max.csv"), testing::ReadText(dir_ / "zero.csv"));
  const auto j = RunCliArgs({"roa", "--only", "pp1", "--samples", "5", "--grid", "0", "--seed",
                             "18446744073709551615", "--json"},
                            dir_);
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(nlohmann::json::parse(j.out).dump().find("9223372036854775807"), std::string::npos);
}

// F4, F5, F9b, F9c, F9g: scenario values refused at the key's own line, in the user's terms.
TEST_F(HardeningTest, ScenarioValuesRefusedAtTheirKey) {
  struct Case {
    const char* file;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"sensor_seed_1e300.toml", ":21: simulation[1].sensor.seed: expected an integer"},
      {"sensor_seed_1e19.toml", ":21: simulation[1].sensor.seed: expected an integer"},
      {"idsensor_qres_neg.toml", "identification.sensor.q_resolution: must be 0"},
      {"idsensor_noise_neg.toml", "identification.sensor.noise_std: entry 1 must be in [0, 100]"},
      {"idsensor_vel_noise.toml", "identification.sensor.noise_std: velocities differenced"},
      {"sensor_noise_neg_lineno.toml", ":21: simulation[1].sensor.noise_std: entry 1"},
      {"sensor_qres_denormal.toml", "simulation[1].sensor.q_resolution: must be 0"},
      {"base_g_zero.toml", ":8: plant.g: g = 0"},
      {"base_mg2_neg.toml", ":7: plant.mg2: mg2 = -1"},
      {"base_mg2_tiny.toml", ":7: plant.mg2: mg2 = 1e-300 N m gives no arm"},
  };
  for (const Case& c : cases) {
    for (const char* command : {"scenario", "simulate"}) {
      const auto r = RunCliArgs({"--scenario", Regression(c.file).string(), command}, dir_);
      ExpectRefused(r, 2, c.expect, std::string(c.file) + " " + command);
      EXPECT_TRUE(r.out.empty()) << c.file;
    }
  }
  // g = 0 no longer says that J1 is below a smaller number.
  const auto g0 =
      RunCliArgs({"--scenario", Regression("base_g_zero.toml").string(), "scenario"}, dir_);
  EXPECT_EQ(g0.err.find("is below"), std::string::npos) << g0.err;
}

// The project's own hostile MPC inputs (tests/data/regressions/mpc/README.md): refused at load,
// at their key, before any run.
TEST_F(HardeningTest, MpcInputsRefusedAtTheirKey) {
  const fs::path dir = fs::path(testing::SourceDir()) / "tests/data/regressions/mpc";
  const std::vector<std::pair<const char*, const char*>> cases = {
      {"mpc_box_horizon200.toml",
       ":14: controller[1].state_box: with a soft box, horizon x joints must be at most 100"},
      {"mpc_at_1e300.toml", ":14: controller[1].at: entry 1 must be within +-1000 rad"},
  };
  for (const auto& [file, expect] : cases) {
    for (const char* command : {"scenario", "simulate"}) {
      const auto r = RunCliArgs({"--scenario", (dir / file).string(), command}, dir_);
      ExpectRefused(r, 2, expect, std::string(file) + " " + command);
      EXPECT_TRUE(r.out.empty()) << file;
    }
  }
}

TEST_F(HardeningTest, MjcfTimestepHasTheScenarioBounds) {
  for (const char* dt : {"1", "0.011", "1e-7", "0", "-1", "nan"}) {
    const auto r = RunCliArgs({"mjcf", "--timestep", dt}, dir_);
    EXPECT_EQ(r.exit_code, 2) << dt;
    EXPECT_NE(r.err.find("--timestep"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << dt;
  }
  EXPECT_EQ(RunCliArgs({"mjcf", "--timestep", "0.01"}, dir_).exit_code, 0);
  EXPECT_EQ(RunCliArgs({"mjcf", "--timestep", "1e-6"}, dir_).exit_code, 0);
}

// F6: a trailing slash made the name empty and put the staging folder inside the target.
TEST_F(HardeningTest, TrailingSlashNamesTheSameFolder) {
  for (const char* out : {"newdir/", "newdir/.", "newdir//", "./newdir/"}) {
    const auto r = RunCliArgs({"export", "--only", "pp1", "--out", out}, dir_);
    EXPECT_EQ(r.exit_code, 0) << out << ": " << r.err;
    EXPECT_EQ(Entries(dir_), std::vector<std::string>{"newdir"}) << out;
    EXPECT_EQ(Entries(dir_ / "newdir"),
              (std::vector<std::string>{".armctl-output", "pp1.c", "pp1.h"}))
        << out;
  }
  fs::create_directory(dir_ / "E");
  EXPECT_EQ(RunCliArgs({"export", "--only", "pp1", "--out", "E/"}, dir_).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "E/pp1.c"));
}

// F8: a user's files inside an armctl folder were deleted by the next run.
TEST_F(HardeningTest, UserFilesInAnArmctlFolderAreNeverReplaced) {
  ASSERT_EQ(RunCliArgs({"export", "--only", "pp1", "--out", "M"}, dir_).exit_code, 0);
  testing::WriteText(dir_ / "M/notes.txt", "x\n");
  const auto with_file = RunCliArgs({"export", "--only", "pp1", "--out", "M"}, dir_);
  ExpectRefused(with_file, 2, "M: holds notes.txt, which armctl did not write", "notes.txt");
  fs::remove(dir_ / "M/notes.txt");
  fs::create_directories(dir_ / "M/d");
  testing::WriteText(dir_ / "M/d/keep", "y\n");
  const auto with_folder = RunCliArgs({"export", "--only", "pp1", "--out", "M"}, dir_);
  ExpectRefused(with_folder, 2, "M: holds d, which armctl did not write", "d/");
  EXPECT_EQ(testing::ReadText(dir_ / "M/d/keep"), "y\n");
  EXPECT_EQ(Entries(dir_), std::vector<std::string>{"M"});  // no staging folder left
  // A file armctl wrote replaced by a link is foreign too.
  fs::remove_all(dir_ / "M/d");
  fs::remove(dir_ / "M/pp1.c");
  fs::create_symlink("/etc/hostname", dir_ / "M/pp1.c");
  ExpectRefused(RunCliArgs({"export", "--only", "pp1", "--out", "M"}, dir_), 2,
                "M: holds pp1.c, which armctl did not write", "link");
  fs::remove(dir_ / "M/pp1.c");
  // What armctl wrote alone (the marker lists it) is replaced.
  const auto again = RunCliArgs({"export", "--only", "pp1", "--out", "M"}, dir_);
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(fs::exists(dir_ / "M/pp1.c"));
  const std::string marker = testing::ReadText(dir_ / "M/.armctl-output");
  EXPECT_NE(marker.find("files:\npp1.c\npp1.h\n"), std::string::npos) << marker;
}

// F7: parents created on the way to an output folder stayed when nothing was written.
TEST_F(HardeningTest, ParentsAreRemovedWhenNothingIsWritten) {
  const auto r = RunCliArgs(
      {"identify", "--data", Regression("ident_const.csv").string(), "--out", "p1/p2/p3/out"},
      dir_);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("nothing written"), std::string::npos) << r.err;
  EXPECT_TRUE(Entries(dir_).empty());
  // A parent that existed stays, with what it held.
  fs::create_directories(dir_ / "p1");
  testing::WriteText(dir_ / "p1/mine", "z");
  RunCliArgs(
      {"identify", "--data", Regression("ident_const.csv").string(), "--out", "p1/p2/p3/out"},
      dir_);
  EXPECT_EQ(Entries(dir_ / "p1"), std::vector<std::string>{"mine"});
  // After a success they stay.
  ASSERT_EQ(RunCliArgs({"export", "--only", "pp1", "--out", "a/b/c"}, dir_).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "a/b/c/pp1.c"));
}

// F12: output folders were 0700 (mkdtemp) while their files were 0644.
TEST_F(HardeningTest, OutputFoldersHaveTheUmasksPermissions) {
  for (const mode_t mask : {mode_t{022}, mode_t{077}, mode_t{002}}) {
    const mode_t old = ::umask(mask);
    const std::string out = fmt::format("out{:o}", mask);
    const auto r = RunCliArgs({"export", "--only", "pp1", "--out", out}, dir_);
    ::umask(old);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    struct stat st {};
    ASSERT_EQ(::stat((dir_ / out).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0777 & ~mask) << fmt::format("{:o}", mask);
  }
}

// F9a: the cause of a path that cannot be written, not "exists" or "does not exist".
TEST_F(HardeningTest, ExciteNamesTheErrnosReason) {
  fs::create_symlink("l1", dir_ / "l2");
  fs::create_symlink("l2", dir_ / "l1");
  testing::WriteText(dir_ / "file", "");
  struct Case {
    std::string out, expect;
  };
  for (const Case& c : std::vector<Case>{{std::string(300, 'a') + ".csv", "File name too long"},
                                         {"l1/new.csv", "Too many levels of symbolic links"},
                                         {"file/new.csv", "Not a directory"},
                                         {"missing/new.csv", "its folder missing does not exist"},
                                         {"file", "exists; armctl writes a new file"}}) {
    ExpectRefused(RunCliArgs({"excite", "--out", c.out}, dir_), 2, c.expect, c.expect);
  }
  EXPECT_EQ(Entries(dir_), (std::vector<std::string>{"file", "l1", "l2"}));
}

// F9d, F9e: messages on one line, naming the flag the user typed.
TEST_F(HardeningTest, MessagesNameTheFlagOnOneLine) {
  const auto only = RunCliArgs({"export", "--out", "e", "--only", "lqr1\nobs"}, dir_);
  ExpectRefused(only, 2, "--only: no controller or controller+observer pair 'lqr1?obs'", "only");
  const auto T = RunCliArgs({"excite", "--out", "a.csv", "--sample-time", "0"}, dir_);
  ExpectRefused(T, 2, "--sample-time: must be > 0", "sample-time");
  EXPECT_EQ(T.err.find("sample_time"), std::string::npos) << T.err;
  ExpectRefused(RunCliArgs({"export", "--out", "e", "--sample-time", "20"}, dir_), 2,
                "--sample-time: must be in (0, 10] s", "export");
  // More rows than a written reference may have (it was 1.68 GB and 3.1 GB of memory).
  ExpectRefused(RunCliArgs({"excite", "--out", "a.csv", "--sample-time", "1e-6"}, dir_), 2,
                "--sample-time: must be > 0 with at most 1000000 samples", "rows");
  EXPECT_TRUE(Entries(dir_).empty());
}

// F9f and zero excitation: bad data is bad input; a standard deviation of 0 is no certainty.
TEST_F(HardeningTest, IdentifyOnDataThatDeterminesNothing) {
  ExpectRefused(
      RunCliArgs({"identify", "--data", Regression("ident_t_tiny_step.csv").string()}, dir_), 2,
      "the angles' derivatives overflow", "tiny step");
  // An angle of -7.6e299 rad in one row (found by fuzz.motion_csv): finite derivatives whose
  // squares overflow in the regressor; a NaN estimate before.
  ExpectRefused(RunCliArgs({"identify", "--data", Regression("ident_q_1e300.csv").string()}, dir_),
                2, "the dynamics' regressor overflows", "an angle of 1e300");
  // A torque of 1.8e300 N m (the same fuzzer): a finite regressor, an overflowing fit.
  ExpectRefused(RunCliArgs({"identify", "--data", Regression("ident_u_1e300.csv").string()}, dir_),
                2, "the least-squares fit overflows", "a torque of 1e300");
  // The torques of a real motion set to zero: the fit is exact (0 = Y * 0) and says nothing.
  std::string text = testing::ReadText(Regression("ident_rows1000.csv"));
  std::string zero = "t,q1,q2,u1,u2\n";
  for (size_t start = text.find('\n') + 1; start < text.size();) {
    const size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    size_t comma = line.find(',');
    for (int i = 0; i < 2; ++i) comma = line.find(',', comma + 1);
    zero += line.substr(0, comma) + ",0,0\n";
    start = end + 1;
  }
  testing::WriteText(dir_ / "zero.csv", zero);
  const auto r = RunCliArgs({"identify", "--data", "zero.csv"}, dir_);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.out.find("J1   = not identifiable from these data"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("+- 0 "), std::string::npos) << r.out;
}

// The files armctl writes are motion files identify reads: their other columns are ignored
// and named.
TEST_F(HardeningTest, IdentifyReadsTheFilesArmctlWrites) {
  ASSERT_EQ(RunCliArgs({"excite", "--out", "ref.csv"}, dir_).exit_code, 0);
  const auto r = RunCliArgs({"identify", "--data", "ref.csv", "--json"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json ignored = nlohmann::json::parse(r.out)["ignored_columns"]["ref.csv"];
  EXPECT_EQ(ignored, nlohmann::json({"ddq1", "ddq2"}));
  // simulate --out with an observer: its estimates' columns are not used.
  ASSERT_EQ(RunCliArgs({"simulate", "--only", "fig3_4a", "--out", "runs"}, dir_).exit_code, 0);
  const auto run = RunCliArgs({"identify", "--data", "runs/fig3_4a.csv"}, dir_);
  EXPECT_NE(run.out.find("columns not used: "), std::string::npos) << run.out << run.err;
  EXPECT_EQ(run.err.find("unknown column"), std::string::npos) << run.err;
  // A file without the required columns is still refused, naming what is missing.
  testing::WriteText(dir_ / "bad.csv", "t,q1,q2,torque1,torque2\n0,0,0,0,0\n");
  ExpectRefused(RunCliArgs({"identify", "--data", "bad.csv"}, dir_), 2,
                "missing column 'u1' (the header needs t,q1,q2,u1,u2; it has 2 other, first "
                "'torque1')",
                "bad");
}

TEST_F(HardeningTest, RobustnessWithoutSimulationsSaysSo) {
  testing::WriteText(dir_ / "none.toml",
                     "name = \"none\"\n[uncertainty]\nm2 = { rel = 0.2 }\nsamples = 4\n");
  ExpectRefused(RunCliArgs({"--scenario", "none.toml", "robustness"}, dir_), 2,
                "simulation: the scenario has none to run", "none");
}

TEST_F(HardeningTest, LinearizeLabelsTheObservabilityTest) {
  const auto r = RunCliArgs({"linearize"}, dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("PBH sigma_min/||[A B]||_F"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PBH sigma_min/||[A; C]||_F"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace armctl
