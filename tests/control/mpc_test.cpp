// The MPC's quadratic program (control/box_qp.h) against an independent solver, a primal-dual
// interior-point method on the problem with explicit slacks written here, and the MPC design's
// properties: its unconstrained first move is the DARE's gain, its bounds are the torque limit.

#include "armctl/control/mpc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Sparse>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "armctl/control/lqr.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/urdf.hpp"
#include "support/random_chain.hpp"

namespace armctl::control {
namespace {

// ---- the independent solver ---------------------------------------------------------------

// min 1/2 y' P y + q' y subject to A y <= b, by a primal-dual path-following interior-point
// method (Nocedal & Wright 16.6, centring sigma = 0.1, fraction to the boundary 0.995). A is
// sparse: the bounds' rows are unit vectors.
Eigen::VectorXd InteriorPoint(const Eigen::MatrixXd& P, const Eigen::VectorXd& q,
                              const Eigen::SparseMatrix<double>& A, const Eigen::VectorXd& b) {
  const Eigen::Index n = P.rows();
  const Eigen::Index m = A.rows();
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd s = (b - A * y).cwiseMax(1.0);
  Eigen::VectorXd lambda = Eigen::VectorXd::Ones(m);
  for (int iteration = 0; iteration < 500; ++iteration) {
    const Eigen::VectorXd rd = P * y + q + A.transpose() * lambda;
    const Eigen::VectorXd rp = A * y + s - b;
    const double mu = s.dot(lambda) / static_cast<double>(m);
    if (rd.lpNorm<Eigen::Infinity>() < 1e-11 * (1.0 + q.lpNorm<Eigen::Infinity>()) &&
        rp.lpNorm<Eigen::Infinity>() < 1e-11 && mu < 1e-13) {
      break;
    }
    const Eigen::VectorXd rc = (s.array() * lambda.array() - 0.1 * mu).matrix();
    const Eigen::VectorXd D = lambda.cwiseQuotient(s);
    const Eigen::SparseMatrix<double> ADA = A.transpose() * D.asDiagonal() * A;
    const Eigen::MatrixXd M = P + Eigen::MatrixXd(ADA);
    const Eigen::VectorXd rhs = -rd - A.transpose() * (D.cwiseProduct(rp) - rc.cwiseQuotient(s));
    const Eigen::VectorXd dy = M.ldlt().solve(rhs);
    const Eigen::VectorXd dlambda = D.cwiseProduct(A * dy + rp) - rc.cwiseQuotient(s);
    const Eigen::VectorXd ds = -(rc + s.cwiseProduct(dlambda)).cwiseQuotient(lambda);
    double alpha = 1.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (ds(i) < 0.0) alpha = std::min(alpha, -0.995 * s(i) / ds(i));
      if (dlambda(i) < 0.0) alpha = std::min(alpha, -0.995 * lambda(i) / dlambda(i));
    }
    y += alpha * dy;
    s += alpha * ds;
    lambda += alpha * dlambda;
  }
  return y;
}

// The MPC's QP written with explicit slacks: y = [U; sigma], cost 1/2 U'HU + c'U + 1/2 w
// |sigma|^2, rows G U - sigma <= h and the finite bounds of U.
Eigen::VectorXd ReferenceSolve(const MpcResult& d, const Eigen::VectorXd& c,
                               const Eigen::VectorXd& h) {
  const Eigen::Index n = d.variables();
  const Eigen::Index m = d.soft_rows();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n + m, n + m);
  P.topLeftCorner(n, n) = d.H;
  P.bottomRightCorner(m, m) = d.w * Eigen::MatrixXd::Identity(m, m);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(n + m);
  q.head(n) = c;
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> bounds;
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto row = static_cast<Eigen::Index>(bounds.size());
    for (Eigen::Index j = 0; j < n; ++j) entries.emplace_back(row, j, d.G(i, j));
    entries.emplace_back(row, n + i, -1.0);
    bounds.push_back(h(i));
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isfinite(d.hi(i))) {
      entries.emplace_back(static_cast<Eigen::Index>(bounds.size()), i, 1.0);
      bounds.push_back(d.hi(i));
    }
    if (std::isfinite(d.lo(i))) {
      entries.emplace_back(static_cast<Eigen::Index>(bounds.size()), i, -1.0);
      bounds.push_back(-d.lo(i));
    }
  }
  Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(bounds.size()), n + m);
  A.setFromTriplets(entries.begin(), entries.end());
  const Eigen::VectorXd b =
      Eigen::Map<const Eigen::VectorXd>(bounds.data(), static_cast<Eigen::Index>(bounds.size()));
  return InteriorPoint(P, q, A, b).head(n);
}

