// Benchmarks of the arm model. Run: build/bin/armctl_bench --benchmark_filter=Model
#include <benchmark/benchmark.h>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace {

using armctl::model::ArmParameters;
using armctl::model::Vector4d;

// One evaluation of the nonlinear right-hand side xdot = f(x, u).
void BM_ModelForwardDynamics(benchmark::State& state) {
  const ArmParameters p;
  Vector4d x(0.5, -0.3, 1.0, -2.0);
  const Eigen::Vector2d u(3.0, -1.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    Vector4d xdot = armctl::model::ForwardDynamics(p, x, u);
    benchmark::DoNotOptimize(xdot);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ModelForwardDynamics);

void BM_ModelAnalyticJacobian(benchmark::State& state) {
  const ArmParameters p;
  Vector4d x(0.5, -0.3, 1.0, -2.0);
  const Eigen::Vector2d u(3.0, -1.0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    auto J = armctl::model::ForwardDynamicsJacobian(p, x, u);
    benchmark::DoNotOptimize(J);
  }
}
BENCHMARK(BM_ModelAnalyticJacobian);

}  // namespace
