// End-to-end tests of `armctl roa`: its JSON contract on the thesis, the certified set's
// promise kept by every sampled run inside it, reproducibility by seed and thread count, and
// bad input.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armctl/io/json.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

Eigen::Vector4d Vector4FromJson(const nlohmann::json& j) {
  return Eigen::Vector4d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>(),
                         j.at(3).get<double>());
}

TEST(CliRoaTest, JsonContractAndTheCertificatesPromise) {
  const auto r = RunCli(
      "roa --json --only lqr1 --only pp1 --only lqr2 --only ts --only ts_mb --samples 300 "
      "--grid 7 --seed 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["roa"];
  for (const char* name : {"lqr1", "pp1", "lqr2", "ts", "ts_mb"}) {
    ASSERT_TRUE(all.contains(name)) << name;
    const nlohmann::json& e = all[name];
    for (const char* key : {"certified", "reason", "sampled", "certified_violations"}) {
      EXPECT_TRUE(e.contains(key)) << name << " lacks " << key;
    }
    const nlohmann::json& s = e["sampled"];
    EXPECT_EQ(s["samples"], 300 + 49) << name;
    EXPECT_EQ(s["seed"], 5) << name;
    EXPECT_EQ(s["t_end"], 3.0) << name;
    EXPECT_NEAR(s["fraction"].get<double>(), s["converged"].get<double>() / 349.0, 1e-12);
    EXPECT_EQ(e["certified_violations"], 0) << name;
  }
  // Certified: the linear designs and the exact-model PDC; the thesis TS model is refused with a
  // reason (it approximates B(x)).
  for (const char* name : {"lqr1", "pp1", "lqr2", "ts_mb"}) {
    const nlohmann::json& c = all[name]["certified"];
    ASSERT_TRUE(c.is_object()) << name << ": " << all[name]["reason"];
    for (const char* key : {"P", "level", "box", "volume", "method", "certificate"}) {
      EXPECT_TRUE(c.contains(key)) << name << " lacks " << key;
    }
    EXPECT_GT(c["certificate"]["min_eigenvalue"].get<double>(), 0.0) << name;
    // The set lies in its box: max |x_k| on it is sqrt(level (P^-1)_kk).
    const Eigen::MatrixXd P = io::MatrixFromJson(c["P"]);
    const Eigen::MatrixXd Pinv = P.inverse();
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(std::sqrt(c["level"].get<double>() * Pinv(k, k)),
                c["box"][k].get<double>() * (1.0 + 1e-9))
          << name;
    }
  }
  EXPECT_TRUE(all["ts"]["certified"].is_null());
  EXPECT_NE(all["ts"]["reason"].get<std::string>().find("exact"), std::string::npos);
  // An LQR also gets its Riccati level set when V = x' P x decreases strictly near upright:
  // lqr1's does; lqr2's weights (1e-12) make V-dot = -x'(Q + K'RK)x all but singular.
  EXPECT_TRUE(all["lqr1"]["riccati_level"].is_object());
  EXPECT_GT(all["lqr1"]["riccati_level"]["level"].get<double>(), 0.0);
  EXPECT_TRUE(all["lqr2"]["riccati_level"].is_null());
}

// A controller whose design failed has no region: exit 3 naming it and the design's reason,
// its fraction null (not 0 of 0), nothing written.
TEST(CliRoaTest, AFailedDesignIsNoAnswer) {
  const auto dir = testing::MakeTempDir("roa-failed");
  testing::WriteText(dir / "s.toml", R"([[controller]]
name = "k"
type = "lqr"
Q = [1e300, 1e300, 1e300, 1e300]
R = [1e300, 1e300]
)");
  const auto r = RunCli("--scenario s.toml roa --samples 5 --grid 2 --json --out out", dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(testing::CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("k: no design: "), std::string::npos) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["roa"]["k"]["sampled"]["fraction"].is_null()) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::filesystem::remove_all(dir);
}

TEST(CliRoaTest, SamplesAreReproducibleBySeedOnAnyThreadCount) {
  const auto dir = testing::MakeTempDir("roa-seed");
  const std::string common = "roa --only pp2 --only ts_mb --samples 200 --grid 3 ";
  const auto one = RunCli(common + "--seed 3 --threads 1 --out one", dir);
  const auto two = RunCli(common + "--seed 3 --threads 2 --out two", dir);
  const auto other = RunCli(common + "--seed 4 --threads 2 --out other", dir);
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  ASSERT_EQ(other.exit_code, 0) << other.err;
  const std::string a = testing::ReadText(dir / "one" / "samples.csv");
  EXPECT_EQ(testing::CountLines(a), 1 + 2 * (200 + 9));
  EXPECT_EQ(a, testing::ReadText(dir / "two" / "samples.csv"));
  EXPECT_NE(a, testing::ReadText(dir / "other" / "samples.csv"));
  std::filesystem::remove_all(dir);
}

