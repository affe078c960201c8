// The terminal-set argument of control/mpc_terminal_set.hpp against its own premises and its
// promise, on the thesis arm's ZOH model: X_f touches its tightest limit and no other, is
// invariant under the DARE's law with the terminal cost decreasing by exactly the stage cost;
// inside it the MPC's plan is the LQR's (its cost dx' P dx); and from every sampled state whose
// plan costs at most N d + c_f, the MPC on the model keeps its plan's last state in X_f and its
// cost decreasing by at least the stage cost at every sample, to the operating point, including
// states whose plan meets a limit.

#include "armctl/control/mpc_terminal_set.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "armctl/control/mpc.hpp"
#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_parameters.hpp"

namespace armctl::control {
namespace {

// The thesis arm at 100 Hz under `limit`, linearised at q = `at` (away from upright its torque
// u0 holds gravity), with an optional soft state box (absolute: centred on 0, not on x0).
MpcResult ThesisArmMpc(const Eigen::Vector2d& limit, const std::optional<Eigen::Vector4d>& box,
                       const Eigen::Vector2d& at = Eigen::Vector2d::Zero()) {
  const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(model::ArmParameters{}, at);
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, 0.01);
  MpcOptions o;
  o.horizon = 20;
  o.torque_limit = limit;
  if (box) {
    o.state_box = *box;
    o.soft_penalty = 1e3;
  }
  o.max_iterations = 200;
  const Eigen::Vector4d q(100.0, 100.0, 1.0, 1.0);
  return DesignMpc(zoh.Ad, zoh.Bd, q.asDiagonal().toDenseMatrix(),
                   Eigen::Matrix2d::Identity() * 0.01, lin.x0, lin.u0, o);
}

const Eigen::Vector4d kSpeedBox(3.0, 3.0, 1.5, 1.5);

// The designs the argument is checked on: upright under the motors alone and with a soft speed
// box, and at q = [0.4, -0.3] (u0 = 19.6 and -1.0 N m) with a box on the angles whose centre is
// not x0 (the margins are b - |x0| and limit - |u0|).
struct Case {
  const char* name;
  MpcResult design;
};
std::vector<Case> Cases() {
  const Eigen::Vector2d motors(80.0, 15.0);
  std::vector<Case> cases;
  cases.push_back({"upright", ThesisArmMpc(motors, std::nullopt)});
  cases.push_back({"upright, speed box", ThesisArmMpc(motors, kSpeedBox)});
  cases.push_back(
      {"away from upright, angle box",
       ThesisArmMpc(motors, Eigen::Vector4d(0.6, 0.6, 3.0, 3.0), Eigen::Vector2d(0.4, -0.3))});
  return cases;
}

// Points of the boundary of {dx' P dx = level}: P^-1/2 times uniform directions.
std::vector<Eigen::VectorXd> OnTheBoundary(const Eigen::MatrixXd& P, double level, int count) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  std::vector<Eigen::VectorXd> points;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd z(P.rows());
    for (auto& v : z) v = normal(rng);
    // dx = L^-T z: dx' P dx = z' z; scaled to the level.
    const Eigen::VectorXd dx = llt.matrixU().solve(z);
    points.push_back(dx * std::sqrt(level / z.squaredNorm()));
  }
  return points;
}

TEST(MpcTerminalSetTest, TouchesItsTightestLimitAndIsInvariantUnderTheDaresLaw) {
  for (const auto& [name, d] : Cases()) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(d.ok()) << d.message;
    const MpcTerminalSet t = TerminalSetOf(d);
    ASSERT_TRUE(std::isfinite(t.level) && t.level > 0.0) << t.level;
    ASSERT_FALSE(t.limited_by.empty());
    // Every constraint row's largest value on X_f, sqrt(level c' P^-1 c), is within its margin,
    // and the tightest is on it.
    const Eigen::MatrixXd Pinv = d.P.inverse();
    double tightest = 0.0;
    for (int j = 0; j < 2; ++j) {
      const double reach = std::sqrt(t.level * d.K.row(j).dot(Pinv * d.K.row(j).transpose()));
      const double margin = (*d.torque_limit)(j)-std::abs(d.u0(j));
      EXPECT_LE(reach / margin, 1.0 + 1e-12) << "u" << j + 1;
      tightest = std::max(tightest, reach / margin);
    }
    for (int i = 0; d.state_box && i < 4; ++i) {
      const double margin = (*d.state_box)(i)-std::abs(d.x0(i));
      const double share = std::sqrt(t.level * Pinv(i, i)) / margin;
      EXPECT_LE(share, 1.0 + 1e-12) << "x" << i + 1;
      tightest = std::max(tightest, share);
    }
    EXPECT_NEAR(tightest, 1.0, 1e-12) << t.limited_by;
    // On 2000 boundary points: the law's torques within the limits, the states within the box,
    // and V_f's decrease exactly the stage cost (the DARE).
    const Eigen::MatrixXd Acl = d.A - d.B * d.K;
    for (const Eigen::VectorXd& dx : OnTheBoundary(d.P, t.level, 2000)) {
      const Eigen::VectorXd u = d.u0 - d.K * dx;
      EXPECT_TRUE((u.cwiseAbs().array() <= d.torque_limit->array() * (1.0 + 1e-12)).all())
          << u.transpose();
      if (d.state_box) {
        EXPECT_TRUE(((d.x0 + dx).cwiseAbs().array() <= d.state_box->array() + 1e-12).all())
            << (d.x0 + dx).transpose();
      }
      const Eigen::VectorXd next = Acl * dx;
      const double stage = dx.dot(d.Q * dx) + (d.K * dx).dot(d.R * (d.K * dx));
      EXPECT_NEAR(next.dot(d.P * next), dx.dot(d.P * dx) - stage, 1e-9 * t.level);
      EXPECT_GE(stage, t.stage_bound * (1.0 - 1e-9));
    }
    EXPECT_DOUBLE_EQ(t.certified_cost, d.horizon * t.stage_bound + t.level);
  }
}

