// One NAME_step of exported C (armctl export), compiled by the build's C compiler from units
// exported at build time (bench/CMakeLists.txt). Issue target: the 16-rule PDC with a fuzzy
// observer <= 2 us per step on this machine.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "export_scenario.hpp"
#include "pdc16_tso16.h"
#include "ts_tso.h"

namespace {

// Readings along a slow sweep through the models' boxes (|q| <= 0.4 rad, |dq| <= 2 rad/s), so
// that every rule has weight and no branch is skipped.
std::array<double, 4> Reading(long k) {
  const double t = 1e-3 * static_cast<double>(k % 10000);
  return {0.4 * std::sin(3.0 * t), 0.4 * std::cos(2.0 * t), 2.0 * std::cos(3.0 * t),
          -2.0 * std::sin(2.0 * t)};
}

// Steps an exported unit (its state type, init and step) on the sweeping readings.
template <typename State, void (*Init)(State*), void (*Step)(State*, const double*, double*)>
void StepExported(benchmark::State& state, const char* label) {
  State s;
  Init(&s);
  long k = 0;
  double u[2];
  for (auto _ : state) {
    const std::array<double, 4> y = Reading(k++);
    Step(&s, y.data(), u);  // a unit reads the first NAME_NY entries
    benchmark::DoNotOptimize(u);
  }
  state.SetLabel(label);
}

void BM_ExportedStep16RulePdcWithFuzzyObserver(benchmark::State& state) {
  StepExported<pdc16_tso16_state, pdc16_tso16_init, pdc16_tso16_step>(
      state, "16-rule exact PDC + 16-rule fuzzy observer (premises of the estimate)");
}
BENCHMARK(BM_ExportedStep16RulePdcWithFuzzyObserver)->Unit(benchmark::kNanosecond);

void BM_ExportedStep32RuleThesisPdcWithFuzzyObserver(benchmark::State& state) {
  StepExported<ts_tso_state, ts_tso_init, ts_tso_step>(
      state, "the thesis's 32-rule PDC + 32-rule fuzzy observer (premises of the reading)");
}
BENCHMARK(BM_ExportedStep32RuleThesisPdcWithFuzzyObserver)->Unit(benchmark::kNanosecond);

// The same step by the library's own blocks (fuzzy::PdcController, fuzzy::ZohTsObserver), which
// the exported C follows operation by operation: the peer of the first benchmark.
void BM_LibraryStep16RulePdcWithFuzzyObserver(benchmark::State& state) {
  using namespace armctl;
  const scenario::Scenario s =
      scenario::ParseScenario(bench::kExportScenarioText, bench::kExportScenarioName);
  const study::ControllerDesign c = study::DesignController(s.plant, *s.FindController("pdc16"));
  const study::ObserverDesign o = study::DesignObserver(s.plant, *s.FindObserver("tso16"));
  const fuzzy::PdcController controller(c.pdc()->ts_model, c.pdc()->fuzzy.F);
  const auto observer = study::DigitalObserver(o, 1e-3);
  model::Vector4d xhat = model::Vector4d::Zero(), previous = model::Vector4d::Zero();
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  long k = 0;
  for (auto _ : state) {
    const std::array<double, 4> y = Reading(k++);
    const model::Vector4d reading(y[0], y[1], y[2], y[3]);
    xhat = k == 1 ? observer->Start(xhat, reading) : observer->Update(xhat, u, previous, reading);
    u = controller.Control(xhat);
    previous = reading;
    benchmark::DoNotOptimize(u.data());
  }
  state.SetLabel("the library's PdcController + ZohTsObserver (Eigen)");
}
BENCHMARK(BM_LibraryStep16RulePdcWithFuzzyObserver)->Unit(benchmark::kNanosecond);

}  // namespace
