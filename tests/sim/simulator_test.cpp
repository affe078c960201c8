#include "armctl/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "armctl/control/lqr.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/sim/metrics.hpp"

namespace armctl::sim {
namespace {

using Eigen::MatrixXd;
constexpr double kPi = std::numbers::pi;

struct Thesis {
  model::ArmParameters p;
  linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, {0.0, 0.0});
  Eigen::Matrix<double, 2, 4> K_lqr1 =
      control::Lqr(lin.sys.A, lin.sys.B,
                   MatrixXd((1e9 * Eigen::Vector4d(1, 1, 1e-6, 1e-6)).asDiagonal()),
                   MatrixXd::Identity(2, 2))
          .K;
  Eigen::Matrix<double, 4, 2> L =
      control::LqrObserver(lin.sys.A, lin.sys.C, 1e6 * MatrixXd::Identity(4, 4),
                           MatrixXd::Identity(2, 2))
          .L;
  Eigen::Matrix<double, 2, 4> K_soft =
      control::Lqr(lin.sys.A, lin.sys.B, MatrixXd(Eigen::Vector4d(100, 100, 1, 1).asDiagonal()),
                   MatrixXd::Identity(2, 2))
          .K;
};

double Energy(const model::ArmParameters& p, const Eigen::RowVectorXd& x) {
  const model::Vector4d s = x.transpose();
  return model::KineticEnergy(p, s) + model::PotentialEnergy(p, s.head<2>());
}

TEST(SimulatorTest, UndampedNaturalResponseConservesEnergy) {
  model::ArmParameters p;
  p.d1 = p.d2 = 0.0;
  NonlinearPlant plant(p);
  const model::Vector4d x0(kPi / 2, kPi / 2, 0.0, 0.0);
  SimulationOptions o;
  o.t_end = 10.0;
  o.rel_tol = 1e-12;
  o.abs_tol = 1e-12;
  const SimulationResult r = Simulate({&plant, nullptr, nullptr, x0}, o);
  ASSERT_TRUE(r.ok()) << r.message;
  const double e0 = Energy(p, r.x.row(0));
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); ++k)
    worst = std::max(worst, std::abs(Energy(p, r.x.row(k)) - e0));
  // Relative to the energy that moves around (the kinetic energy's range), not to e0 alone.
  double ke_max = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    ke_max = std::max(ke_max, model::KineticEnergy(p, r.x.row(k).transpose()));
  }
  EXPECT_LT(worst / ke_max, 1e-8) << "max drift " << worst << " J, kinetic range " << ke_max;
}

TEST(SimulatorTest, AdaptiveAndFixedStepAgree) {
  model::ArmParameters p;
  NonlinearPlant plant(p);
  const model::Vector4d x0(0.1, 0.0, 0.0, 0.0);
  SimulationOptions a;
  a.t_end = 8.0;
  SimulationOptions b = a;
  b.integrator = Integrator::kRk4;
  b.dt = 1e-4;
  const SimulationResult ra = Simulate({&plant, nullptr, nullptr, x0}, a);
  const SimulationResult rb = Simulate({&plant, nullptr, nullptr, x0}, b);
  ASSERT_TRUE(ra.ok() && rb.ok());
  EXPECT_LT((ra.x - rb.x).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_EQ(ra.t.size(), 8001);
}

// The linear closed loop has the exact solution x(t) = exp((A - BK) t) x0.
TEST(SimulatorTest, LinearClosedLoopMatchesMatrixExponential) {
  const Thesis th;
  LinearPlant plant(th.lin);
  StateFeedbackController ctrl(th.K_soft, th.lin.x0, th.lin.u0);
  const model::Vector4d x0(0.3, -0.2, 0.5, 0.0);
  const SimulationResult r = Simulate({&plant, &ctrl, nullptr, x0}, SimulationOptions{});
  ASSERT_TRUE(r.ok());
  const MatrixXd Acl = th.lin.sys.A - th.lin.sys.B * th.K_soft;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); k += 50) {
    const Eigen::VectorXd exact = (Acl * r.t(k)).exp() * x0;
    worst = std::max(worst, (r.x.row(k).transpose() - exact).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-7);
}

