#include "armctl/sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::sim {
namespace {

using Eigen::MatrixXd;

TEST(MetricsTest, SettlingTimeOfAnExponential) {
  const int n = 10001;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 10.0);
  const Eigen::VectorXd e = (-t.array()).exp();
  EXPECT_NEAR(*SettlingTime(t, e, 0.02), std::log(50.0), 1e-6);
  EXPECT_FALSE(SettlingTime(t, Eigen::VectorXd::Ones(n), 0.02).has_value() &&
               *SettlingTime(t, Eigen::VectorXd::Ones(n), 0.02) > 0.0);
  EXPECT_FALSE(SettlingTime(t, t, 0.02).has_value());  // still growing at the end
  EXPECT_EQ(*SettlingTime(t, Eigen::VectorXd::Zero(n), 0.02), 0.0);
}

TEST(MetricsTest, OvershootIaeAndEnergyOfKnownSignals) {
  // x1 = exp(-t) cos(2 pi t): overshoot past 0 is exp(-0.5) at t = 0.5 (100% start).
  SimulationResult r;
  const int n = 20001;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, 10.0);
  r.x = MatrixXd::Zero(n, 4);
  r.u = MatrixXd::Zero(n, 2);
  r.x.col(0) = (-r.t.array()).exp() * (2 * std::numbers::pi * r.t.array()).cos();
  r.x.col(1) = (-r.t.array()).exp();
  r.u.col(0).setConstant(2.0);
  const RunMetrics m = ComputeMetrics(r, model::Vector4d::Zero());
  // The peak of -exp(-t) cos(2 pi t) is slightly before t = 0.5.
  EXPECT_NEAR(*m.states[0].overshoot_percent, 100.0 * std::exp(-0.5), 1.0);
  EXPECT_NEAR(*m.states[1].overshoot_percent, 0.0, 1e-12);
  EXPECT_NEAR(m.states[1].iae, 1.0 - std::exp(-10.0), 1e-6);
  EXPECT_NEAR(m.states[1].ise, 0.5 * (1.0 - std::exp(-20.0)), 1e-6);
  EXPECT_NEAR(m.control_energy, 40.0, 1e-9);
  EXPECT_EQ(m.peak_torque(0), 2.0);
  EXPECT_FALSE(m.states[2].overshoot_percent.has_value());
}

// A start within the position band's floor of the target has no overshoot percentage: a rounding
// of 1e-19 rad off a reference's end would make any swing 1e19 %.
TEST(MetricsTest, NoOvershootOfAStartOnTheTarget) {
  SimulationResult r;
  const int n = 1001;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  r.x = MatrixXd::Zero(n, 4);
  r.u = MatrixXd::Zero(n, 2);
  r.x.col(0) = 0.1 * (2 * std::numbers::pi * r.t.array()).sin();
  r.x(0, 0) = -2.7e-19;
  r.x.col(1) = -2e-3 * (2 * std::numbers::pi * r.t.array()).cos();
  const RunMetrics m = ComputeMetrics(r, model::Vector4d::Zero());
  EXPECT_FALSE(m.states[0].overshoot_percent.has_value());
  // 2e-3 rad is beyond the 1e-3 rad floor: its swing to +2e-3 is 100 %.
  ASSERT_TRUE(m.states[1].overshoot_percent.has_value());
  EXPECT_NEAR(*m.states[1].overshoot_percent, 100.0, 1e-6);
}

