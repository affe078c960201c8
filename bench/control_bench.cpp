// Benchmarks of the linear design algorithms on the thesis arm (4 states, 2 inputs).
#include <benchmark/benchmark.h>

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

}  // namespace