// A design away from upright is not certified (the certificate is about upright), and its
// samples are taken, and judged, about its own operating point.
TEST(CliRoaTest, ADesignAwayFromUprightIsSampledAboutItsOwnPoint) {
  const auto dir = testing::MakeTempDir("roa-offset");
  testing::WriteText(dir / "s.toml",
                     "[[controller]]\nname = \"k\"\ntype = \"place\"\nat = [0.3, -0.2]\n"
                     "poles = [-8, -9, -10, -11]\n");
  const auto r = RunCli("roa --json --scenario s.toml --samples 100 --grid 3", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json e = nlohmann::json::parse(r.out)["roa"]["k"];
  EXPECT_TRUE(e["certified"].is_null());
  EXPECT_NE(e["reason"].get<std::string>().find("upright only"), std::string::npos);
  EXPECT_GT(e["sampled"]["fraction"].get<double>(), 0.9);
  std::filesystem::remove_all(dir);
}

// A pair a simulation runs is an entry of its own: sampled with its observer (started at the
// operating point), not certified, and saying so.
TEST(CliRoaTest, PairsRunWithTheirObserverAndSayOnlyTheStateFeedbackIsCertified) {
  const auto dir = testing::MakeTempDir("roa-pairs");
  const auto r =
      RunCli("roa --json --only lqr1 --only lqr1+obs --samples 40 --grid 3 --out out", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["roa"];
  ASSERT_EQ(all.size(), 2u);
  const nlohmann::json& pair = all["lqr1+obs"];
  EXPECT_EQ(pair["controller"], "lqr1");
  EXPECT_EQ(pair["observer"], "obs");
  EXPECT_TRUE(all["lqr1"]["observer"].is_null());
  EXPECT_TRUE(pair["certified"].is_null());
  EXPECT_NE(pair["reason"].get<std::string>().find("only the state-feedback loop is certified"),
            std::string::npos);
  EXPECT_EQ(pair["sampled"]["samples"], 49);
  // The same initial states, another loop: the observer's error changes where runs end, and the
  // CSV says which rows ran with it.
  const std::string csv = testing::ReadText(dir / "out" / "samples.csv");
  EXPECT_EQ(testing::CountLines(csv), 1 + 2 * 49);
  int with_observer = 0;
  for (size_t at = csv.find(",obs\n"); at != std::string::npos; at = csv.find(",obs\n", at + 1)) {
    ++with_observer;
  }
  EXPECT_EQ(with_observer, 49);
  std::filesystem::remove_all(dir);
}

// [roa] box: where the samples lie and, clipped to a TS-PDC's model box, where its certificate
// holds.
TEST(CliRoaTest, TheScenariosBoxHoldsTheSamplesAndTheCertificates) {
  const auto dir = testing::MakeTempDir("roa-box");
  testing::WriteText(dir / "s.toml",
                     "[[controller]]\nname = \"k\"\ntype = \"lqr\"\nQ = [100, 100, 1, 1]\n"
                     "R = [1, 1]\n"
                     "[[controller]]\nname = \"f\"\ntype = \"ts-pdc\"\nmodel = \"exact\"\n"
                     "box = [0.5, 0.5, 3.5, 3.5]\ndecay = 0.5\n"
                     "[roa]\nbox = [0.3, 0.8, 2, 5]\n");
  const auto r = RunCli("roa --json --scenario s.toml --samples 200 --grid 3 --out out", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["roa"];
  const Eigen::Vector4d box(0.3, 0.8, 2.0, 5.0);
  for (const char* name : {"k", "f"}) {
    const nlohmann::json& e = all[name];
    EXPECT_EQ(Vector4FromJson(e["sampled"]["box"]), box) << name;
    ASSERT_TRUE(e["certified"].is_object()) << name << ": " << e["reason"];
    const Eigen::Vector4d cbox = Vector4FromJson(e["certified"]["box"]);
    // The PDC's TS model holds in its own box only.
    const Eigen::Vector4d expected =
        std::string(name) == "f" ? box.cwiseMin(Eigen::Vector4d(0.5, 0.5, 3.5, 3.5)) : box;
    EXPECT_EQ(cbox, expected) << name;
    const Eigen::MatrixXd Pinv = io::MatrixFromJson(e["certified"]["P"]).inverse();
    for (int k = 0; k < 4; ++k) {
      EXPECT_LE(std::sqrt(e["certified"]["level"].get<double>() * Pinv(k, k)),
                cbox(k) * (1.0 + 1e-9))
          << name;
    }
    EXPECT_EQ(e["certified_violations"], 0) << name;
  }
  // Every random initial state lies in the box (the grid on its (q1, q2) corners and middle).
  std::istringstream csv(testing::ReadText(dir / "out" / "samples.csv"));
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::istringstream fields(line);
    std::string name, value;
    std::getline(fields, name, ',');
    for (int k = 0; k < 4; ++k) {
      std::getline(fields, value, ',');
      EXPECT_LE(std::abs(std::stod(value)), box(k) * (1.0 + 1e-12)) << line;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 2 * (200 + 9));
  std::filesystem::remove_all(dir);
}

// --out draws each basin map and the overlay: the grid's states by outcome, the certified slice
// on {q' P_qq q = level} (P and level from the JSON), the initial states of the scenario's runs.
TEST(CliRoaTest, OutDrawsTheBasinMapsWithTheCertifiedSlice) {
  const auto dir = testing::MakeTempDir("roa-figures");
  const auto r = RunCli("roa --json --only pp1 --only ts --samples 20 --grid 5 --out out", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["roa"];
  const std::filesystem::path figures = dir / "out" / "figures";
  const std::string data = testing::ReadText(figures / "roa_pp1.dat");
  // Blocks separated by two blank lines, each named in its first comment line.
  std::vector<std::pair<std::string, std::vector<Eigen::Vector2d>>> blocks;
  std::istringstream in(data);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# ", 0) == 0) {
      blocks.push_back({line.substr(2), {}});
    } else if (!line.empty() && !blocks.empty()) {
      std::istringstream xy(line);
      Eigen::Vector2d q;
      xy >> q(0) >> q(1);
      blocks.back().second.push_back(q);
    }
  }
  size_t grid = 0;
  const std::vector<Eigen::Vector2d>* slice = nullptr;
  const std::vector<Eigen::Vector2d>* marks = nullptr;
  for (const auto& [name, points] : blocks) {
    if (name == "converged" || name == "not converged" || name == "diverged") grid += points.size();
    if (name == "certified set at dq = 0") slice = &points;
    if (name == "the scenario's initial states") marks = &points;
  }
  EXPECT_EQ(grid, 25u);
  ASSERT_NE(slice, nullptr);
  const Eigen::Matrix4d P = io::MatrixFromJson(all["pp1"]["certified"]["P"]);
  const double level = all["pp1"]["certified"]["level"].get<double>();
  for (const Eigen::Vector2d& q : *slice) {
    EXPECT_NEAR(q.dot(P.topLeftCorner<2, 2>() * q), level, 1e-9 * level);
  }
  // pp1 runs from [pi/2, pi/2] in the thesis's figures 3.x: those starts are marked.
  ASSERT_NE(marks, nullptr);
  ASSERT_FALSE(marks->empty());
  EXPECT_NEAR((*marks)[0](0), M_PI / 2, 1e-12);
  // ts has no certified set (the thesis TS model): its map has no slice, the overlay only pp1's.
  EXPECT_EQ(testing::ReadText(figures / "roa_ts.dat").find("certified set"), std::string::npos);
  const std::string overlay = testing::ReadText(figures / "roa_certified.dat");
  EXPECT_NE(overlay.find("# pp1\n"), std::string::npos);
  EXPECT_EQ(overlay.find("# ts\n"), std::string::npos);
  if (std::filesystem::exists("/usr/bin/gnuplot")) {
    for (const char* name : {"roa_pp1", "roa_ts", "roa_certified"}) {
      EXPECT_GT(std::filesystem::file_size(figures / (std::string(name) + ".png")), 1000u) << name;
    }
  }
  std::filesystem::remove_all(dir);
}

// scenarios/regions.toml: a box twice the thesis's in angle under a torque limit. Every
// state-feedback loop is certified there (two of them only after the first solver point misses
// the re-check by the solver's accuracy and is solved again with more room), every certificate
// passes the re-check and no sampled run breaks it.
TEST(CliRoaTest, TheRegionsScenarioCertifiesEveryStateFeedbackLoop) {
  const std::string file = testing::SourceDir() + "/scenarios/regions.toml";
  const auto r =
      testing::RunCliArgs({"--scenario", file, "roa", "--json", "--samples", "100", "--grid", "5"},
                          std::filesystem::temp_directory_path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json all = nlohmann::json::parse(r.out)["roa"];
  for (const char* name : {"pp1", "lqr", "pdc"}) {
    const nlohmann::json& c = all[name]["certified"];
    ASSERT_TRUE(c.is_object()) << name << ": " << all[name]["reason"];
    EXPECT_GT(c["certificate"]["min_eigenvalue"].get<double>(), 0.0) << name;
    EXPECT_EQ(Vector4FromJson(c["box"]), Eigen::Vector4d(1.0, 1.0, 6.0, 6.0)) << name;
    EXPECT_EQ(all[name]["certified_violations"], 0) << name;
  }
  EXPECT_TRUE(all["lqr+obs"]["certified"].is_null());
}

TEST(CliRoaTest, BadOptionsExitTwoWithOneLine) {
  for (const char* args :
       {"roa --plant linear", "roa --samples -1", "roa --grid 1", "roa --only nosuch",
        "roa --only lqr1+tso", "roa --samples 0 --grid 0", "roa --seed -1"}) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace armctl