// Settling on position where the velocity dominates ||x||: q1 = 0.1 exp(-5 t) while dq1 swings
// to 10 rad/s and back within 0.3 s. ||x|| is within 2 % of its peak (0.2) long before q1 is
// within 2 % of its initial error (0.002 rad, at t = ln(50) / 5); q2 = 0 throughout, inside its
// absolute band (1e-3 rad) from the start.
TEST(MetricsTest, PositionSettlingIsOfTheJointsNotOfTheStateNorm) {
  SimulationResult r;
  const int n = 4001;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, 2.0);
  r.x = MatrixXd::Zero(n, 4);
  r.u = MatrixXd::Zero(n, 2);
  r.x.col(0) = 0.1 * (-5.0 * r.t.array()).exp();
  for (int k = 0; k < n; ++k) {
    const double t = r.t(k);
    r.x(k, 2) = t < 0.3 ? 10.0 * std::sin(std::numbers::pi * t / 0.3) : 0.0;
  }
  const RunMetrics m = ComputeMetrics(r, model::Vector4d::Zero());
  ASSERT_TRUE(m.position_settling_time.has_value());
  EXPECT_NEAR(*m.position_settling_time, std::log(50.0) / 5.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.position_band(0), 0.002);
  EXPECT_DOUBLE_EQ(m.position_band(1), 1e-3);
  EXPECT_NEAR(m.final_position_error(0), 0.1 * std::exp(-10.0), 1e-15);
  // The thesis's measure says "settled" while q1 is still 0.03 rad from its target.
  ASSERT_TRUE(m.norm_settling_time.has_value());
  EXPECT_LT(*m.norm_settling_time, 0.31);
  EXPECT_GT(0.1 * std::exp(-5.0 * *m.norm_settling_time), 10 * 0.002);
}

// A start near the target (q1 off by 1e-4 rad) has the absolute band, 1e-3 rad: a transient of
// 4e-3 rad, q1 = 1e-4 + 4e-3 sin(pi t) over the first second, settles when it is back within the
// band, at t = 1 - asin(0.225) / pi. A joint still outside at the end does not settle.
TEST(MetricsTest, PositionSettlingNearTheTargetAndNever) {
  SimulationResult r;
  const int n = 20001;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, 2.0);
  r.x = MatrixXd::Zero(n, 4);
  r.u = MatrixXd::Zero(n, 2);
  for (int k = 0; k < n; ++k) {
    const double t = r.t(k);
    r.x(k, 0) = 1e-4 + (t < 1.0 ? 4e-3 * std::sin(std::numbers::pi * t) : 0.0);
  }
  const RunMetrics near = ComputeMetrics(r, model::Vector4d::Zero());
  EXPECT_DOUBLE_EQ(near.position_band(0), 1e-3);
  EXPECT_NEAR(*near.position_settling_time, 1.0 - std::asin(0.225) / std::numbers::pi, 1e-6);
  r.x.col(1).setConstant(0.3);  // q2 never moves from 0.3 rad off its target
  const RunMetrics never = ComputeMetrics(r, model::Vector4d::Zero());
  EXPECT_FALSE(never.position_settling_time.has_value());
  EXPECT_DOUBLE_EQ(never.final_position_error(1), 0.3);
}

// The validity box's exit: the first output time at which some |x_i| exceeds its bound, none
// when the run stays inside, and a start on the boundary is not yet outside.
TEST(MetricsTest, ValidityBoxExitIsTheFirstSampleOutside) {
  SimulationResult r;
  const int n = 1001;
  r.t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  r.x = MatrixXd::Zero(n, 4);
  r.u = MatrixXd::Zero(n, 2);
  r.x.col(1) = 0.5 + r.t.array();  // q2 = 0.5 + t: on the |q2| <= 0.5 boundary at t = 0
  MetricsOptions o;
  o.validity_box = model::Vector4d(0.5, 0.5, 3.5, 3.5);
  EXPECT_DOUBLE_EQ(*ComputeMetrics(r, model::Vector4d::Zero(), o).left_box_time, r.t(1));
  o.validity_box = model::Vector4d(0.5, 2.0, 3.5, 3.5);
  EXPECT_FALSE(ComputeMetrics(r, model::Vector4d::Zero(), o).left_box_time.has_value());
  o.validity_box = model::Vector4d(0.5, 1.25, 3.5, 3.5);
  EXPECT_NEAR(*ComputeMetrics(r, model::Vector4d::Zero(), o).left_box_time, 0.751, 1e-12);
  EXPECT_FALSE(ComputeMetrics(r, model::Vector4d::Zero()).left_box_time.has_value());
}

}  // namespace
}  // namespace armctl::sim
