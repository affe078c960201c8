// The sampled linear loop: T* of a double integrator against its closed form (Jury's test),
// the one-period map against the sampled-data simulator (state feedback and with an
// observer), and the continuous limit of the spectral radius.

#include "armctl/linear/sampled_loop.hpp"

#include <gtest/gtest.h>

#include "armctl/control/lqr.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/limit_scan.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/observer.hpp"
#include "armctl/sim/plant.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::linear {
namespace {

using Eigen::MatrixXd;

// x'' = u, u = -k1 x - k2 v: the sampled characteristic polynomial is
// z^2 - (2 - k1 T^2 / 2 - k2 T) z + (1 - k2 T + k1 T^2 / 2), stable (Jury) for
// T < min(2 k2 / k1, 2 / k2) when k2^2 < 4 k1 (a0 > -1 holds for every T then).
TEST(SampledLoopTest, DoubleIntegratorMatchesJurysClosedForm) {
  for (const auto& [k1, k2] : {std::pair{4.0, 1.0}, std::pair{1.0, 1.5}, std::pair{10.0, 2.0}}) {
    SampledLoop loop{MatrixXd(2, 2), MatrixXd(2, 1), MatrixXd(1, 2), {}, {}, {}};
    loop.A << 0, 1, 0, 0;
    loop.B << 0, 1;
    loop.K << k1, k2;
    const double expected = std::min(2.0 * k2 / k1, 2.0 / k2);
    const MaxSampleTime r = FindMaxStableSampleTime(loop, 1e-4, 10.0, 40);
    ASSERT_TRUE(r.max_stable_sample_time.has_value());
    EXPECT_FALSE(r.stable_over_scan);
    EXPECT_NEAR(*r.max_stable_sample_time, expected, 2e-6 * expected) << k1 << ", " << k2;
    EXPECT_LT(SampledSpectralRadius(loop, 0.99 * expected, 0.0), 1.0);
    EXPECT_GT(SampledSpectralRadius(loop, 1.01 * expected, 0.0), 1.0);
  }
}

// The shared search: the limit and the first loss bracket the threshold to the tolerance, and
// the two ends of the grid are reported as such.
TEST(FindLimitTest, BracketsTheThresholdAndReportsTheEnds) {
  const auto below = [](double threshold) {
    return [threshold](double x) { return x < threshold; };
  };
  const auto identity = [](double x) { return x; };
  const auto r = FindLimit(0.01, 1.0, 9, 1e-6, identity, below(0.3));
  ASSERT_TRUE(r.limit && r.first_loss);
  EXPECT_LT(*r.limit, 0.3);
  EXPECT_GE(*r.first_loss, 0.3);
  EXPECT_LE(*r.first_loss - *r.limit, 1e-6 * *r.first_loss);
  EXPECT_EQ(r.scan.size(), 7u);  // the grid up to its first loss: 0.01, 0.0178, ..., 0.316
  const auto all = FindLimit(0.01, 1.0, 9, 1e-6, identity, below(2.0));
  EXPECT_TRUE(all.holds_over_scan);
  EXPECT_EQ(all.limit, 1.0);
  EXPECT_FALSE(all.first_loss.has_value());
  const auto none = FindLimit(0.01, 1.0, 9, 1e-6, identity, below(0.001));
  EXPECT_FALSE(none.limit.has_value());
  EXPECT_EQ(none.first_loss, 0.01);
}

struct Arm {
  model::ArmParameters p;
  ArmLinearization lin = LinearizeAtConfiguration(p, {0.0, 0.0});
  MatrixXd K =
      control::Lqr(lin.sys.A, lin.sys.B, MatrixXd(Eigen::Vector4d(100, 100, 1, 1).asDiagonal()),
                   MatrixXd::Identity(2, 2))
          .K;
  MatrixXd L = control::LqrObserver(lin.sys.A, lin.sys.C, 1e2 * MatrixXd::Identity(4, 4),
                                    MatrixXd::Identity(2, 2))
                   .L;
};

// The map's powers give the states the sampled-data simulator computes on the linear plant
// (two implementations of the same loop: matrix exponentials against RK4 between instants).
TEST(SampledLoopTest, OnePeriodMapAgreesWithTheSampledSimulator) {
  const Arm arm;
  const sim::LinearPlant plant(arm.lin);
  const sim::StateFeedbackController controller(arm.K, model::Vector4d::Zero(),
                                                Eigen::Vector2d::Zero());
  const sim::LuenbergerObserver observer(arm.lin, arm.L);
  const double T = 0.01;
  for (bool with_observer : {false, true}) {
    for (double delay : {0.0, 0.6 * T}) {
      SampledLoop loop{arm.lin.sys.A, arm.lin.sys.B, arm.K, {}, {}, {}};
      if (with_observer) {
        loop.C = arm.lin.sys.C;
        loop.L = arm.L;
      }
      const model::Vector4d x0(0.2, -0.1, 0.0, 0.3);
      sim::SimulationOptions o;
      o.t_end = 0.5;
      o.output_dt = T;
      o.integrator = sim::Integrator::kRk4;
      o.dt = T / 500.0;
      o.sampling = sim::Sampling{T, delay, {}};
      const sim::SimulationResult r = sim::Simulate(
          {&plant, &controller, with_observer ? &observer : nullptr, x0, model::Vector4d::Zero()},
          o);
      ASSERT_TRUE(r.ok()) << r.message;
      const MatrixXd M = SampledLoopMap(loop, T, delay);
      Eigen::VectorXd s = Eigen::VectorXd::Zero(M.rows());
      s.head(4) = x0;  // xhat_0 = 0, u_{-1} = 0
      for (Eigen::Index k = 0; k < r.t.size(); ++k) {
        EXPECT_LT((r.x.row(k).transpose() - s.head(4)).cwiseAbs().maxCoeff(), 1e-11)
            << "observer " << with_observer << ", delay " << delay << ", k " << k;
        if (with_observer) {
          EXPECT_LT((r.xhat.row(k).transpose() - s.segment(4, 4)).cwiseAbs().maxCoeff(), 1e-11);
        }
        s = M * s;
      }
    }
  }
}

// As T -> 0, rho(T) = exp(T max Re eig(A - B K)) + O(T^2).
TEST(SampledLoopTest, SpectralRadiusTendsToTheContinuousDecay) {
  const Arm arm;
  const SampledLoop loop{arm.lin.sys.A, arm.lin.sys.B, arm.K, {}, {}, {}};
  const double slowest = Eigen::EigenSolver<MatrixXd>(arm.lin.sys.A - arm.lin.sys.B * arm.K)
                             .eigenvalues()
                             .real()
                             .maxCoeff();
  for (double T : {1e-3, 1e-4}) {
    EXPECT_NEAR(std::log(SampledSpectralRadius(loop, T, 0.0)) / T, slowest,
                50.0 * T * std::abs(slowest) + 1e-9)
        << T;
  }
}

}  // namespace
}  // namespace armctl::linear
