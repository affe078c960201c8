// The shipped robot scenarios (scenarios/planar3.toml, scenarios/panda.toml) through the built
// binary: design --json gives K as n rows of 2n, simulate writes CSV columns t, q1..qn, dq1..dqn,
// u1..un whose rows are the JSON's final state, the Python module and the CLI agree, and the
// commands of the 2-link arm's studies refuse a robot with exit 2 on one line, writing nothing.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/io/json.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "support/random_chain.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

namespace fs = std::filesystem;

std::string Shipped(const char* name) { return testing::SourceDir() + "/scenarios/" + name; }

TEST(CliRobotScenarioTest, DesignJsonGivesKAsNRowsOf2N) {
  for (const auto& [file, n] : {std::pair{"planar3.toml", 3}, std::pair{"panda.toml", 7}}) {
    SCOPED_TRACE(file);
    const auto r = testing::RunCliArgs({"--scenario", Shipped(file), "design", "--json"},
                                       ::testing::TempDir());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* name : {"lqr", "place"}) {
      const Eigen::MatrixXd K = io::MatrixFromJson(j["controllers"][name]["K"]);
      EXPECT_EQ(K.rows(), n);
      EXPECT_EQ(K.cols(), 2 * n);
      EXPECT_TRUE(j["controllers"][name]["stable"].get<bool>());
    }
    EXPECT_EQ(io::MatrixFromJson(j["observers"]["luenberger"]["L"]).rows(), 2 * n);
  }
}

TEST(CliRobotScenarioTest, SimulateWritesTheNJointColumns) {
  const fs::path out = fs::path(::testing::TempDir()) / "robot_csv";
  fs::remove_all(out);
  const auto r = testing::RunCliArgs(
      {"--scenario", Shipped("panda.toml"), "simulate", "--json", "--out", out.string()},
      ::testing::TempDir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["simulations"].size(), 6u);
  for (const auto& [name, run] : j["simulations"].items()) {
    SCOPED_TRACE(name);
    EXPECT_EQ(run["status"], "ok");
    EXPECT_EQ(run["limits"]["torque_limit"].size(), 7u);
    // The metrics of every state and joint.
    EXPECT_EQ(run["metrics"]["settling_time"].size(), 14u);
    EXPECT_EQ(run["metrics"]["overshoot_percent"].size(), 7u);
    EXPECT_EQ(run["metrics"]["peak_torque"].size(), 7u);
    const std::string csv = testing::ReadText(run["csv"].get<std::string>());
    std::istringstream lines(csv);
    std::string header, row, last;
    std::getline(lines, header);
    const bool observed = !run["observer"].is_null();
    EXPECT_EQ(std::count(header.begin(), header.end(), ','), observed ? 35 : 21) << header;
    EXPECT_EQ(header.substr(0, 23), "t,q1,q2,q3,q4,q5,q6,q7,");
    while (std::getline(lines, row)) last = row;
    // The last row's state is the JSON's final state.
    std::vector<double> values;
    std::istringstream cells(last);
    for (std::string cell; std::getline(cells, cell, ',');) values.push_back(std::stod(cell));
    const std::vector<double> final_state = run["final_state"].get<std::vector<double>>();
    ASSERT_EQ(final_state.size(), 14u);
    for (int i = 0; i < 14; ++i)
      EXPECT_EQ(values[static_cast<size_t>(i) + 1], final_state[static_cast<size_t>(i)]);
  }
}

