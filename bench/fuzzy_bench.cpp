// Benchmarks of the fuzzy designs (issue targets: 32-rule <= 100 ms, 16-rule exact <= 30 ms).
#include <benchmark/benchmark.h>

#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/study/design.hpp"

namespace {

using namespace armctl;

void BM_FuzzyPdcDesign(benchmark::State& state) {
  const auto kind = state.range(0) == 0 ? fuzzy::TsModelKind::kThesis : fuzzy::TsModelKind::kExact;
  const fuzzy::TsModel m({}, kind, fuzzy::Vector4d(0.5, 0.5, 3.5, 3.5));
  fuzzy::PdcOptions o;
  o.decay = 0.51;
  o.lmi = study::FuzzyLmiOptions();
  if (state.range(1) != 0) {
    o.input_bound = 500.0;
    o.x0 = fuzzy::Vector4d(0.45, 0.45, 0.0, 0.0);
  }
  fuzzy::FuzzyDesign d;
  for (auto _ : state) {
    d = fuzzy::DesignPdc(m, o);
    benchmark::DoNotOptimize(d.F.data());
  }
  state.SetLabel(std::string(fuzzy::ToString(kind)) + (d.ok() ? " certified" : " NOT certified") +
                 (state.range(1) ? " bounded" : ""));
}
// (thesis | exact) x (as the thesis: no bound | input bound + initial state)
BENCHMARK(BM_FuzzyPdcDesign)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({0, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

void BM_FuzzyObserverDesign(benchmark::State& state) {
  const auto kind = state.range(0) == 0 ? fuzzy::TsModelKind::kThesis : fuzzy::TsModelKind::kExact;
  const fuzzy::TsModel m({}, kind, fuzzy::Vector4d(0.5, 0.5, 3.5, 3.5));
  fuzzy::ObserverOptions o;
  o.decay = 0.23;
  o.lmi = study::FuzzyLmiOptions();
  for (auto _ : state) {
    auto d = fuzzy::DesignFuzzyObserver(m, o);
    benchmark::DoNotOptimize(d.K.data());
  }
}
BENCHMARK(BM_FuzzyObserverDesign)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
