// Sampled-data loops: the simulator against the exact discrete recursion of a linear plant
// under zero-order hold, the first-order convergence of emulation to the continuous loop, and
// the sensors (quantisation, differencing, reproducible noise).

#include "armctl/sim/sampling.hpp"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "armctl/control/lqr.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/plant.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::sim {
namespace {

using Eigen::MatrixXd;

struct Arm {
  model::ArmParameters p;
  linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, {0.0, 0.0});
  // A moderate LQR: closed-loop poles of a few rad/s to a few tens.
  Eigen::Matrix<double, 2, 4> K =
      control::Lqr(lin.sys.A, lin.sys.B, MatrixXd(Eigen::Vector4d(100, 100, 1, 1).asDiagonal()),
                   MatrixXd::Identity(2, 2))
          .K;
};

// exp([A B; 0 0] h) = [Phi(h) Gamma(h); 0 I]: the plant over h with u held.
std::pair<Eigen::Matrix4d, Eigen::Matrix<double, 4, 2>> Zoh(const Eigen::Matrix4d& A,
                                                            const Eigen::Matrix<double, 4, 2>& B,
                                                            double h) {
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  M.topLeftCorner<4, 4>() = A * h;
  M.topRightCorner<4, 2>() = B * h;
  const Eigen::Matrix<double, 6, 6> E = M.exp();
  return {E.topLeftCorner<4, 4>(), E.topRightCorner<4, 2>()};
}

SimulationOptions SampledRk4(double t_end, double T, double delay) {
  SimulationOptions o;
  o.t_end = t_end;
  o.output_dt = T;
  o.integrator = Integrator::kRk4;
  o.dt = T / 500.0;  // the linearisation's fastest mode is ~100 rad/s: RK4 error ~1e-14
  o.sampling = Sampling{T, delay, {}};
  return o;
}

// x_{k+1} = Phi x_k + Gamma u_k with u_k = -K x_k, and with a delay d the previous torque held
// over [t_k, t_k + d): the simulator's samples equal the recursion to 1e-12.
TEST(SampledLoopTest, LinearPlantEqualsTheExactDiscreteRecursion) {
  const Arm arm;
  const LinearPlant plant(arm.lin);
  const StateFeedbackController controller(arm.K, model::Vector4d::Zero(), Eigen::Vector2d::Zero());
  const Eigen::Matrix4d A = arm.lin.sys.A;
  const Eigen::Matrix<double, 4, 2> B = arm.lin.sys.B;
  const double T = 0.02;
  for (double delay : {0.0, 0.35 * T, T}) {
    const SimulationResult r =
        Simulate({&plant, &controller, nullptr, model::Vector4d(0.3, -0.2, 0.1, 0.0)},
                 SampledRk4(1.0, T, delay));
    ASSERT_TRUE(r.ok()) << r.message;
    const auto [Phi_d, Gamma_d] = Zoh(A, B, delay);
    const auto [Phi_r, Gamma_r] = Zoh(A, B, T - delay);
    model::Vector4d x(0.3, -0.2, 0.1, 0.0);
    Eigen::Vector2d u_previous = Eigen::Vector2d::Zero();  // nothing has arrived before t_0
    double worst = 0.0;
    for (Eigen::Index k = 0; k < r.t.size(); ++k) {
      worst = std::max(worst, (r.x.row(k).transpose() - x).cwiseAbs().maxCoeff());
      const Eigen::Vector2d u = -arm.K * x;
      // The torque applied at t_k: the new one without delay, else the one computed at t_k-1.
      EXPECT_LT((r.u.row(k).transpose() - (delay > 0.0 ? u_previous : u)).norm(),
                1e-9 * (1.0 + u.norm()))
          << "delay " << delay << ", sample " << k;
      x = Phi_r * (Phi_d * x + Gamma_d * u_previous) + Gamma_r * u;
      u_previous = u;
    }
    EXPECT_LT(worst, 1e-12) << "delay " << delay;
  }
}