// The thesis arm's file without the elbow's effort: simulate clips the shoulder at its 80 N m
// and leaves the elbow free (its peak well past the 15 N m the file gave it), and the JSON's
// limits say so with null for the free joint.
TEST(CliRobotScenarioTest, AJointWithoutAnEffortRunsFreeBesideAClippedOne) {
  const fs::path dir = fs::path(::testing::TempDir()) / "free_elbow";
  fs::create_directories(dir);
  std::string urdf = testing::ReadText(Shipped("arms/thesis_arm.urdf"));
  const std::string elbow = "<limit effort=\"15\" velocity=\"10\"/>";
  ASSERT_NE(urdf.find(elbow), std::string::npos);
  urdf.replace(urdf.find(elbow), elbow.size(), "");
  std::ofstream(dir / "arm.urdf") << urdf;
  std::ofstream(dir / "s.toml")
      << "[robot]\nurdf = \"arm.urdf\"\n[[controller]]\nname = \"k\"\ntype = \"lqr\"\n"
         "Q = [1e6, 1e6, 1, 1]\nR = [1e-4, 1e-4]\n[[simulation]]\nname = \"r\"\n"
         "controller = \"k\"\nx0 = [0.8, -0.8, 0, 0]\nt_end = 1.0\noutput_dt = 0.001\n";
  const auto r = testing::RunCliArgs(
      {"--scenario", (dir / "s.toml").string(), "simulate", "--json"}, dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json run = nlohmann::json::parse(r.out)["simulations"]["r"];
  EXPECT_EQ(run["limits"]["torque_limit"], nlohmann::json::parse("[80.0, null]"));
  const std::vector<double> peak = run["metrics"]["peak_torque"].get<std::vector<double>>();
  ASSERT_EQ(peak.size(), 2u);
  EXPECT_NEAR(peak[0], 80.0, 1e-9);  // at the limit
  EXPECT_GT(peak[1], 2.0 * 15.0);
}

TEST(CliRobotScenarioTest, RoaSamplesARobotsRegions) {
  const fs::path out = fs::path(::testing::TempDir()) / "robot_roa";
  fs::remove_all(out);
  const auto r = testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "roa", "--json",
                                      "--samples", "30", "--out", out.string()},
                                     ::testing::TempDir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["roa"];
  ASSERT_EQ(j.size(), 3u);  // lqr and place, then the pair its runs make
  ASSERT_TRUE(j.contains("lqr+luenberger"));
  EXPECT_EQ(j["lqr+luenberger"]["controller"], "lqr");
  EXPECT_EQ(j["lqr+luenberger"]["observer"], "luenberger");
  EXPECT_EQ(j["lqr+luenberger"]["sampled"]["box"], j["lqr"]["sampled"]["box"]);
  for (const auto& [name, e] : j.items()) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(e["certified"].is_null());
    EXPECT_NE(e["reason"].get<std::string>().find("2-link"), std::string::npos);
    EXPECT_EQ(e["sampled"]["samples"], 30);
    EXPECT_EQ(e["sampled"]["box"].size(), 6u);
    EXPECT_LE(e["sampled"]["converged"].get<int>(), 30);
  }
  const std::string csv = testing::ReadText((out / "samples.csv").string());
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "entry,q1,q2,q3,dq1,dq2,dq3,outcome,time_to_converge");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 91);
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--plant", "mujoco"},
                                              {"--only", "lqr+place"},
                                              {"--samples", "0"},
                                              {"--grid", "5"}}) {
    std::vector<std::string> args = {"--scenario", Shipped("planar3.toml"), "roa"};
    args.insert(args.end(), bad.begin(), bad.end());
    const auto refused = testing::RunCliArgs(args, ::testing::TempDir());
    EXPECT_EQ(refused.exit_code, 2) << bad[0] << ": " << refused.err;
  }
}

TEST(CliRobotScenarioTest, RobustnessSamplesTheArmsOfTheRobotsUncertainty) {
  const fs::path out = fs::path(::testing::TempDir()) / "robot_robustness";
  fs::remove_all(out);
  const auto r = testing::RunCliArgs(
      {"--scenario", Shipped("planar3.toml"), "robustness", "--samples", "4", "--search-runs", "0",
       "--only", "lqr_nonlinear", "--only", "lqr_mujoco", "--json", "--out", out.string()},
      ::testing::TempDir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["robustness"];
  ASSERT_EQ(j.size(), 2u);
  // One digital controller's arms in MuJoCo and the chain's continuous loop: each finishes.
  for (const char* name : {"lqr_nonlinear", "lqr_mujoco"}) {
    EXPECT_EQ(j[name]["samples"], 4) << name;
    EXPECT_EQ(j[name]["certified_robust"], nullptr) << name;
    EXPECT_NE(j[name]["certificate_reason"].get<std::string>().find("2-link"), std::string::npos);
  }
  const std::string csv = testing::ReadText((out / "samples.csv").string());
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "simulation,sample,link1.mass,link2.mass,link2.com,link3.mass,link3.com,"
            "joint2.damping,payload,status,success,settling_time,iae,peak_torque,"
            "final_error_norm");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  const auto refused =
      testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "robustness", "--samples", "0"},
                          ::testing::TempDir());
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
}

