// End-to-end tests of `armctl roa`: its JSON contract on the thesis, the certified set's
// promise kept by every sampled run inside it, reproducibility by seed and thread count, and
// bad input.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/LU>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "armctl/io/json.hpp"
#include "support/test_support.hpp"

namespace armctl {
namespace {

using testing::RunCli;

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

TEST(CliRoaTest, BadOptionsExitTwoWithOneLine) {
  for (const char* args : {"roa --plant linear", "roa --samples -1", "roa --grid 1",
                           "roa --only nosuch", "roa --samples 0 --grid 0", "roa --seed -1"}) {
    const auto r = RunCli(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::CountLines(r.err), 1) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace armctl