// ---- the problems ---------------------------------------------------------------------------

// The thesis arm (Table 2.2) upright, at 100 Hz, with 80 and 15 N m motors.
MpcResult DesignOnThesisArm(int horizon, bool state_box, double T = 0.01) {
  const model::ArmParameters arm;
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(arm, Eigen::Vector2d::Zero());
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, T);
  MpcOptions o;
  o.horizon = horizon;
  o.torque_limit = Eigen::Vector2d(80.0, 15.0);
  if (state_box) {
    o.state_box = Eigen::Vector4d(1.0, 1.0, 2.0, 2.0);
    o.soft_penalty = 1e3;
  }
  o.max_iterations = 100;  // a cold start with the box can take 40 (a run's warm starts, a few)
  const Eigen::Vector4d q(100.0, 100.0, 1.0, 1.0);
  const Eigen::Vector2d r(0.01, 0.01);
  return DesignMpc(zoh.Ad, zoh.Bd, q.asDiagonal().toDenseMatrix(), r.asDiagonal().toDenseMatrix(),
                   lin.x0, lin.u0, o);
}

// States about upright, within +-[1.2, 1.2, 3, 3].
std::vector<Eigen::VectorXd> SampledStates(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Vector4d span(1.2, 1.2, 3.0, 3.0);
  std::vector<Eigen::VectorXd> states;
  for (int i = 0; i < count; ++i) {
    Eigen::Vector4d x;
    for (int j = 0; j < 4; ++j) x(j) = span(j) * unit(rng);
    states.emplace_back(x);
  }
  return states;
}

struct Solved {
  Eigen::VectorXd U;
  armctl_qp_report report;
};

Solved SolveAt(const MpcResult& d, const Eigen::VectorXd& x, Eigen::VectorXd start) {
  const Eigen::VectorXd dx = x - d.x0;
  const Eigen::VectorXd c = d.F * dx;
  const Eigen::VectorXd h =
      d.soft_rows() > 0 ? Eigen::VectorXd(d.h0 + d.S * dx) : Eigen::VectorXd();
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H = d.H, G = d.G;
  armctl_qp_problem p{
      d.variables(), d.soft_rows(), H.data(),    d.soft_rows() > 0 ? G.data() : nullptr,
      d.w,           d.lo.data(),   d.hi.data(), d.max_iterations,
      d.tolerance};
  std::vector<double> work(armctl_qp_work_doubles(p.n, p.m));
  std::vector<int> iwork(armctl_qp_work_ints(p.n));
  Solved out{std::move(start), {}};
  armctl_qp_solve(&p, c.data(), d.soft_rows() > 0 ? h.data() : nullptr, out.U.data(), work.data(),
                  iwork.data(), &out.report);
  return out;
}

// ---- the tests --------------------------------------------------------------------------------

// At 100 sampled states, with and without the soft state box, the projected Newton solution
// equals the interior-point solution of the slack formulation to 1e-6 (relative to its size),
// reports solved, and saturates: the sample spans states where the limits bind.
TEST(BoxQpTest, EqualsAnInteriorPointSolverAtSampledStates) {
  for (const bool box : {false, true}) {
    const MpcResult d = DesignOnThesisArm(20, box);
    ASSERT_TRUE(d.ok()) << d.message;
    int saturated = 0, softened = 0;
    double worst = 0.0;
    for (const Eigen::VectorXd& x : SampledStates(100, box ? 7 : 3)) {
      const Solved s = SolveAt(d, x, Eigen::VectorXd::Zero(d.variables()));
      ASSERT_EQ(s.report.status, ARMCTL_QP_SOLVED) << "box " << box << " x " << x.transpose();
      const Eigen::VectorXd dx = x - d.x0;
      const Eigen::VectorXd h =
          d.soft_rows() > 0 ? Eigen::VectorXd(d.h0 + d.S * dx) : Eigen::VectorXd();
      const Eigen::VectorXd reference = ReferenceSolve(d, d.F * dx, h);
      const double error =
          (s.U - reference).lpNorm<Eigen::Infinity>() / (1.0 + reference.lpNorm<Eigen::Infinity>());
      worst = std::max(worst, error);
      EXPECT_LT(error, 1e-6) << "box " << box << " x " << x.transpose();
      EXPECT_TRUE((s.U.array() >= d.lo.array()).all() && (s.U.array() <= d.hi.array()).all());
      saturated += s.report.active_bounds > 0;
      softened += s.report.violated_rows > 0;
    }
    EXPECT_GT(saturated, 50) << "the sample should reach the torque limits";
    if (box) {
      EXPECT_GT(softened, 10) << "the sample should leave the state box";
    }
    char text[64];
    std::snprintf(text, sizeof text, "%.3g (%d of 100 saturated, %d softened)", worst, saturated,
                  softened);
    RecordProperty(box ? "worst_error_box" : "worst_error", text);
  }
}