TEST(CliRobotScenarioTest, SamplingGivesEachLoopsPeriod) {
  const auto r = testing::RunCliArgs(
      {"--scenario", Shipped("planar3.toml"), "sampling", "--only", "lqr", "--json"},
      ::testing::TempDir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["sampling"];
  ASSERT_TRUE(j.contains("lqr") && j.contains("lqr+luenberger")) << r.out;
  EXPECT_GT(j["lqr"]["max_stable_sample_time"].get<double>(), 0.0);
  // The pair's degradation is measured on its run, the observer on the held angles.
  EXPECT_EQ(j["lqr+luenberger"]["simulation"], "lqr_observer_nonlinear");
  EXPECT_GT(j["lqr+luenberger"]["continuous_settling_time"].get<double>(), 0.0);
  // A computation delay of 5 ms changes the period the loop tolerates (the analysis is checked
  // against the delayed loop's spectral radius in robot_sampling_test), and the degradation is
  // measured on the chain with it.
  const auto delayed = testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "sampling",
                                            "--only", "lqr", "--delay", "5e-3", "--json"},
                                           ::testing::TempDir());
  ASSERT_EQ(delayed.exit_code, 0) << delayed.err;
  const nlohmann::json k = nlohmann::json::parse(delayed.out)["sampling"];
  EXPECT_NE(k["lqr"]["max_stable_sample_time"].get<double>(),
            j["lqr"]["max_stable_sample_time"].get<double>());
  ASSERT_TRUE(k["lqr"]["degraded_10pct_sample_time"].is_number()) << k.dump();
  EXPECT_LE(k["lqr"]["degraded_10pct_sample_time"].get<double>(),
            k["lqr"]["max_stable_sample_time"].get<double>());
}

TEST(CliRobotScenarioTest, ExportWritesNStateUnits) {
  const fs::path cwd = fs::path(::testing::TempDir()) / "robot_export";
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  const auto r = testing::RunCliArgs(
      {"--scenario", Shipped("planar3.toml"), "export", "--out", "c", "--json"}, cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json units = nlohmann::json::parse(r.out)["export"]["units"];
  ASSERT_EQ(units.size(), 3u);
  EXPECT_EQ(units["lqr"]["readings"], 6);
  EXPECT_EQ(units["lqr_luenberger"]["readings"], 3);
  EXPECT_EQ(units["lqr"]["torque_limit"], nlohmann::json::parse("[120, 40, 10]"));
  const std::string header = testing::ReadText((cwd / "c" / "lqr.h").string());
  EXPECT_NE(header.find("#define lqr_NX 6"), std::string::npos);
  EXPECT_NE(header.find("#define lqr_NU 3"), std::string::npos);
  EXPECT_NE(header.find("joint3 (revolute, effort 10)"), std::string::npos);
  // "none" frees a joint: null in the JSON, HUGE_VAL in the header; another word is refused.
  const auto freed =
      testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "export", "--out", "f", "--only",
                           "lqr", "--torque-limit", "120", "none", "10", "--json"},
                          cwd);
  ASSERT_EQ(freed.exit_code, 0) << freed.err;
  EXPECT_EQ(nlohmann::json::parse(freed.out)["export"]["units"]["lqr"]["torque_limit"],
            nlohmann::json::parse("[120.0, null, 10.0]"));
  EXPECT_NE(testing::ReadText((cwd / "f" / "lqr.h").string())
                .find("#define lqr_TORQUE_LIMIT {120.0, HUGE_VAL, 10.0}"),
            std::string::npos);
  const auto word = testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "export", "--out",
                                         "g", "--torque-limit", "120", "inf", "10"},
                                        cwd);
  EXPECT_EQ(word.exit_code, 2) << word.err;
  EXPECT_NE(word.err.find("--torque-limit: joint 2 must be a number or \"none\" (got 'inf')"),
            std::string::npos)
      << word.err;
  EXPECT_FALSE(fs::exists(cwd / "g"));
  // A limit per joint of the arm, else refused on one line, nothing written.
  const auto refused = testing::RunCliArgs(
      {"--scenario", Shipped("planar3.toml"), "export", "--out", "d", "--torque-limit", "10", "10"},
      cwd);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("--torque-limit: 2 entries for an arm of 3 joints"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(cwd / "d"));
  // A limit below the torque that holds the operating point (the Panda's joint 2 needs 1.77 N m
  // where placement holds it): exit 3 naming the joint, nothing written.
  const auto weak =
      testing::RunCliArgs({"--scenario", Shipped("panda.toml"), "export", "--out", "e", "--only",
                           "place", "--torque-limit", "1", "1", "1", "1", "1", "1", "1"},
                          cwd);
  EXPECT_EQ(weak.exit_code, 3) << weak.err;
  EXPECT_NE(weak.err.find("joint 2's torque limit 1 N m is below"), std::string::npos) << weak.err;
  EXPECT_FALSE(fs::exists(cwd / "e"));
}

