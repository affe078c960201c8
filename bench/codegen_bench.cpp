// One NAME_step of exported C (armctl export), compiled by the build's C compiler from units
// exported at build time (bench/CMakeLists.txt). Issue target: the 16-rule PDC with a fuzzy
// observer <= 2 us per step on this machine.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>

#include "adaptive.h"
#include "armctl/control/computed_torque.hpp"
#include "armctl/control/slotine_li.hpp"
#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/model/urdf.hpp"
#include "armctl/study/closed_loop.hpp"
#include "armctl/study/design.hpp"
#include "ct.h"
#include "export_scenario.hpp"
#include "panda_adaptive.h"
#include "panda_ct.h"
#include "panda_passivity.h"
#include "panda_smc.h"
#include "panda_urdf.hpp"
#include "passivity.h"
#include "pdc16_tso16.h"
#include "smc.h"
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

// ---- the model-based tracking laws ------------------------------------------------------------

// A board's loop of a tracking law: the desired motion of a sinusoid about the unit's target and
// a reading near it, both tabled before the timing (1000 samples, 1 s at 1 kHz), then per sample
// NAME_set_desired and NAME_step.
template <int N>
struct TrackingSamples {
  static constexpr int kSamples = 1000;
  std::array<std::array<double, N>, kSamples> q, qd, qdd;
  std::array<std::array<double, 2 * N>, kSamples> y;
  explicit TrackingSamples(const std::array<double, 2 * N>& operating_state)
      : q(), qd(), qdd(), y() {
    for (int k = 0; k < kSamples; ++k) {
      const double t = 1e-3 * k;
      for (int i = 0; i < N; ++i) {
        const double w = 2.0 * M_PI * (0.3 + 0.1 * i), a = 0.2;
        q[k][i] = operating_state[i] + a * std::sin(w * t);
        qd[k][i] = a * w * std::cos(w * t);
        qdd[k][i] = -a * w * w * std::sin(w * t);
        y[k][i] = q[k][i] + 0.01 * std::cos(3.0 * t + i);
        y[k][N + i] = qd[k][i] - 0.05 * std::sin(2.0 * t + i);
      }
    }
  }
};

template <int N, typename State, void (*Init)(State*),
          void (*SetDesired)(State*, const double*, const double*, const double*),
          void (*Step)(State*, const double*, double*)>
void StepTracking(benchmark::State& state, const std::array<double, 2 * N>& operating_state,
                  const char* label) {
  const TrackingSamples<N> samples(operating_state);
  State s;
  Init(&s);
  long k = 0;
  double u[N];
  for (auto _ : state) {
    const int i = static_cast<int>(k++ % TrackingSamples<N>::kSamples);
    SetDesired(&s, samples.q[i].data(), samples.qd[i].data(), samples.qdd[i].data());
    Step(&s, samples.y[i].data(), u);
    benchmark::DoNotOptimize(u);
  }
  state.SetLabel(label);
}

#define ARMCTL_TRACKING_BENCH(NAME, N, LABEL)                                    \
  void BM_ExportedStep_##NAME(benchmark::State& state) {                         \
    StepTracking<N, NAME##_state, NAME##_init, NAME##_set_desired, NAME##_step>( \
        state, NAME##_OPERATING_STATE, LABEL);                                   \
  }                                                                              \
  BENCHMARK(BM_ExportedStep_##NAME)->Unit(benchmark::kNanosecond)

ARMCTL_TRACKING_BENCH(ct, 2, "computed torque, thesis arm (2 joints)");
ARMCTL_TRACKING_BENCH(smc, 2, "sliding mode, thesis arm");
ARMCTL_TRACKING_BENCH(passivity, 2, "passivity (Slotine-Li), thesis arm");
ARMCTL_TRACKING_BENCH(adaptive, 2, "adaptive (Slotine-Li, 8 estimates), thesis arm");
ARMCTL_TRACKING_BENCH(panda_ct, 7, "computed torque, Panda (7 joints)");
ARMCTL_TRACKING_BENCH(panda_smc, 7, "sliding mode, Panda");
ARMCTL_TRACKING_BENCH(panda_passivity, 7, "passivity (Slotine-Li), Panda");
ARMCTL_TRACKING_BENCH(panda_adaptive, 7, "adaptive (Slotine-Li, 50 estimates), Panda");

// The peers: the library's laws the Panda's units follow (Eigen, control/), on the same samples.
template <typename Law>
void StepLibraryLaw(benchmark::State& state, Law& law, const char* label) {
  std::array<double, 14> operating{};
  const std::array<double, 7> ready = {
      0, -0.785398163397448, 0, -2.35619449019234, 0, 1.5707963267949, 0.785398163397448};
  for (int i = 0; i < 7; ++i) operating[i] = ready[i];
  const TrackingSamples<7> samples(operating);
  armctl::control::DesiredMotion d{Eigen::VectorXd(7), Eigen::VectorXd(7), Eigen::VectorXd(7)};
  Eigen::VectorXd x(14), w = law.InitialState(), u;
  Eigen::VectorXd wdot = Eigen::VectorXd::Zero(w.size());
  long k = 0;
  for (auto _ : state) {
    const int i = static_cast<int>(k++ % TrackingSamples<7>::kSamples);
    d.q = Eigen::Map<const Eigen::VectorXd>(samples.q[i].data(), 7);
    d.qd = Eigen::Map<const Eigen::VectorXd>(samples.qd[i].data(), 7);
    d.qdd = Eigen::Map<const Eigen::VectorXd>(samples.qdd[i].data(), 7);
    x = Eigen::Map<const Eigen::VectorXd>(samples.y[i].data(), 14);
    if (w.size() > 0) w += 1e-3 * wdot;
    law.Torque(d, x, w, u);
    if (w.size() > 0) law.Rate(d, x, w, wdot);
    benchmark::DoNotOptimize(u.data());
  }
  state.SetLabel(label);
}

void BM_LibraryStepPandaComputedTorque(benchmark::State& state) {
  using namespace armctl;
  const model::SerialChain panda = model::ParseUrdf(bench::kPandaUrdf, "panda.urdf");
  control::ComputedTorqueLaw law(
      panda,
      control::ComputedTorqueGainsFrom(Eigen::VectorXd::Constant(7, 15), Eigen::VectorXd::Ones(7)));
  StepLibraryLaw(state, law, "the library's ComputedTorqueLaw (Eigen), Panda");
}
BENCHMARK(BM_LibraryStepPandaComputedTorque)->Unit(benchmark::kNanosecond);

void BM_LibraryStepPandaAdaptive(benchmark::State& state) {
  using namespace armctl;
  const model::SerialChain panda = model::ParseUrdf(bench::kPandaUrdf, "panda.urdf");
  model::ChainDynamics dynamics(panda);
  ident::ChainBaseParameters base = ident::FindBaseParameters(dynamics);
  const Eigen::Index p = base.rank;
  control::AdaptiveLaw law(panda, std::move(base),
                           {Eigen::VectorXd::Constant(7, 10), Eigen::VectorXd::Constant(7, 5),
                            Eigen::VectorXd::Ones(p), Eigen::VectorXd::Zero(p)});
  StepLibraryLaw(state, law, "the library's AdaptiveLaw (Eigen), Panda");
}
BENCHMARK(BM_LibraryStepPandaAdaptive)->Unit(benchmark::kNanosecond);

}  // namespace