// Without active limits the MPC's first move is the DARE's: the terminal cost P is the
// infinite horizon's cost-to-go, so K equals DiscreteLqr's gain at every horizon.
TEST(MpcDesignTest, UnconstrainedFirstMoveIsTheDiscreteLqr) {
  for (const int N : {1, 5, 20}) {
    const MpcResult d = DesignOnThesisArm(N, false);
    ASSERT_TRUE(d.ok()) << d.message;
    const LqrResult lqr = DiscreteLqr(d.A, d.B, d.Q, d.R);
    ASSERT_TRUE(lqr.ok());
    EXPECT_LT((d.K - lqr.K).norm() / lqr.K.norm(), 1e-9) << "N = " << N;
    // A state near the target: no bound binds and the solve returns -K dx exactly.
    Eigen::VectorXd x = d.x0;
    x(0) += 1e-3;
    x(3) -= 2e-3;
    const Solved s = SolveAt(d, x, Eigen::VectorXd::Zero(d.variables()));
    EXPECT_EQ(s.report.active_bounds, 0);
    EXPECT_LT((s.U.head(2) + d.K * (x - d.x0)).norm(), 1e-9 * (d.K * (x - d.x0)).norm());
  }
}

// The bounds are the torque limit about the operating torque, and a horizon's shape is nN.
TEST(MpcDesignTest, BoundsAreTheTorqueLimitAboutTheOperatingTorque) {
  const MpcResult d = DesignOnThesisArm(7, true);
  ASSERT_TRUE(d.ok());
  ASSERT_EQ(d.variables(), 14);
  ASSERT_EQ(d.soft_rows(), 2 * 4 * 7);
  for (int k = 0; k < 7; ++k) {
    EXPECT_DOUBLE_EQ(d.u0(0) + d.hi(2 * k), 80.0);
    EXPECT_DOUBLE_EQ(d.u0(1) + d.lo(2 * k + 1), -15.0);
  }
  // The prediction: G's upper rows times U plus the free response equal the simulated states.
  const Eigen::VectorXd U = Eigen::VectorXd::LinSpaced(14, -3.0, 4.0);
  Eigen::VectorXd dx = Eigen::Vector4d(0.2, -0.1, 0.5, 0.3);
  const Eigen::VectorXd dx0 = dx;
  for (int k = 0; k < 7; ++k) {
    dx = d.A * dx + d.B * U.segment(2 * k, 2);
    // Upper rows: G U - h <= 0 reads x_k <= b; so G_k U - (h0 + S dx0)_k = x_k - b.
    const Eigen::VectorXd upper =
        d.G.middleRows(4 * k, 4) * U - (d.h0 + d.S * dx0).segment(4 * k, 4);
    EXPECT_LT((upper - (d.x0 + dx - Eigen::Vector4d(1.0, 1.0, 2.0, 2.0))).norm(), 1e-10);
  }
}