// An excitation for planar3's three joints: within the file's limits (its motors; -1 .. 1 rad
// for its joints without travel), limits named per joint, a joint it has not refused.
TEST(CliRobotScenarioTest, ExciteDesignsForEveryJointOfTheRobot) {
  const fs::path cwd = fs::path(::testing::TempDir()) / "robot_excite";
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  const std::vector<std::string> quick = {
      "--scenario", Shipped("planar3.toml"), "excite", "--harmonics", "3", "--duration",
      "4",          "--sample-time",         "0.01",   "--starts",    "1", "--evaluations",
      "100"};
  auto args = quick;
  for (const char* a : {"--out", "ref.csv", "--json", "--limits", "u3=2", "q2=-0.5:0.8"}) {
    args.emplace_back(a);
  }
  const auto r = testing::RunCliArgs(args, cwd.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out)["excitation"];
  ASSERT_EQ(j["start"].size(), 3u);
  ASSERT_EQ(j["q_range"].size(), 3u);
  EXPECT_EQ(j["limits"]["u_max"][2], 2.0);
  EXPECT_EQ(j["limits"]["q_min"][1], -0.5);
  EXPECT_EQ(j["limits"]["q_max"][0], 1.0);
  EXPECT_LE(j["u_peak"][2].get<double>(), 2.0);
  EXPECT_GE(j["q_range"][1][0].get<double>(), -0.5 - 1e-12);
  EXPECT_LE(j["q_range"][1][1].get<double>(), 0.8 + 1e-12);
  EXPECT_EQ(j["fourier"]["a"].size(), 3u);
  const std::string csv = testing::ReadText(cwd / "ref.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,q1,q2,q3,dq1,dq2,dq3,ddq1,ddq2,ddq3,u1,u2,u3");
  EXPECT_EQ(testing::CountLines(csv), 1 + 401);
  args = quick;
  for (const char* a : {"--out", "twice.csv", "--limits", "q1=1", "q1=0.5"}) args.emplace_back(a);
  const auto twice = testing::RunCliArgs(args, cwd.string());
  EXPECT_EQ(twice.exit_code, 2) << twice.err;
  EXPECT_NE(twice.err.find("--limits q1=0.5: q1 is given twice"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(cwd / "twice.csv"));
  args = quick;
  for (const char* a : {"--out", "bad.csv", "--limits", "q4=1"}) args.emplace_back(a);
  const auto refused = testing::RunCliArgs(args, cwd.string());
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("--limits q4=1: unknown limit (expected q1..q3"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(cwd / "bad.csv"));
}

// identify --validate on a robot: the [identification] test on planar3's chain, its base
// parameters against the file's, the files it writes; the 2-link arm's true-arm table refused.
TEST(CliRobotScenarioTest, ValidateRunsTheIdentificationTestOnTheArmsFile) {
  const fs::path cwd = fs::path(::testing::TempDir()) / "robot_validate";
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  const std::string robot =
      fmt::format("[robot]\nurdf = \"{}/scenarios/arms/planar3.urdf\"\n", testing::SourceDir());
  const std::string test =
      "[identification]\nplant = \"nonlinear\"\nduration = 4.0\nharmonics = 3\nstarts = 1\n"
      "evaluations = 100\n";
  {
    std::ofstream(cwd / "robot.toml") << robot << test;
    std::ofstream(cwd / "other.toml") << robot << test << "[identification.arm]\nm1 = 2\n";
  }
  const auto r = testing::RunCliArgs(
      {"--scenario", "robot.toml", "identify", "--validate", "--json", "--out", "out"},
      cwd.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const nlohmann::json& v = j["validation"];
  ASSERT_EQ(v["parameters"].size(), 12u);
  ASSERT_EQ(v["tracking_error"].size(), 3u);
  EXPECT_EQ(v["samples"], 4000);
  EXPECT_TRUE(v["within_3_std"].get<bool>()) << v.dump();
  EXPECT_EQ(v["closed_loops"], nullptr);
  for (const auto& p : v["parameters"]) {
    EXPECT_LE(std::abs(p["error_in_std"].get<double>()), 3.0) << p.dump();
  }
  const std::string motion = testing::ReadText(cwd / "out" / "motion.csv");
  EXPECT_EQ(motion.substr(0, motion.find('\n')), "t,q1,q2,q3,u1,u2,u3");
  EXPECT_EQ(testing::CountLines(motion), 1 + 4000);
  EXPECT_TRUE(fs::exists(cwd / "out" / "base_parameters.csv"));
  EXPECT_TRUE(fs::exists(cwd / "out" / "excitation.csv"));
  // The motion it wrote is a file identify --data reads, to the same estimate.
  const auto again = testing::RunCliArgs(
      {"--scenario", "robot.toml", "identify", "--data", "out/motion.csv", "--json"}, cwd.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const nlohmann::json parsed = nlohmann::json::parse(again.out);
  const nlohmann::json& fitted = parsed["identification"];
  ASSERT_EQ(fitted["base_parameters"].size(), 12u);
  for (const auto& [name, p] : j["identification"]["base_parameters"].items()) {
    const double a = p["value"].get<double>(), b = fitted["base_parameters"][name]["value"];
    EXPECT_NEAR(a, b, 1e-9 * (1.0 + std::abs(a))) << name;
  }
  const auto refused =
      testing::RunCliArgs({"--scenario", "other.toml", "identify", "--validate"}, cwd.string());
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("identification.arm"), std::string::npos) << refused.err;
}

// A motion of planar3 (three sines per joint, 15 s at 1 kHz), its torques from the chain's
// inverse dynamics plus N(0, 0.05 N m): identify gives the base parameters of the arm's file.
TEST(CliRobotScenarioTest, IdentifyGivesTheRobotsBaseParameters) {
  const fs::path cwd = fs::path(::testing::TempDir()) / "robot_identify";
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  const model::SerialChain chain = model::LoadUrdf(testing::ArmFile("planar3.urdf"));
  model::ChainDynamics dynamics(chain);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::string csv = "t,q1,q2,q3,u1,u2,u3\n";
  Eigen::VectorXd q(3), qd(3), qdd(3), tau;
  for (int k = 0; k <= 15000; ++k) {
    const double t = 1e-3 * k;
    for (int j = 0; j < 3; ++j) {
      q(j) = qd(j) = qdd(j) = 0.0;
      for (int h = 1; h <= 3; ++h) {
        const double w = 0.8 * h + 0.3 * j, a = 0.4 / h, phase = 1.7 * j + h;
        q(j) += a * std::sin(w * t + phase);
        qd(j) += a * w * std::cos(w * t + phase);
        qdd(j) -= a * w * w * std::sin(w * t + phase);
      }
    }
    dynamics.InverseDynamics(q, qd, qdd, tau);
    csv += fmt::format("{},{},{},{},{},{},{}\n", t, q(0), q(1), q(2), tau(0) + noise(rng),
                       tau(1) + noise(rng), tau(2) + noise(rng));
  }
  testing::WriteText(cwd / "motion.csv", csv);
  const auto r = testing::RunCliArgs({"--scenario", Shipped("planar3.toml"), "identify", "--data",
                                      "motion.csv", "--json", "--out", "id"},
                                     cwd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json id = nlohmann::json::parse(r.out)["identification"];
  const ident::ChainBaseParameters base = ident::FindBaseParameters(dynamics);
  const Eigen::VectorXd truth = base.Of(model::ChainDynamicParameters(chain));
  ASSERT_EQ(id["base_parameters"].size(), static_cast<size_t>(base.rank));
  for (int i = 0; i < base.rank; ++i) {
    const std::string& name = base.names[static_cast<size_t>(i)];
    const nlohmann::json& p = id["base_parameters"][name];
    EXPECT_LT(std::abs(p["value"].get<double>() - truth(i)),
              4.0 * p["std"].get<double>() + 1e-6 * std::abs(truth(i)))
        << name;
  }
  EXPECT_EQ(id["residual_rms_per_joint"].size(), 3u);
  const std::string table = testing::ReadText((cwd / "id" / "base_parameters.csv").string());
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), base.rank + 1);
  // A file of the 2-link arm's columns is refused naming the missing one.
  const auto refused = testing::RunCliArgs(
      {"--scenario", Shipped("panda.toml"), "identify", "--data", "motion.csv"}, cwd);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("missing column 'q4'"), std::string::npos) << refused.err;
}

TEST(CliRobotScenarioTest, TwoLinkStudiesRefuseARobotWritingNothing) {
  const fs::path cwd = fs::path(::testing::TempDir()) / "robot_refusals";
  fs::remove_all(cwd);
  fs::create_directories(cwd);
  for (const std::vector<std::string>& command :
       {std::vector<std::string>{"validate"}, {"equilibria"}, {"linearize"}, {"mjcf"}}) {
    std::vector<std::string> args = {"--scenario", Shipped("planar3.toml")};
    args.insert(args.end(), command.begin(), command.end());
    const auto r = testing::RunCliArgs(args, cwd);
    EXPECT_EQ(r.exit_code, 2) << command[0] << ": " << r.err;
    EXPECT_NE(r.err.find("[robot]"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_TRUE(fs::is_empty(cwd));
}

}  // namespace
}  // namespace armctl