// A rate-limited actuator: u_k = clamp(-K x_k, u_k-1 - r T, u_k-1 + r T), from u_-1 = 0, on the
// linear plant is the exact discrete recursion with that clamp; the limit binds at the start
// (the unlimited first torque is far beyond r T) and every step keeps to it.
TEST(SampledLoopTest, RateLimitIsTheClampedDiscreteRecursion) {
  const Arm arm;
  const LinearPlant plant(arm.lin);
  const StateFeedbackController controller(arm.K, model::Vector4d::Zero(), Eigen::Vector2d::Zero());
  const double T = 0.02;
  const Eigen::Vector2d rate(400.0, 100.0);  // N m/s: 8 and 2 N m per sample
  SimulationOptions o = SampledRk4(1.0, T, 0.0);
  o.rate_limit = rate;
  const model::Vector4d x0(0.3, -0.2, 0.1, 0.0);
  const SimulationResult r = Simulate({&plant, &controller, nullptr, x0}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const auto [Phi, Gamma] = Zoh(arm.lin.sys.A, arm.lin.sys.B, T);
  model::Vector4d x = x0;
  Eigen::Vector2d u_previous = Eigen::Vector2d::Zero();
  double worst = 0.0, clamped = 0.0;
  const auto every = static_cast<Eigen::Index>(std::round(T / o.output_dt));
  for (Eigen::Index k = 0; k * every < r.t.size(); ++k) {
    worst = std::max(worst, (r.x.row(k * every).transpose() - x).cwiseAbs().maxCoeff());
    const Eigen::Vector2d free = -arm.K * x;
    const Eigen::Vector2d u = free.cwiseMax(u_previous - rate * T).cwiseMin(u_previous + rate * T);
    clamped = std::max(clamped, (free - u).cwiseAbs().maxCoeff());
    EXPECT_LT((r.u.row(k * every).transpose() - u).norm(), 1e-9 * (1.0 + u.norm())) << k;
    EXPECT_LE(((u - u_previous).cwiseAbs() - rate * T).maxCoeff(), 1e-12) << k;
    x = Phi * x + Gamma * u;
    u_previous = u;
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(clamped, 10.0);  // the limit did act
}

// Emulating a continuous controller by sampling it is first-order accurate: halving T halves
// the largest deviation from the continuous run (nonlinear arm, LQR).
TEST(SampledLoopTest, EmulationConvergesToTheContinuousLoopAtFirstOrder) {
  const Arm arm;
  const NonlinearPlant plant(arm.p);
  const StateFeedbackController controller(arm.K, model::Vector4d::Zero(), Eigen::Vector2d::Zero());
  const ClosedLoop loop{&plant, &controller, nullptr, model::Vector4d(0.4, 0.3, 0.0, 0.0)};
  SimulationOptions continuous;
  continuous.t_end = 2.0;
  continuous.output_dt = 4e-3;
  continuous.rel_tol = 1e-11;
  continuous.abs_tol = 1e-13;
  const SimulationResult reference = Simulate(loop, continuous);
  ASSERT_TRUE(reference.ok());
  std::vector<double> error;
  for (double T : {4e-3, 2e-3, 1e-3}) {
    SimulationOptions o = continuous;
    o.sampling = Sampling{T, 0.0, {}};
    const SimulationResult r = Simulate(loop, o);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.t.size(), reference.t.size());
    error.push_back((r.x - reference.x).cwiseAbs().maxCoeff());
  }
  for (size_t i = 1; i < error.size(); ++i) {
    const double rate = std::log2(error[i - 1] / error[i]);
    EXPECT_NEAR(rate, 1.0, 0.15) << "errors " << error[i - 1] << " -> " << error[i];
  }
}

TEST(SensorTest, QuantisesAnglesAndDifferencesThem) {
  SensorModel m;
  m.q_resolution = 0.01;
  m.velocity = VelocitySource::kDifference;
  Sensor sensor(m, 0.1);
  const model::Vector4d first = sensor.Measure(model::Vector4d(0.123, -0.456, 7.0, 8.0));
  EXPECT_DOUBLE_EQ(first(0), 0.12);
  EXPECT_DOUBLE_EQ(first(1), -0.46);
  EXPECT_EQ(first(2), 0.0);  // no previous sample
  EXPECT_EQ(first(3), 0.0);
  const model::Vector4d second = sensor.Measure(model::Vector4d(0.1449, -0.4349, 7.0, 8.0));
  EXPECT_NEAR(second(2), (0.14 - 0.12) / 0.1, 1e-12);
  EXPECT_NEAR(second(3), (-0.43 + 0.46) / 0.1, 1e-12);
}

TEST(SensorTest, NoiseIsReproducibleBySeedAndHasItsDeviation) {
  SensorModel m;
  m.noise_std = model::Vector4d(0.01, 0.02, 0.0, 0.5);
  const auto draws = [&](std::uint64_t seed) {
    m.seed = seed;
    Sensor sensor(m, 1e-3);
    Eigen::MatrixXd d(4000, 4);
    for (int k = 0; k < d.rows(); ++k) d.row(k) = sensor.Measure(model::Vector4d::Zero());
    return d;
  };
  const Eigen::MatrixXd a = draws(7), b = draws(7), c = draws(8);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 0.0);
  for (int i = 0; i < 4; ++i) {
    const double std_dev = std::sqrt(a.col(i).squaredNorm() / static_cast<double>(a.rows()));
    EXPECT_NEAR(std_dev, m.noise_std(i), 0.05 * m.noise_std(i) + 1e-15) << "state " << i;
  }
}

