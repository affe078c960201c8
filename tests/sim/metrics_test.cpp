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