// A warm start changes the work, not the answer; an iteration budget that runs out says so
// and still returns torques within the limits.
TEST(BoxQpTest, WarmStartAndIterationLimitAreHonest) {
  MpcResult d = DesignOnThesisArm(20, true);
  ASSERT_TRUE(d.ok());
  const Eigen::Vector4d x(1.1, -0.9, 2.0, 0.0);
  const Solved cold = SolveAt(d, x, Eigen::VectorXd::Zero(d.variables()));
  ASSERT_EQ(cold.report.status, ARMCTL_QP_SOLVED);
  const Solved warm = SolveAt(d, x, cold.U + 0.01 * Eigen::VectorXd::Ones(d.variables()));
  ASSERT_EQ(warm.report.status, ARMCTL_QP_SOLVED);
  EXPECT_LT((warm.U - cold.U).lpNorm<Eigen::Infinity>(), 1e-8);
  EXPECT_LT(warm.report.iterations, cold.report.iterations);
  d.max_iterations = 1;
  const Solved limited = SolveAt(d, x, Eigen::VectorXd::Zero(d.variables()));
  EXPECT_EQ(limited.report.status, ARMCTL_QP_ITERATION_LIMIT);
  EXPECT_TRUE((limited.U.array() >= d.lo.array()).all() &&
              (limited.U.array() <= d.hi.array()).all());
}

// An indefinite Hessian is refused, not "solved".
// Ill-conditioned box QPs (condition 1e8, random rotations, bounds and costs, some bounds
// infinite): every solve ends solved, within a few iterations per variable, its projected
// gradient at the rounding such a Hessian allows. Rounding alone keeps some faces' gradients
// above the 1e-10 tolerance: those are optimal to working precision, not an iteration limit.
TEST(BoxQpTest, IllConditionedBoxesAreSolvedToWorkingPrecision) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 7;
    Eigen::MatrixXd A(n, n);
    for (Eigen::Index i = 0; i < A.size(); ++i) A.data()[i] = unit(rng);
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
    Eigen::VectorXd lambda(n);
    for (int k = 0; k < n; ++k) lambda(k) = std::pow(1e8, -static_cast<double>(k) / (n - 1));
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H =
        Q * lambda.asDiagonal() * Q.transpose();
    Eigen::VectorXd c(n), lo(n), hi(n), z = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      c(i) = unit(rng);
      lo(i) = trial % 3 == 0 ? -std::numeric_limits<double>::infinity() : -std::abs(unit(rng));
      hi(i) = trial % 3 == 0 ? std::numeric_limits<double>::infinity() : std::abs(unit(rng));
    }
    armctl_qp_problem p{n, 0, H.data(), nullptr, 0.0, lo.data(), hi.data(), 1000, 1e-10};
    std::vector<double> work(armctl_qp_work_doubles(n, 0));
    std::vector<int> iwork(armctl_qp_work_ints(n));
    armctl_qp_report r;
    armctl_qp_solve(&p, c.data(), nullptr, z.data(), work.data(), iwork.data(), &r);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << ", n " << n);
    EXPECT_EQ(r.status, ARMCTL_QP_SOLVED) << "after " << r.iterations << " iterations";
    EXPECT_LE(r.iterations, 4 * n + 4);
    const Eigen::VectorXd g = H * z + c;
    EXPECT_LE(r.projected_gradient,
              1e-6 * (c.lpNorm<Eigen::Infinity>() + g.lpNorm<Eigen::Infinity>()));
  }
}

TEST(BoxQpTest, IndefiniteHessianIsNotConvex) {
  const double H[4] = {1.0, 2.0, 2.0, 1.0};
  const double lo[2] = {-1.0, -1.0}, hi[2] = {1.0, 1.0}, c[2] = {0.1, 0.0};
  armctl_qp_problem p{2, 0, H, nullptr, 0.0, lo, hi, 10, 1e-10};
  double z[2] = {0.0, 0.0};
  std::vector<double> work(armctl_qp_work_doubles(2, 0));
  std::vector<int> iwork(armctl_qp_work_ints(2));
  armctl_qp_report r;
  EXPECT_EQ(armctl_qp_solve(&p, c, nullptr, z, work.data(), iwork.data(), &r),
            ARMCTL_QP_NOT_CONVEX);
}

// The operating point's torque beyond the limit is a design status, not a QP without a
// feasible point.
TEST(MpcDesignTest, OperatingTorqueBeyondTheLimitIsRefused) {
  const model::ArmParameters arm;
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(arm, Eigen::Vector2d(1.5, 0.0));
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, 0.01);
  MpcOptions o;
  o.torque_limit = Eigen::Vector2d(5.0, 5.0);
  const MpcResult d = DesignMpc(zoh.Ad, zoh.Bd, Eigen::MatrixXd::Identity(4, 4),
                                Eigen::MatrixXd::Identity(2, 2), lin.x0, lin.u0, o);
  EXPECT_EQ(d.status, MpcStatus::kInfeasibleOperatingPoint);
  EXPECT_NE(d.message.find("joint 1"), std::string::npos) << d.message;
}

