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
#include <memory>

#include "armctl/control/mpc.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/model/urdf.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/mpc_chain_controller.hpp"
#include "mpc_100hz.h"
#include "mpc_scenario.hpp"
#include "panda_urdf.hpp"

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

// The NMPC of the same scenario (nmpc_100hz: N = 20), one real-time iteration per sample on the
// arm's nonlinear model: 20 RK4 intervals of 4 substeps with their sensitivities, the condensing
// and the QP. The arm follows its own model (the shooting map) from the same start. Issue 39
// target: <= 1 ms.
void BM_NmpcStepLibrary(benchmark::State& state) {
  static const armctl::scenario::Scenario s = armctl::scenario::ParseScenario(
      armctl::bench::kMpcScenarioText, armctl::bench::kMpcScenarioName);
  static const armctl::study::ControllerDesign c =
      armctl::study::DesignController(s, *s.FindController("nmpc_100hz"));
  const auto& d = std::get<armctl::control::NmpcResult>(c.result);
  armctl::control::NmpcController nmpc(d);
  Eigen::Vector4d x = Start();
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) {
      x = Start();
      nmpc.Restart();
    }
    const Eigen::Vector2d u = nmpc.Step(x);
    benchmark::DoNotOptimize(u.data());
    x = armctl::control::Shoot(d, x, u).x_next;
  }
  state.SetLabel("control::NmpcController, N = 20, 4 RK4 substeps");
}
BENCHMARK(BM_NmpcStepLibrary)->Unit(benchmark::kMicrosecond);

// The tracking MPC of mpc_100hz's weights on the thesis arm as a chain (model::ThesisChain), as
// scenarios/mpc_tracking.toml's mpc runs: each sample takes the reference over the horizon (21
// desired states, 20 inverse dynamics), linearises along it (20 RK4 intervals of 4 substeps
// with their sensitivities) and solves the QP. The arm follows the RK4 map along the fast
// quintic move (1.5 and -1.5 rad in 0.5 s), which saturates both motors; restarted every 150
// samples (the restart untimed).
void BM_MpcTrackingStep(benchmark::State& state) {
  static const armctl::scenario::Scenario s = armctl::scenario::ParseScenario(
      armctl::bench::kMpcScenarioText, armctl::bench::kMpcScenarioName);
  const armctl::control::MpcResult& d = Mpc();
  const armctl::model::SerialChain chain = armctl::model::ThesisChain(s.plant);
  const armctl::control::JointReference fast_move =
      armctl::control::QuinticReference{Eigen::VectorXd::Zero(2), Eigen::Vector2d(1.5, -1.5), 0.5};
  const armctl::control::NmpcResult arm = armctl::control::AlongTheReference(d, chain, 0.01);
  armctl::control::NmpcShooter plant(arm);
  armctl::control::ShootingInterval next;
  std::unique_ptr<armctl::study::MpcChainController> mpc;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), w, u(2);
  long k = 0;
  for (auto _ : state) {
    if (k % kRunSamples == 0) {
      state.PauseTiming();
      mpc = std::make_unique<armctl::study::MpcChainController>(d, chain, 0.01, fast_move);
      x.setZero();
      state.ResumeTiming();
    }
    mpc->Torque(0.01 * static_cast<double>(k % kRunSamples), x, w, u);
    benchmark::DoNotOptimize(u.data());
    plant.Shoot(x, u, &next);
    x = next.x_next;
    ++k;
  }
  state.SetLabel("study::MpcChainController along a quintic, N = 20, 4 RK4 substeps");
}
BENCHMARK(BM_MpcTrackingStep)->Unit(benchmark::kMicrosecond);

// The Panda problem both 7-axis benchmarks solve: its chain, the linearisation at the ready
// pose, its ZOH model at 1 kHz, Q = 100 on the angles and 1 on the speeds, R = 1e-4, N = 20
// and the URDF efforts as the torque limits.
struct PandaProblem {
  armctl::model::SerialChain chain;
  armctl::linear::ArmLinearization lin;
  armctl::linear::DiscreteModel zoh;
  Eigen::MatrixXd Q, R;
  armctl::control::MpcOptions options;
};