// On the linear plant the estimation error obeys e' = (A - LC) e exactly.
TEST(SimulatorTest, ObserverErrorDecaysLikeItsPoles) {
  const Thesis th;
  LinearPlant plant(th.lin);
  StateFeedbackController ctrl(th.K_soft, th.lin.x0, th.lin.u0);
  LuenbergerObserver observer(th.lin, th.L);
  const model::Vector4d x0(0.3, -0.2, 0.0, 0.0);
  const model::Vector4d xhat0(0.0, 0.0, 0.4, -0.4);
  SimulationOptions o;
  o.t_end = 1.0;
  const SimulationResult r = Simulate({&plant, &ctrl, &observer, x0, xhat0}, o);
  ASSERT_TRUE(r.ok());
  const MatrixXd Aerr = th.lin.sys.A - th.L * th.lin.sys.C;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < r.t.size(); k += 25) {
    const Eigen::VectorXd exact = (Aerr * r.t(k)).exp() * (x0 - xhat0);
    worst =
        std::max(worst, ((r.x.row(k) - r.xhat.row(k)).transpose() - exact).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
}

// The thesis case: the velocity limit switches several times. The located switches make the
// adaptive run agree with a fine fixed-step run; smearing them did not (errors of 4 rad/s).
TEST(SimulatorTest, VelocityLimitIsExactAndNeverExceeded) {
  const Thesis th;
  NonlinearPlant plant(th.p);
  StateFeedbackController ctrl(th.K_lqr1, th.lin.x0, th.lin.u0);
  const model::Vector4d x0(kPi / 2, kPi / 2, 0.0, 0.0);
  SimulationOptions limited;
  limited.velocity_limit = Eigen::Vector2d(5.0, 6.0);  // per joint: an index swap shows
  SimulationOptions fine = limited;
  fine.integrator = Integrator::kRk4;
  fine.dt = 1e-5;
  const SimulationResult a = Simulate({&plant, &ctrl, nullptr, x0}, limited);
  const SimulationResult b = Simulate({&plant, &ctrl, nullptr, x0}, fine);
  const SimulationResult free_run = Simulate({&plant, &ctrl, nullptr, x0}, SimulationOptions{});
  ASSERT_TRUE(a.ok() && b.ok() && free_run.ok());
  for (const SimulationResult* r : {&a, &b}) {
    EXPECT_LE(r->x.col(2).cwiseAbs().maxCoeff(), 5.0);
    EXPECT_LE(r->x.col(3).cwiseAbs().maxCoeff(), 6.0);
  }
  EXPECT_GT(a.x.col(3).cwiseAbs().maxCoeff(), 5.5);  // joint 2 uses its own, larger limit
  EXPECT_GE(a.velocity_limit_switches, 3);
  EXPECT_LT((a.x - b.x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(a.time_at_velocity_limit(0), b.time_at_velocity_limit(0), 1e-6);
  EXPECT_GT(a.time_at_velocity_limit(1), 0.1);
  EXPECT_GT(free_run.x.rightCols(2).cwiseAbs().maxCoeff(), 10.0);  // the limit really acts
  EXPECT_GT((a.x - free_run.x).cwiseAbs().maxCoeff(), 1.0);
}

TEST(SimulatorTest, TorqueLimitIsRespected) {
  const Thesis th;
  NonlinearPlant plant(th.p);
  StateFeedbackController ctrl(th.K_lqr1, th.lin.x0, th.lin.u0);
  SimulationOptions o;
  o.torque_limit = Eigen::Vector2d(300.0, 80.0);
  o.t_end = 0.5;
  const SimulationResult r = Simulate({&plant, &ctrl, nullptr, model::Vector4d(0.2, 0.1, 0, 0)}, o);
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r.u.col(0).cwiseAbs().maxCoeff(), 300.0);
  EXPECT_LE(r.u.col(1).cwiseAbs().maxCoeff(), 80.0);
  EXPECT_NEAR(r.u.col(0).cwiseAbs().maxCoeff(), 300.0, 1e-9);  // it did saturate
}

TEST(SimulatorTest, UnstableRunEndsAsDiverged) {
  const Thesis th;
  LinearPlant plant(th.lin);  // upright, uncontrolled: eigenvalue 3.13
  SimulationOptions o;
  o.t_end = 100.0;
  o.output_dt = 0.01;
  const SimulationResult r =
      Simulate({&plant, nullptr, nullptr, model::Vector4d(0.01, 0, 0, 0)}, o);
  EXPECT_EQ(r.status, SimulationStatus::kDiverged);
  EXPECT_NE(r.message.find("diverged at t = "), std::string::npos) << r.message;
  EXPECT_LT(r.end_time, 10.0);
  EXPECT_TRUE(r.x.allFinite());
  // Positive feedback on the nonlinear arm: the state runs away and is caught as well.
  NonlinearPlant nl(th.p);
  StateFeedbackController wrong(-th.K_soft, th.lin.x0, th.lin.u0);
  SimulationOptions o2;
  o2.t_end = 50.0;
  o2.state_bound = 1e3;
  EXPECT_EQ(Simulate({&nl, &wrong, nullptr, model::Vector4d(0.01, 0, 0, 0)}, o2).status,
            SimulationStatus::kDiverged);
}

// A stepped plant with the input held over each physics step (what MuJoCo will be): as the
// step shrinks, the zero-order-hold run converges to the continuous-time one.
class SteppedArm final : public SteppedPlant {
 public:
  SteppedArm(const model::ArmParameters& p, double h) : p_(p), h_(h) {}
  std::string_view name() const override { return "stepped"; }
  double step_size() const override { return h_; }
  void Reset(const Vector4d& x0) override { x_ = x0; }
  bool Step(const Eigen::Vector2d& u, Vector4d* x, std::string*) override {
    const auto f = [&](const Vector4d& s) { return model::ForwardDynamics(p_, s, u); };
    const Vector4d k1 = f(x_), k2 = f(x_ + 0.5 * h_ * k1), k3 = f(x_ + 0.5 * h_ * k2),
                   k4 = f(x_ + h_ * k3);
    x_ += h_ / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    *x = x_;
    return true;
  }
  void SetVelocityLimit(std::optional<Eigen::Vector2d> v) override {
    if (v) throw std::logic_error("not used by these tests");
  }

 private:
  model::ArmParameters p_;
  double h_;
  Vector4d x_ = Vector4d::Zero();
};

TEST(SimulatorTest, SteppedPlantConvergesToContinuousTime) {
  const Thesis th;
  NonlinearPlant continuous(th.p);
  StateFeedbackController ctrl(th.K_soft, th.lin.x0, th.lin.u0);
  LuenbergerObserver observer(th.lin, th.L);
  const model::Vector4d x0(0.4, -0.3, 0, 0);
  SimulationOptions o;
  o.t_end = 1.0;
  const SimulationResult ref = Simulate({&continuous, &ctrl, &observer, x0}, o);
  double previous = 1e300;
  for (double h : {1e-3, 1e-4, 1e-5}) {
    SteppedArm stepped(th.p, h);
    const SimulationResult r = Simulate({&stepped, &ctrl, &observer, x0}, o);
    ASSERT_TRUE(r.ok()) << r.message;
    const double err = (r.x - ref.x).cwiseAbs().maxCoeff();
    EXPECT_LT(err, previous / 5.0) << "h = " << h;
    previous = err;
  }
  EXPECT_LT(previous, 1e-3);
}

TEST(SimulatorTest, OptionsAreValidatedByName) {
  NonlinearPlant plant{model::ArmParameters{}};
  const auto refuse = [&](SimulationOptions o, const char* field) {
    try {
      Simulate({&plant, nullptr, nullptr, model::Vector4d::Zero()}, o);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(field, 0), 0u) << e.what();
    }
  };
  SimulationOptions o;
  o.t_end = 0.0;
  refuse(o, "t_end");
  o = {};
  o.output_dt = -1;
  refuse(o, "output_dt");
  o = {};
  o.integrator = Integrator::kRk4;
  o.dt = 3e-4;
  refuse(o, "dt");
  o = {};
  o.velocity_limit = Eigen::Vector2d::Zero();
  refuse(o, "velocity_limit");
  o = {};
  o.torque_limit = Eigen::Vector2d(1.0, -1.0);
  refuse(o, "torque_limit");
}

}  // namespace
}  // namespace armctl::sim