// The controller: torques within the limit, a run's counts, and a restart that forgets.
TEST(MpcControllerTest, StepsWithinTheLimitAndCountsItsSolves) {
  const MpcResult d = DesignOnThesisArm(20, false);
  ASSERT_TRUE(d.ok());
  MpcController mpc(d);
  Eigen::VectorXd x = Eigen::Vector4d(1.0, -1.0, 0.0, 0.0);
  Eigen::VectorXd u(2);
  for (int k = 0; k < 300; ++k) {
    mpc.Step(x, u);
    ASSERT_LE(std::abs(u(0)), 80.0 * (1.0 + 1e-15));
    ASSERT_LE(std::abs(u(1)), 15.0 * (1.0 + 1e-15));
    x = d.x0 + d.A * (x - d.x0) + d.B * (u - d.u0);  // the linear model itself
  }
  EXPECT_LT((x - d.x0).norm(), 1e-3);
  EXPECT_EQ(mpc.solver_report().steps, 300);
  EXPECT_EQ(mpc.solver_report().steps_at_iteration_limit, 0);
  EXPECT_GE(mpc.solver_report().max_iterations, 1);
  mpc.Restart();
  EXPECT_EQ(mpc.solver_report().steps, 0);
}

}  // namespace
}  // namespace armctl::control

namespace armctl::control {
namespace {

NmpcResult NmpcOnThesisArm(int horizon, double T = 0.01) {
  const model::ArmParameters arm;
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(arm, Eigen::Vector2d::Zero());
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, T);
  MpcOptions o;
  o.horizon = horizon;
  o.torque_limit = Eigen::Vector2d(80.0, 15.0);
  const Eigen::Vector4d q(100.0, 100.0, 1.0, 1.0);
  const Eigen::Vector2d r(0.01, 0.01);
  return DesignNmpc(arm, lin.x0, lin.u0, zoh.Ad, zoh.Bd, T, q.asDiagonal().toDenseMatrix(),
                    r.asDiagonal().toDenseMatrix(), o);
}

// A period that is not a positive finite number is refused naming it, before any design (the
// linear MPC's checks would otherwise name its non-finite model instead).
TEST(NmpcTest, ABadSampleTimeIsRefusedByName) {
  const NmpcResult good = NmpcOnThesisArm(10);
  ASSERT_TRUE(good.ok()) << good.message;
  const model::ArmParameters arm;
  MpcOptions o;
  o.horizon = 10;
  for (const double T : {0.0, -0.01, std::nan(""), std::numeric_limits<double>::infinity()}) {
    try {
      DesignNmpc(arm, good.x_target, good.u_target, Eigen::MatrixXd::Constant(4, 4, std::nan("")),
                 Eigen::MatrixXd::Zero(4, 2), T, good.Q, good.R, o);
      ADD_FAILURE() << T << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "sample_time: must be > 0") << T;
    }
    const MpcResult linear = DesignOnThesisArm(10, false);
    EXPECT_THROW(AlongTheReference(linear, NmpcArm(arm), T), std::invalid_argument) << T;
  }
}

// The shooting's sensitivities are the derivatives of its RK4 map: central differences of
// Shoot itself agree to the differences' own error, away from the target.
TEST(NmpcTest, ShootingSensitivitiesAreTheMapsDerivatives) {
  const NmpcResult d = NmpcOnThesisArm(10);
  ASSERT_TRUE(d.ok()) << d.message;
  EXPECT_EQ(d.substeps, 4);
  const Eigen::Vector4d x(0.9, -1.3, 2.0, -1.5);
  const Eigen::Vector2d u(30.0, -4.0);
  const ShootingInterval s = Shoot(d, x, u);
  const double step = 1e-6;
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector4d e = step * Eigen::Vector4d::Unit(j);
    const Eigen::Vector4d column =
        (Shoot(d, x + e, u).x_next - Shoot(d, x - e, u).x_next) / (2 * step);
    EXPECT_LT((column - s.A.col(j)).norm(), 1e-7 * (1.0 + s.A.col(j).norm())) << "x" << j;
  }
  for (int j = 0; j < 2; ++j) {
    const Eigen::Vector2d e = step * Eigen::Vector2d::Unit(j);
    const Eigen::Vector4d column =
        (Shoot(d, x, u + e).x_next - Shoot(d, x, u - e).x_next) / (2 * step);
    EXPECT_LT((column - s.B.col(j)).norm(), 1e-7 * (1.0 + s.B.col(j).norm())) << "u" << j;
  }
  // And the interval is the arm's motion: a 100-step RK4 of the same sample agrees to 1e-7.
  Eigen::Vector4d fine = x;
  const double h = d.sample_time / 100;
  for (int k = 0; k < 100; ++k) {
    const auto f = [&](const Eigen::Vector4d& z) {
      return model::ForwardDynamics(std::get<model::ArmParameters>(d.arm), z, u);
    };
    const Eigen::Vector4d k1 = f(fine), k2 = f(fine + 0.5 * h * k1), k3 = f(fine + 0.5 * h * k2),
                          k4 = f(fine + h * k3);
    fine += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((fine - s.x_next).norm(), 1e-7);
}