// PlanCost rolls the model forward; the QP the solver sees is the condensed objective
// 1/2 U'HU + (F dx0)'U + 1/2 w sum max(0, G U - h)^2 (control/mpc.hpp), the same cost less a
// term of dx0 alone. On plans that break the box and the limits, their differences agree.
TEST(MpcTerminalSetTest, ThePlansCostIsTheCondensedObjective) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (const auto& [name, d] : Cases()) {
    SCOPED_TRACE(name);
    const auto condensed = [&](const Eigen::VectorXd& dx0, const Eigen::VectorXd& U) {
      double value = 0.5 * U.dot(d.H * U) + (d.F * dx0).dot(U);
      if (d.soft_rows() > 0) {
        const Eigen::VectorXd over = (d.G * U - d.h0 - d.S * dx0).cwiseMax(0.0);
        value += 0.5 * d.w * over.squaredNorm();
      }
      return value;
    };
    int violating = 0;
    for (int k = 0; k < 30; ++k) {
      const Eigen::Vector4d dx0(unit(rng), unit(rng), 4.0 * unit(rng), 4.0 * unit(rng));
      Eigen::VectorXd U(d.variables());
      for (auto& v : U) v = 60.0 * unit(rng);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d.variables());
      const double by_model = PlanCost(d, dx0, U) - PlanCost(d, dx0, zero);
      const double by_qp = condensed(dx0, U) - condensed(dx0, zero);
      EXPECT_NEAR(by_model, by_qp, 1e-9 * (std::abs(by_qp) + PlanCost(d, dx0, U)));
      if (d.soft_rows() > 0) violating += ((d.G * U - d.h0 - d.S * dx0).array() > 0.0).any();
    }
    if (d.soft_rows() > 0) {
      EXPECT_GE(violating, 25);  // the penalty is in the comparison
    }
  }
}

// Inside X_f the LQR's moves satisfy every limit over the whole horizon, so the QP's optimum is
// the LQR's plan and its cost the DARE's dx' P dx: PlanCost against the Riccati solution.
TEST(MpcTerminalSetTest, InsideTheTerminalSetThePlanIsTheLqrsAndCostsDxPDx) {
  const MpcResult d = ThesisArmMpc(Eigen::Vector2d(80.0, 15.0), kSpeedBox);
  ASSERT_TRUE(d.ok()) << d.message;
  const MpcTerminalSet t = TerminalSetOf(d);
  MpcController mpc(d);
  Eigen::VectorXd u(2);
  for (const Eigen::VectorXd& dx : OnTheBoundary(d.P, 0.99 * t.level, 50)) {
    mpc.Restart();
    armctl_qp_report report{};
    mpc.Step(d.x0 + dx, u, &report);
    ASSERT_EQ(report.status, ARMCTL_QP_SOLVED);
    EXPECT_NEAR(PlanCost(d, dx, mpc.plan()), dx.dot(d.P * dx), 1e-8 * t.level);
    EXPECT_LT((u - (d.u0 - d.K * dx)).norm(), 1e-6);
  }
}

TEST(MpcTerminalSetTest, WithoutLimitsEveryStateIsCertified) {
  MpcResult d = ThesisArmMpc(Eigen::Vector2d(80.0, 15.0), std::nullopt);
  d.torque_limit.reset();
  const MpcTerminalSet t = TerminalSetOf(d);
  EXPECT_TRUE(std::isinf(t.level));
  EXPECT_TRUE(t.limited_by.empty());
  EXPECT_TRUE(std::isinf(t.certified_cost));
  d.status = MpcStatus::kNoTerminalCost;
  EXPECT_THROW(TerminalSetOf(d), InternalError);  // a precondition
}

