// Benchmarks of the closed-loop simulations.
#include <benchmark/benchmark.h>

#include <numbers>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"
#include "armctl/study/strategies.hpp"

namespace {

using namespace armctl;

struct ThesisSet {
  scenario::Scenario s = scenario::ThesisScenario();
  study::DesignSet designs = study::DesignAll(s);
};

const ThesisSet& Thesis() {
  static const ThesisSet set;
  return set;
}

// One run of the thesis scenario by name (design excluded; the plant and controller are built
// inside RunSimulations, as the CLI does).
void BM_SimulateOne(benchmark::State& state, const char* name) {
  const ThesisSet& t = Thesis();
  for (auto _ : state) {
    auto runs = study::RunSimulations(t.s, t.designs, {name}, 1);
    benchmark::DoNotOptimize(runs.front().result.x.data());
  }
}
// Figure 3.6a: nonlinear plant, LQR1, velocity limit, 2 s.
BENCHMARK_CAPTURE(BM_SimulateOne, fig3_6a_nonlinear_lqr1, "fig3_6a")->Unit(benchmark::kMillisecond);
// Figure 3.8a: the same with the Luenberger observer (poles near -1000).
BENCHMARK_CAPTURE(BM_SimulateOne, fig3_8a_nonlinear_lqr1_observer, "fig3_8a")
    ->Unit(benchmark::kMillisecond);

// The whole 19-run thesis set on all cores, wall time.
void BM_SimulateThesisSet(benchmark::State& state) {
  const ThesisSet& t = Thesis();
  for (auto _ : state) {
    auto runs = study::RunSimulations(t.s, t.designs, {}, 0);
    benchmark::DoNotOptimize(runs.data());
  }
}
BENCHMARK(BM_SimulateThesisSet)->Unit(benchmark::kMillisecond)->UseRealTime();

// The comparison's runs of the report: the thesis's 12 strategies from its 2 common initial
// states (24 runs of 2 s on the nonlinear model), on all cores, wall time.
void BM_CommonStartRuns(benchmark::State& state) {
  const ThesisSet& t = Thesis();
  for (auto _ : state) {
    auto starts = study::RunFromCommonStarts(t.s, t.designs, 0);
    benchmark::DoNotOptimize(starts.runs.data());
  }
}
BENCHMARK(BM_CommonStartRuns)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

namespace {

// The same 2 s closed-loop run (pp1, velocity limit) on the analytic plant and on MuJoCo at
// 1e-4 s (20,000 physics steps; the compiled model is shared, not reloaded per run).
void BM_SimulatePlant(benchmark::State& state, const char* name) {
  const ThesisSet& t = Thesis();
  for (auto _ : state) {
    auto runs = study::RunSimulations(t.s, t.designs, {name}, 1);
    benchmark::DoNotOptimize(runs.front().result.x.data());
  }
}
BENCHMARK_CAPTURE(BM_SimulatePlant, fig3_7a_analytic, "fig3_7a")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SimulatePlant, fig5_4a_mujoco, "fig5_4a")->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// Figure 3.6a (nonlinear arm, LQR1, velocity limit, 2 s) run by a digital controller at 1 kHz
// with zero-order hold: 2,000 instants, the integrator restarted at each.
void BM_SimulateSampled1kHz(benchmark::State& state) {
  const ThesisSet& t = Thesis();
  scenario::Scenario s = t.s;
  s.simulations = {*t.s.FindSimulation("fig3_6a")};
  s.simulations[0].options.sampling = sim::Sampling{1e-3, 0.0, {}};
  for (auto _ : state) {
    auto runs = study::RunSimulations(s, t.designs, {}, 1);
    benchmark::DoNotOptimize(runs.front().result.x.data());
  }
}
BENCHMARK(BM_SimulateSampled1kHz)->Unit(benchmark::kMillisecond);

}  // namespace