// The NMPC of a serial chain (arms/*.urdf) about q0, at period T: Q 100 on the angles and 1 on the
// speeds, R 1e-4, the file's efforts as the torque limits.
NmpcResult NmpcOnChain(const char* urdf, const Eigen::VectorXd& q0, int horizon, double T) {
  const model::SerialChain chain = model::LoadUrdf(testing::ArmFile(urdf));
  model::ChainDynamics dynamics(chain);
  const linear::ArmLinearization lin =
      linear::AsArmLinearization(linear::LinearizeChain(dynamics, q0));
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, T);
  const Eigen::Index n = chain.dof();
  Eigen::VectorXd q(2 * n);
  q << Eigen::VectorXd::Constant(n, 100.0), Eigen::VectorXd::Constant(n, 1.0);
  MpcOptions o;
  o.horizon = horizon;
  Eigen::VectorXd effort(n);
  for (Eigen::Index i = 0; i < n; ++i)
    effort(i) = *chain.joints[static_cast<size_t>(i)].limits.effort;
  o.torque_limit = effort;
  return DesignNmpc(chain, lin.x0, lin.u0, zoh.Ad, zoh.Bd, T, q.asDiagonal().toDenseMatrix(),
                    1e-4 * Eigen::MatrixXd::Identity(n, n), o);
}

// On a chain, the shooting comes from the chain's own derivatives (recursive Newton-Euler):
// central differences of its map agree, as on the 2-link arm.
TEST(NmpcTest, OnAChainTheSensitivitiesAreTheMapsDerivatives) {
  const NmpcResult d = NmpcOnChain("planar3.urdf", Eigen::VectorXd::Zero(3), 10, 0.01);
  ASSERT_TRUE(d.ok()) << d.message;
  Eigen::VectorXd x(6), u(3);
  x << 0.4, -0.7, 0.9, 1.5, -2.0, 0.5;
  u << 3.0, -1.0, 0.5;
  const ShootingInterval s = Shoot(d, x, u);
  ASSERT_EQ(s.A.rows(), 6);
  ASSERT_EQ(s.B.cols(), 3);
  const double step = 1e-6;
  for (int j = 0; j < 6; ++j) {
    const Eigen::VectorXd e = step * Eigen::VectorXd::Unit(6, j);
    const Eigen::VectorXd column =
        (Shoot(d, x + e, u).x_next - Shoot(d, x - e, u).x_next) / (2 * step);
    EXPECT_LT((column - s.A.col(j)).norm(), 1e-7 * (1.0 + s.A.col(j).norm())) << "x" << j;
  }
  for (int j = 0; j < 3; ++j) {
    const Eigen::VectorXd e = step * Eigen::VectorXd::Unit(3, j);
    const Eigen::VectorXd column =
        (Shoot(d, x, u + e).x_next - Shoot(d, x, u - e).x_next) / (2 * step);
    EXPECT_LT((column - s.B.col(j)).norm(), 1e-7 * (1.0 + s.B.col(j).norm())) << "u" << j;
  }
}