// The promise, on the model: from each sampled state whose plan costs at most N d + c_f, the
// closed loop of the model under the MPC keeps every plan's last state in X_f and the cost
// decreasing by at least the first stage, and reaches the operating point. The certified states
// reach beyond X_f, into states whose plan meets a limit (the MPC is not the LQR there).
TEST(MpcTerminalSetTest, FromEveryCertifiedStateTheModelsLoopKeepsThePromise) {
  for (const bool box : {false, true}) {
    SCOPED_TRACE(box ? "speed box" : "torques only");
    const MpcResult d =
        ThesisArmMpc(Eigen::Vector2d(80.0, 15.0), box ? std::optional(kSpeedBox) : std::nullopt);
    const MpcTerminalSet t = TerminalSetOf(d);
    MpcController mpc(d);
    // Starts on shells of the terminal cost from inside X_f to past N d + c_f (the certified
    // set lies in dx' P dx <= N d + c_f: the constrained plan costs at least the LQR's dx' P dx).
    // Half of the directions at random, half about the points of X_f extreme along each
    // constraint row c (P^-1 c, where the DARE's law first meets that row).
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> shell(0.9, 1.3);
    std::vector<Eigen::VectorXd> directions = OnTheBoundary(d.P, 1.0, 150);
    std::vector<Eigen::RowVectorXd> rows = {d.K.row(0), d.K.row(1)};
    for (int i = 0; box && i < 4; ++i) rows.emplace_back(Eigen::RowVectorXd::Unit(4, i));
    const Eigen::MatrixXd Pinv = d.P.inverse();
    for (size_t k = 75; k < directions.size(); ++k) {
      const Eigen::VectorXd extreme = Pinv * rows[k % rows.size()].transpose();
      const Eigen::VectorXd near =
          extreme / std::sqrt(extreme.dot(d.P * extreme)) + 0.2 * directions[k];
      directions[k] = near / std::sqrt(near.dot(d.P * near));
    }
    int certified = 0, constrained = 0, beyond_terminal = 0;
    Eigen::VectorXd u(2);
    for (int sample = 0; sample < 150; ++sample) {
      const Eigen::VectorXd start =
          directions[static_cast<size_t>(sample)] * std::sqrt(shell(rng) * t.certified_cost);
      mpc.Restart();
      mpc.Step(d.x0 + start, u);
      if (!(PlanCost(d, start, mpc.plan()) <= t.certified_cost)) continue;
      ++certified;
      beyond_terminal += start.dot(d.P * start) > t.level;
      // A plan that costs more than the LQR's has a limit active: the MPC is not the LQR there.
      constrained += PlanCost(d, start, mpc.plan()) > start.dot(d.P * start) * (1.0 + 1e-9);
      // The run of the model under the controller as it runs (warm-started, each solve to the
      // optimum), the cost of each sample's plan against the previous one's.
      Eigen::VectorXd dx = start;
      double cost = 0.0, stage = 0.0;
      mpc.Restart();
      for (int k = 0; k < 500 && dx.norm() > 1e-7; ++k) {
        armctl_qp_report report{};
        mpc.Step(d.x0 + dx, u, &report);
        ASSERT_EQ(report.status, ARMCTL_QP_SOLVED) << "sample " << sample << ", step " << k;
        const double now = PlanCost(d, dx, mpc.plan());
        ASSERT_LE(now, t.certified_cost * (1.0 + 1e-9)) << "sample " << sample << ", step " << k;
        if (k > 0) {
          ASSERT_LE(now, cost - stage + 1e-9 * (1.0 + cost))
              << "sample " << sample << ", step " << k;
        }
        Eigen::VectorXd last = dx;
        for (int j = 0; j < d.horizon; ++j) last = d.A * last + d.B * mpc.plan().segment(2 * j, 2);
        ASSERT_LE(last.dot(d.P * last), t.level * (1.0 + 1e-9)) << "sample " << sample;
        const Eigen::VectorXd du = u - d.u0;
        cost = now;
        stage = dx.dot(d.Q * dx) + du.dot(d.R * du);
        dx = d.A * dx + d.B * du;
      }
      EXPECT_LE(dx.norm(), 1e-7) << "sample " << sample;
    }
    RecordProperty(box ? "certified_box" : "certified", certified);
    EXPECT_GE(certified, 20);
    EXPECT_LT(certified, 150);  // the bound discriminates
    EXPECT_GE(beyond_terminal, 10);
    // Under the torques alone some certified plans saturate (about a quarter of 39); the box's
    // penalty grows past the certified cost before a plan meets it.
    EXPECT_GE(constrained, box ? 0 : 5);
  }
}

}  // namespace
}  // namespace armctl::control
