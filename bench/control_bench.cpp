// Benchmarks of the linear design algorithms on the thesis arm (4 states, 2 inputs).
#include <benchmark/benchmark.h>

#include <random>

#include "armctl/control/lqr.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/linearization.hpp"

namespace {

using armctl::linear::LinearizeAtConfiguration;

const armctl::linear::StateSpace& ThesisSystem() {
  static const armctl::linear::StateSpace sys = LinearizeAtConfiguration({}, {0.0, 0.0}).sys;
  return sys;
}

// CARE + gain for Klqr1 (Q spanning 1e9 .. 1e3, R = I).
void BM_LqrThesisQ1(benchmark::State& state) {
  const auto& sys = ThesisSystem();
  const Eigen::MatrixXd Q = (1e9 * Eigen::Vector4d(1, 1, 1e-6, 1e-6)).asDiagonal();
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(2, 2);
  for (auto _ : state) {
    auto r = armctl::control::Lqr(sys.A, sys.B, Q, R);
    benchmark::DoNotOptimize(r.K.data());
  }
}
BENCHMARK(BM_LqrThesisQ1)->Unit(benchmark::kMicrosecond);

// Multi-input robust placement for Kpp1 (poles -5 [10 10 1 1]).
void BM_PlacePolesThesisPp1(benchmark::State& state) {
  const auto& sys = ThesisSystem();
  Eigen::VectorXcd poles(4);
  poles << -50.0, -50.0, -5.0, -5.0;
  for (auto _ : state) {
    auto r = armctl::control::PlacePoles(sys.A, sys.B, poles);
    benchmark::DoNotOptimize(r.K.data());
  }
}
BENCHMARK(BM_PlacePolesThesisPp1)->Unit(benchmark::kMicrosecond);

// Distinct and complex poles, where the eigenvector sweeps really iterate.
void BM_PlacePolesComplex(benchmark::State& state) {
  const auto& sys = ThesisSystem();
  Eigen::VectorXcd poles(4);
  poles << std::complex<double>(-6, 3), std::complex<double>(-6, -3), -10.0, -14.0;
  for (auto _ : state) {
    auto r = armctl::control::PlacePoles(sys.A, sys.B, poles);
    benchmark::DoNotOptimize(r.K.data());
  }
}
BENCHMARK(BM_PlacePolesComplex)->Unit(benchmark::kMicrosecond);

// DARE + gain for n = 100 states, m = 10 inputs: a random system with eigenvalues up to about
// 1.5 (some unstable), Q = I, R = I; scipy's solve_discrete_are on the same matrices is timed by
// bench/python/riccati_bench.py.
void BM_DiscreteLqrN100(benchmark::State& state) {
  const Eigen::Index n = 100, m = 10;
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(n, n), B(n, m);
  for (Eigen::Index k = 0; k < A.size(); ++k) A.data()[k] = normal(rng) * 1.5 / 10.0;
  for (Eigen::Index k = 0; k < B.size(); ++k) B.data()[k] = normal(rng);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(m, m);
  for (auto _ : state) {
    auto r = armctl::control::DiscreteLqr(A, B, Q, R);
    if (!r.ok()) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.K.data());
  }
}
BENCHMARK(BM_DiscreteLqrN100)->Unit(benchmark::kMillisecond);

}  // namespace