// The thesis arm as a chain (arms/thesis_arm.urdf) and as the 2-link [plant]: two implementations
// of its dynamics (the chain's recursive algorithms, the closed form) give the same interval and
// sensitivities, and the same NMPC torques from the same start.
TEST(NmpcTest, TheThesisArmAsAChainIsTheTwoLinkArm) {
  const NmpcResult chain = NmpcOnChain("thesis_arm.urdf", Eigen::VectorXd::Zero(2), 20, 0.01);
  const NmpcResult plant = NmpcOnThesisArm(20);
  ASSERT_TRUE(chain.ok() && plant.ok());
  const Eigen::Vector4d x(0.9, -1.3, 2.0, -1.5);
  const Eigen::Vector2d u(30.0, -4.0);
  const ShootingInterval a = Shoot(chain, x, u);
  const ShootingInterval b = Shoot(plant, x, u);
  EXPECT_LT((a.x_next - b.x_next).norm(), 1e-10 * (1.0 + b.x_next.norm()));
  EXPECT_LT((a.A - b.A).norm(), 1e-9 * (1.0 + b.A.norm()));
  EXPECT_LT((a.B - b.B).norm(), 1e-9 * (1.0 + b.B.norm()));
}

// A 3-joint chain's NMPC brings it from 0.3 rad off on every joint to its target on its own
// model, every torque within the file's efforts.
TEST(NmpcTest, OnAChainItSettlesWithinTheEfforts) {
  const NmpcResult d = NmpcOnChain("planar3.urdf", Eigen::VectorXd::Zero(3), 20, 0.01);
  ASSERT_TRUE(d.ok()) << d.message;
  NmpcController nmpc(d);
  Eigen::VectorXd x = d.x_target;
  x.head(3).array() += 0.3;
  for (int k = 0; k < 400; ++k) {
    const Eigen::VectorXd u = nmpc.Step(x);
    ASSERT_EQ(u.size(), 3);
    for (int i = 0; i < 3; ++i) ASSERT_LE(std::abs(u(i)), (*d.torque_limit)(i) * (1 + 1e-15));
    x = Shoot(d, x, u).x_next;
  }
  EXPECT_LT((x - d.x_target).norm(), 1e-6);
  EXPECT_EQ(nmpc.solver_report().steps_at_iteration_limit, 0);
}

// Near the target the nonlinear model is its linearisation: once its trajectory has converged
// (a few samples), the NMPC's torque is the linear MPC's to second order in the distance.
TEST(NmpcTest, NearTheTargetItIsTheLinearMpc) {
  const NmpcResult nd = NmpcOnThesisArm(20);
  const MpcResult ld = DesignOnThesisArm(20, false);
  ASSERT_TRUE(nd.ok() && ld.ok());
  NmpcController nmpc(nd);
  MpcController mpc(ld);
  const Eigen::Vector4d x(2e-3, -1e-3, 0.0, 0.0);
  Eigen::Vector2d un;
  Eigen::VectorXd ul(2);
  for (int k = 0; k < 5; ++k) un = nmpc.Step(x);  // the same state: the iterations converge
  mpc.Step(x, ul);
  const double du = (ul - ld.u0).norm();
  EXPECT_LT((un - ul).norm(), 1e-2 * du) << "NMPC " << un.transpose() << " MPC " << ul.transpose();
}

// From a start far from upright the NMPC's torques stay within the limits and the arm (its own
// nonlinear model, integrated finely) settles on the target.
TEST(NmpcTest, SettlesWithinTheLimitsFromAFarStart) {
  const NmpcResult d = NmpcOnThesisArm(20);
  ASSERT_TRUE(d.ok());
  NmpcController nmpc(d);
  Eigen::Vector4d x(1.2, -1.2, 0.0, 0.0);
  for (int k = 0; k < 400; ++k) {
    const Eigen::Vector2d u = nmpc.Step(x);
    ASSERT_LE(std::abs(u(0)), 80.0 * (1 + 1e-15));
    ASSERT_LE(std::abs(u(1)), 15.0 * (1 + 1e-15));
    x = Shoot(d, x, u).x_next;
  }
  EXPECT_LT(x.norm(), 1e-6);
  EXPECT_EQ(nmpc.solver_report().steps, 400);
  EXPECT_EQ(nmpc.solver_report().steps_at_iteration_limit, 0);
}

}  // namespace
}  // namespace armctl::control