PandaProblem Panda() {
  PandaProblem p;
  p.chain = armctl::model::ParseUrdf(armctl::bench::kPandaUrdf, "panda.urdf");
  armctl::model::ChainDynamics dynamics(p.chain);
  Eigen::VectorXd ready(7);
  ready << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  p.lin = armctl::linear::AsArmLinearization(armctl::linear::LinearizeChain(dynamics, ready));
  p.zoh = armctl::linear::ZeroOrderHold(p.lin.sys.A, p.lin.sys.B, 1e-3);
  Eigen::VectorXd weights(14);
  weights << Eigen::VectorXd::Constant(7, 100.0), Eigen::VectorXd::Constant(7, 1.0);
  p.Q = weights.asDiagonal().toDenseMatrix();
  p.R = 1e-4 * Eigen::MatrixXd::Identity(7, 7);
  p.options.horizon = 20;
  Eigen::VectorXd effort(7);
  for (int i = 0; i < 7; ++i) effort(i) = *p.chain.joints[static_cast<size_t>(i)].limits.effort;
  p.options.torque_limit = effort;
  return p;
}

// The linear MPC on the 7-axis Panda (scenarios/arms/panda.urdf) about its ready pose, N = 20
// (140 QP variables), at 1 kHz under its URDF efforts, from 0.3 rad off on every joint.
void BM_MpcStepPanda(benchmark::State& state) {
  const PandaProblem p = Panda();
  const armctl::linear::ArmLinearization& lin = p.lin;
  const armctl::control::MpcResult d =
      armctl::control::DesignMpc(p.zoh.Ad, p.zoh.Bd, p.Q, p.R, lin.x0, lin.u0, p.options);
  if (!d.ok()) {
    state.SkipWithError(d.message.c_str());
    return;
  }
  armctl::control::MpcController mpc(d);
  Eigen::VectorXd start = lin.x0;
  start.head(7).array() += 0.3;
  Eigen::VectorXd x = start, u(7);
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) {
      x = start;
      mpc.Restart();
    }
    mpc.Step(x, u);
    benchmark::DoNotOptimize(u.data());
    x = d.x0 + d.A * (x - d.x0) + d.B * (u - d.u0);
  }
  state.SetLabel("control::MpcController on the Panda, N = 20, 140 variables");
}
BENCHMARK(BM_MpcStepPanda)->Unit(benchmark::kMicrosecond);

// The NMPC on the same Panda, target and weights: one real-time iteration per 1 ms sample, the
// shooting by the chain's exact derivatives (one RK4 step per sample), the QP re-condensed each
// sample (Gamma 280 x 140). The arm advances on the NMPC's own model.
void BM_NmpcStepPanda(benchmark::State& state) {
  const PandaProblem p = Panda();
  const armctl::linear::ArmLinearization& lin = p.lin;
  const armctl::control::NmpcResult d = armctl::control::DesignNmpc(
      p.chain, lin.x0, lin.u0, p.zoh.Ad, p.zoh.Bd, 1e-3, p.Q, p.R, p.options);
  if (!d.ok()) {
    state.SkipWithError(d.message.c_str());
    return;
  }
  armctl::control::NmpcController nmpc(d);
  armctl::control::NmpcShooter plant(d);
  armctl::control::ShootingInterval next;
  Eigen::VectorXd start = lin.x0;
  start.head(7).array() += 0.3;
  Eigen::VectorXd x = start;
  long k = 0;
  for (auto _ : state) {
    if (k++ % kRunSamples == 0) {
      x = start;
      nmpc.Restart();
    }
    const Eigen::VectorXd& u = nmpc.Step(x);
    benchmark::DoNotOptimize(u.data());
    plant.Shoot(x, u, &next);
    x = next.x_next;
  }
  state.SetLabel("control::NmpcController on the Panda, N = 20, 140 variables");
}
BENCHMARK(BM_NmpcStepPanda)->Unit(benchmark::kMicrosecond);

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
