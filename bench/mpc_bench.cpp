// One linear MPC step on the thesis arm (scenarios/mpc.toml's mpc_100hz: N = 20, T = 10 ms, the
// 80 and 15 N m motors): the library's control::MpcController, the exported C unit, and dlib's
// linear MPC (dlib::mpc, a fast gradient method) on the same model, weights and bounds. Issue 39
// target: <= 50 us per step in the library and in the exported C.
//
// Each step follows the arm's linear model from a start that saturates both joints (1.2 and
// -1.2 rad), restarted every 150 samples, so that the timings average a run's saturated first
// part and its unconstrained end, each solve warm-started from the previous one as in a run.
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include "armctl/control/mpc.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "mpc_100hz.h"
#include "mpc_scenario.hpp"

#ifdef ARMCTL_HAVE_DLIB
#include <dlib/control.h>
#endif

namespace {

constexpr long kRunSamples = 150;

const armctl::study::ControllerDesign& Design() {
  static const armctl::scenario::Scenario s = armctl::scenario::ParseScenario(
      armctl::bench::kMpcScenarioText, armctl::bench::kMpcScenarioName);
  static const armctl::study::ControllerDesign d =
      armctl::study::DesignController(s, *s.FindController("mpc_100hz"));
  return d;
}

const armctl::control::MpcResult& Mpc() {
  return std::get<armctl::control::MpcResult>(Design().result);
}

Eigen::Vector4d Start() { return Eigen::Vector4d(1.2, -1.2, 0.0, 0.0); }

// The next state of the linear model from x under the torque u.
Eigen::Vector4d Next(const armctl::control::MpcResult& d, const Eigen::Vector4d& x,
                     const Eigen::Vector2d& u) {
  return d.x0 + d.A * (x - d.x0) + d.B * (u - d.u0);
}

void BM_MpcStepLibrary(benchmark::State& state) {
  const armctl::control::MpcResult& d = Mpc();
  armctl::control::MpcController mpc(d);
  Eigen::Vector4d x = Start();
  Eigen::VectorXd u(2);
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) {
      x = Start();
      mpc.Restart();
    }
    mpc.Step(x, u);
    benchmark::DoNotOptimize(u.data());
    x = Next(d, x, u);
  }
  state.SetLabel("control::MpcController, N = 20, 40 variables");
}
BENCHMARK(BM_MpcStepLibrary)->Unit(benchmark::kMicrosecond);

void BM_MpcStepExported(benchmark::State& state) {
  const armctl::control::MpcResult& d = Mpc();
  mpc_100hz_state s;
  mpc_100hz_init(&s);
  Eigen::Vector4d x = Start();
  double u[2];
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) {
      x = Start();
      mpc_100hz_init(&s);
    }
    benchmark::DoNotOptimize(mpc_100hz_step(&s, x.data(), u));
    x = Next(d, x, Eigen::Vector2d(u[0], u[1]));
  }
  state.SetLabel("the exported unit mpc_100hz (C99, the same solver)");
}
BENCHMARK(BM_MpcStepExported)->Unit(benchmark::kMicrosecond);

#ifdef ARMCTL_HAVE_DLIB
// dlib's MPC on the same model, diagonal weights and bounds. Its problem has no terminal cost
// (x_N weighted by Q, not the DARE's P) and its solver stops at a relative tolerance: `epsilon`
// is dlib's default 0.01, then 1e-6 for a solution as exact as armctl's (1e-10 there).
void StepDlib(benchmark::State& state, double epsilon) {
  const armctl::control::MpcResult& d = Mpc();
  dlib::matrix<double, 4, 4> A;
  dlib::matrix<double, 4, 2> B;
  dlib::matrix<double, 4, 1> C, Q;
  dlib::matrix<double, 2, 1> R, lower, upper;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) A(i, j) = d.A(i, j);
    for (int j = 0; j < 2; ++j) B(i, j) = d.B(i, j);
    C(i) = 0.0;
    Q(i) = d.Q(i, i);
  }
  for (int i = 0; i < 2; ++i) {
    R(i) = d.R(i, i);
    lower(i) = d.lo(i);
    upper(i) = d.hi(i);
  }
  dlib::mpc<4, 2, 20> controller(A, B, C, Q, R, lower, upper);
  controller.set_epsilon(epsilon);
  Eigen::Vector4d x = Start();
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) x = Start();
    dlib::matrix<double, 4, 1> dx;
    for (int i = 0; i < 4; ++i) dx(i) = x(i) - d.x0(i);
    const dlib::matrix<double, 2, 1> du = controller(dx);
    const Eigen::Vector2d u(d.u0(0) + du(0), d.u0(1) + du(1));
    benchmark::DoNotOptimize(u.data());
    x = Next(d, x, u);
  }
  state.SetLabel(epsilon >= 0.01 ? "dlib::mpc<4, 2, 20>, its default epsilon 0.01"
                                 : "dlib::mpc<4, 2, 20>, epsilon 1e-6");
}
void BM_MpcStepDlibDefault(benchmark::State& state) { StepDlib(state, 0.01); }
void BM_MpcStepDlibTight(benchmark::State& state) { StepDlib(state, 1e-6); }
BENCHMARK(BM_MpcStepDlibDefault)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_MpcStepDlibTight)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