namespace armctl::control {
namespace {

// The cost's scale does not change its minimiser: the same weights times 1e-12 and 1e12 give the
// same moves at sampled states (the optimality test is in the gradient's own units; an absolute
// floor in it once stopped the scaled-down problem at its start, with zero torque: a hostile
// trial's R/Q = 1e10 did the same).
TEST(BoxQpTest, TheSolutionDoesNotDependOnTheCostsScale) {
  const model::ArmParameters arm;
  const linear::ArmLinearization lin =
      linear::LinearizeAtConfiguration(arm, Eigen::Vector2d::Zero());
  const linear::DiscreteModel zoh = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, 0.01);
  MpcOptions o;
  o.torque_limit = Eigen::Vector2d(80.0, 15.0);
  const Eigen::Matrix4d Q = Eigen::Vector4d(100.0, 100.0, 1.0, 1.0).asDiagonal();
  const Eigen::Matrix2d R = Eigen::Vector2d(0.01, 0.01).asDiagonal();
  const MpcResult unit = DesignMpc(zoh.Ad, zoh.Bd, Q, R, lin.x0, lin.u0, o);
  ASSERT_TRUE(unit.ok());
  for (const double scale : {1e-12, 1e12}) {
    const MpcResult scaled = DesignMpc(zoh.Ad, zoh.Bd, scale * Q, scale * R, lin.x0, lin.u0, o);
    ASSERT_TRUE(scaled.ok()) << scaled.message;
    for (const Eigen::VectorXd& x : SampledStates(30, 11)) {
      const Solved a = SolveAt(unit, x, Eigen::VectorXd::Zero(unit.variables()));
      const Solved b = SolveAt(scaled, x, Eigen::VectorXd::Zero(scaled.variables()));
      ASSERT_EQ(b.report.status, ARMCTL_QP_SOLVED);
      EXPECT_LT((a.U - b.U).lpNorm<Eigen::Infinity>(), 1e-8 * (1.0 + a.U.lpNorm<Eigen::Infinity>()))
          << "scale " << scale;
    }
  }
  // And a torque weight 1e12 times the state's: still the discrete LQR where no limit binds.
  const MpcResult heavy = DesignMpc(zoh.Ad, zoh.Bd, Q, 1e12 * R, lin.x0, lin.u0, o);
  ASSERT_TRUE(heavy.ok()) << heavy.message;
  const Eigen::Vector4d x(0.3, -0.3, 0.0, 0.0);
  const Solved s = SolveAt(heavy, x, Eigen::VectorXd::Zero(heavy.variables()));
  ASSERT_EQ(s.report.status, ARMCTL_QP_SOLVED);
  const Eigen::Vector2d lqr = -heavy.K * (x - heavy.x0);
  EXPECT_GT(lqr.norm(), 1.0);
  EXPECT_LT((s.U.head(2) - lqr).norm(), 1e-8 * lqr.norm());
}

// A reading that is not finite is refused, not "solved"; the controller keeps a finite plan.
TEST(BoxQpTest, InputsThatAreNotFiniteAreRefused) {
  const MpcResult d = DesignOnThesisArm(10, true);
  ASSERT_TRUE(d.ok());
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    Eigen::Vector4d x(0.3, bad, 0.0, 0.0);
    const Solved s = SolveAt(d, x, Eigen::VectorXd::Zero(d.variables()));
    EXPECT_EQ(s.report.status, ARMCTL_QP_INVALID_INPUT);
    EXPECT_TRUE(s.U.allFinite());
    MpcController mpc(d);
    Eigen::VectorXd u(2);
    armctl_qp_report r;
    mpc.Step(x, u, &r);
    EXPECT_EQ(r.status, ARMCTL_QP_INVALID_INPUT);
    EXPECT_TRUE(u.allFinite());
    EXPECT_EQ(mpc.solver_report().steps_stalled, 1);
  }
  const NmpcResult nd = NmpcOnThesisArm(10);
  NmpcController nmpc(nd);
  armctl_qp_report r;
  const Eigen::Vector2d u = nmpc.Step(Eigen::Vector4d(std::nan(""), 0, 0, 0), &r);
  EXPECT_EQ(r.status, ARMCTL_QP_INVALID_INPUT);
  EXPECT_TRUE(u.allFinite());
  // The next finite reading starts afresh and is solved.
  nmpc.Step(Eigen::Vector4d(0.1, 0.0, 0.0, 0.0), &r);
  EXPECT_EQ(r.status, ARMCTL_QP_SOLVED);
}

}  // namespace
}  // namespace armctl::control
