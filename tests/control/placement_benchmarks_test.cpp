// Pole placement on the requests of SciPy's and python-control's test suites
// (tests/data/placement/benchmarks.py writes benchmarks.json): every placeable request placed
// with a finite gain whose closed-loop poles are the requested ones, the same gain to the bit
// for every order of the same poles, and the impossible requests (a pole repeated more than
// rank(B) times) refused for that reason.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "armctl/control/pole_placement.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "support/test_support.hpp"

namespace armctl::control {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXcd;

struct Request {
  std::string name;
  MatrixXd A, B;
  VectorXcd poles;
  bool placeable = true;
};

MatrixXd ReadRealMatrix(const nlohmann::json& j) {
  const auto rows = j.at("rows").get<Eigen::Index>(), cols = j.at("cols").get<Eigen::Index>();
  const std::vector<double> re = j.at("re").get<std::vector<double>>();
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      re.data(), rows, cols);
}

std::vector<Request> LoadRequests() {
  std::ifstream in(armctl::testing::SourceDir() + "/tests/data/placement/benchmarks.json");
  EXPECT_TRUE(in.good()) << "tests/data/placement/benchmarks.json not readable";
  const nlohmann::json all = nlohmann::json::parse(in);
  std::vector<Request> out;
  for (const nlohmann::json& j : all.at("requests")) {
    Request r;
    r.name = j.at("name").get<std::string>();
    r.A = ReadRealMatrix(j.at("A"));
    r.B = ReadRealMatrix(j.at("B"));
    const auto re = j.at("poles_re").get<std::vector<double>>();
    const auto im = j.at("poles_im").get<std::vector<double>>();
    r.poles.resize(static_cast<Eigen::Index>(re.size()));
    for (size_t k = 0; k < re.size(); ++k) r.poles(static_cast<Eigen::Index>(k)) = {re[k], im[k]};
    r.placeable = j.at("placeable").get<bool>();
    out.push_back(std::move(r));
  }
  return out;
}

// The largest relative distance between the requested poles and eig(A - BK): matched one to one
// greedily (MatchPoles), and each achieved pole's distance to its nearest requested one too, so
// that a wrong match cannot hide an error.
double PlacementError(const Request& r, const MatrixXd& K) {
  const VectorXcd achieved = (r.A - r.B * K).eigenvalues();
  const VectorXcd matched = MatchPoles(r.poles, achieved);
  double err = 0.0;
  for (Eigen::Index i = 0; i < r.poles.size(); ++i) {
    err = std::max(err, std::abs(matched(i) - r.poles(i)) / std::max(1.0, std::abs(r.poles(i))));
    // Every achieved pole is near some requested one, too.
    double nearest = 1e300;
    for (Eigen::Index k = 0; k < r.poles.size(); ++k) {
      nearest = std::min(nearest,
                         std::abs(achieved(i) - r.poles(k)) / std::max(1.0, std::abs(r.poles(k))));
    }
    err = std::max(err, nearest);
  }
  return err;
}

TEST(PlacementBenchmarksTest, EveryPlaceableRequestIsPlacedWithAFiniteGain) {
  int placed = 0, placeable = 0;
  for (const Request& r : LoadRequests()) {
    const PlacementResult p = PlacePoles(r.A, r.B, r.poles);
    if (!r.placeable) {
      EXPECT_EQ(p.status, PlacementStatus::kMultiplicityTooHigh) << r.name << ": " << p.message;
      EXPECT_NE(p.message.find("more than rank(B)"), std::string::npos) << p.message;
      continue;
    }
    ++placeable;
    EXPECT_TRUE(p.ok()) << r.name << ": " << p.message;
    if (!p.ok()) continue;
    ASSERT_TRUE(p.K.allFinite()) << r.name;
    // car-near-axis asks for poles 1e-6 apart on a 7e6-conditioned eigenvector basis.
    EXPECT_LE(PlacementError(r, p.K), r.name == "car-near-axis" ? 1e-8 : 1e-11) << r.name;
    EXPECT_TRUE(std::isfinite(p.eigenvector_condition)) << r.name;
    placed += p.ok();
  }
  EXPECT_EQ(placed, placeable);
  EXPECT_GE(placed, 16);
}

// The same poles in any order give the same gain, to the bit: every permutation for n <= 5
// (up to 120), 30 random ones above.
TEST(PlacementBenchmarksTest, TheGainDoesNotDependOnThePolesOrder) {
  std::mt19937 rng(5);
  for (const Request& r : LoadRequests()) {
    if (!r.placeable) continue;
    const PlacementResult base = PlacePoles(r.A, r.B, r.poles);
    ASSERT_TRUE(base.ok()) << r.name;
    std::vector<Eigen::Index> order(static_cast<size_t>(r.poles.size()));
    std::iota(order.begin(), order.end(), 0);
    const bool all = r.poles.size() <= 5;
    for (int trial = 0; trial < (all ? 120 : 30); ++trial) {
      if (all ? !std::next_permutation(order.begin(), order.end()) : false) break;
      if (!all) std::shuffle(order.begin(), order.end(), rng);
      VectorXcd permuted(r.poles.size());
      for (size_t k = 0; k < order.size(); ++k)
        permuted(static_cast<Eigen::Index>(k)) = r.poles(order[k]);
      const PlacementResult p = PlacePoles(r.A, r.B, permuted);
      ASSERT_TRUE(p.ok()) << r.name << ": " << p.message;
      EXPECT_EQ(p.K, base.K) << r.name << " trial " << trial;
    }
  }
}

// A pole with an imaginary part below CheckRequest's tolerance is its own conjugate there but
// not a pair: refused as unpaired, never read past the end (it was, before the canonical order
// paired poles by the sign of their imaginary part).
TEST(PlacementBenchmarksTest, NearlyRealPolesAreRefusedNotMisread) {
  const MatrixXd A = MatrixXd::Identity(2, 2), B = MatrixXd::Identity(2, 2);
  VectorXcd twice_upper(2), lower_and_real(2);
  twice_upper << std::complex<double>(-1, 1e-11), std::complex<double>(-1, 1e-11);
  lower_and_real << std::complex<double>(-1, -1e-12), -1.0;
  for (const VectorXcd& poles : {twice_upper, lower_and_real}) {
    const PlacementResult p = PlacePoles(A, B, poles);
    EXPECT_EQ(p.status, PlacementStatus::kUnpairedComplexPole) << p.message;
  }
}

// An achieved pole farther than the bar from its target is kInaccurate, never a success.
TEST(PlacementBenchmarksTest, APoleOffTheBarIsRefused) {
  const Request r = LoadRequests().front();
  PlacementOptions strict;
  strict.max_relative_error = 1e-300;
  const PlacementResult p = PlacePoles(r.A, r.B, r.poles, strict);
  EXPECT_EQ(p.status, PlacementStatus::kInaccurate) << p.message;
  EXPECT_NE(p.message.find("above the bar"), std::string::npos) << p.message;
}

}  // namespace
}  // namespace armctl::control