TEST(SampleClockTest, DelayedTorquesArriveBetweenSamples) {
  SampleClock clock(Sampling{0.1, 0.03, {}});
  std::vector<std::pair<double, bool>> instants;
  for (int i = 0; i < 5; ++i) {
    instants.emplace_back(clock.next(), clock.next_is_sample());
    clock.Fire(Eigen::Vector2d::Constant(static_cast<double>(i + 1)));
  }
  ASSERT_EQ(instants.size(), 5u);
  EXPECT_DOUBLE_EQ(instants[0].first, 0.0);
  EXPECT_TRUE(instants[0].second);
  EXPECT_DOUBLE_EQ(instants[1].first, 0.03);
  EXPECT_FALSE(instants[1].second);
  EXPECT_DOUBLE_EQ(instants[2].first, 0.1);
  EXPECT_TRUE(instants[2].second);
  EXPECT_DOUBLE_EQ(instants[3].first, 0.13);
  // The torque computed at the sample at 0.1 (third Fire) has arrived at 0.13.
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Constant(3.0));
}

TEST(SampleClockTest, ADelayOfOnePeriodAppliesEachTorqueAtTheNextSample) {
  SampleClock clock(Sampling{0.1, 0.1, {}});
  clock.Fire(Eigen::Vector2d::Constant(1.0));  // sample 0
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(clock.next(), 0.1);
  EXPECT_TRUE(clock.next_is_sample());  // the arrival and the sample are one instant
  clock.Fire(Eigen::Vector2d::Constant(2.0));
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Constant(1.0));
  EXPECT_DOUBLE_EQ(clock.next(), 0.2);
}

// delay = "solve": each torque arrives when its sample's solve ends; a solve longer than the
// period is applied at the next sample and counted late.
TEST(SampleClockTest, TheSolveTimeIsEachSamplesDelay) {
  Sampling sampling{0.1, 0.0, {}};
  sampling.delay_is_solve_time = true;
  SampleClock clock(sampling);
  clock.Fire(Eigen::Vector2d::Constant(1.0), 0.004);  // sample 0, solved in 4 ms
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Zero());
  EXPECT_DOUBLE_EQ(clock.next(), 0.004);
  EXPECT_FALSE(clock.next_is_sample());
  clock.Fire(std::nullopt);  // its arrival
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Constant(1.0));
  EXPECT_DOUBLE_EQ(clock.next(), 0.1);
  clock.Fire(Eigen::Vector2d::Constant(2.0), 0.25);  // sample 1, longer than the period
  EXPECT_EQ(clock.late_samples(), 1);
  EXPECT_DOUBLE_EQ(clock.next(), 0.2);  // arrives with the next sample
  EXPECT_TRUE(clock.next_is_sample());
  clock.Fire(Eigen::Vector2d::Constant(3.0), 0.0);  // sample 2, at once
  EXPECT_EQ(clock.applied(), Eigen::Vector2d::Constant(3.0));
  EXPECT_EQ(clock.late_samples(), 1);
  // A fixed delay with the solve time is refused by the options' check.
  SimulationOptions o;
  o.sampling = sampling;
  o.sampling->delay = 0.01;
  ASSERT_TRUE(o.Check().has_value());
  EXPECT_EQ(o.Check()->field, "delay");
}

TEST(SampledLoopTest, OptionsOutOfRangeNameTheirField) {
  SimulationOptions o;
  o.sampling = Sampling{0.01, 0.02, {}};
  ASSERT_TRUE(o.Check().has_value());
  EXPECT_EQ(o.Check()->field, "delay");
  o.sampling = Sampling{-1.0, 0.0, {}};
  EXPECT_EQ(o.Check()->field, "sample_time");
  o.sampling = Sampling{0.01, 0.0, {}};
  o.sampling->sensor.velocity = VelocitySource::kDifference;
  o.sampling->sensor.noise_std = model::Vector4d(0, 0, 0.1, 0);
  EXPECT_EQ(o.Check()->field, "sensor.noise_std");
  o.sampling->sensor.noise_std.setZero();
  o.sampling->sensor.q_resolution = -1.0;
  EXPECT_EQ(o.Check()->field, "sensor.q_resolution");
}

}  // namespace
}  // namespace armctl::sim
