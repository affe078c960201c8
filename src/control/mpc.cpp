#include "armctl/control/mpc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::control {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void RequireShapes(const Eigen::Ref<const Eigen::MatrixXd>& A,
                   const Eigen::Ref<const Eigen::MatrixXd>& B,
                   const Eigen::Ref<const Eigen::MatrixXd>& Q,
                   const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::VectorXd& x0,
                   const Eigen::VectorXd& u0, const MpcOptions& o) {
  const Eigen::Index nx = A.rows();
  const Eigen::Index nu = B.cols();
  if (A.cols() != nx || B.rows() != nx || Q.rows() != nx || Q.cols() != nx || R.rows() != nu ||
      R.cols() != nu || x0.size() != nx || u0.size() != nu || nu == 0) {
    throw std::invalid_argument("DesignMpc: A, B, Q, R, x0 and u0 do not match in size");
  }
  if (!A.allFinite() || !B.allFinite() || !Q.allFinite() || !R.allFinite() || !x0.allFinite() ||
      !u0.allFinite()) {
    throw std::invalid_argument("DesignMpc: the model, weights and operating point must be finite");
  }
  if (o.horizon < 1 || o.horizon > 1000) {
    throw std::invalid_argument(fmt::format("horizon: must be in [1, 1000] (got {})", o.horizon));
  }
  if (o.torque_limit && (o.torque_limit->size() != nu || !(o.torque_limit->array() > 0.0).all() ||
                         !o.torque_limit->allFinite())) {
    throw std::invalid_argument("torque_limit: one finite limit > 0 per joint");
  }
  if (o.state_box && (o.state_box->size() != nx || !(o.state_box->array() > 0.0).all() ||
                      !o.state_box->allFinite())) {
    throw std::invalid_argument("state_box: one finite bound > 0 per state");
  }
  if (!(o.soft_penalty >= 0.0) || !std::isfinite(o.soft_penalty) ||
      (o.state_box && !(o.soft_penalty > 0.0))) {
    throw std::invalid_argument(
        "soft_penalty: must be finite, > 0 with a state_box (the price of its violation)");
  }
  if (!(o.tolerance < 1.0)) throw std::invalid_argument("tolerance: must be in (0, 1)");
  if (o.max_iterations < 1 || !(o.tolerance > 0.0)) {
    throw std::invalid_argument("max_iterations >= 1 and tolerance > 0 are required");
  }
}

// The prediction X = Phi dx_0 + Gamma U over the horizon: Phi's block k is A^(k+1), Gamma's
// block (k, j) is A^(k-j) B for j <= k.
void Predict(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, int N, Eigen::MatrixXd* Phi,
             Eigen::MatrixXd* Gamma) {
  const Eigen::Index nx = A.rows();
  const Eigen::Index nu = B.cols();
  *Phi = Eigen::MatrixXd::Zero(N * nx, nx);
  *Gamma = Eigen::MatrixXd::Zero(N * nx, N * nu);
  Eigen::MatrixXd power = A;   // A^(k+1)
  Eigen::MatrixXd column = B;  // A^k B
  for (int k = 0; k < N; ++k) {
    Phi->middleRows(k * nx, nx) = power;
    for (int j = 0; j + k < N; ++j) Gamma->block((j + k) * nx, j * nu, nx, nu) = column;
    power = A * power;
    column = A * column;
  }
}

// The condensed cost: H = 2 (Gamma' Qbar Gamma + Rbar), F = 2 Gamma' Qbar Phi.
void Condense(const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gamma, MpcResult* r) {
  const Eigen::Index nx = r->A.rows();
  const Eigen::Index nu = r->B.cols();
  const int N = r->horizon;
  Eigen::MatrixXd QGamma(Gamma.rows(), Gamma.cols());
  Eigen::MatrixXd QPhi(Phi.rows(), Phi.cols());
  for (int k = 0; k < N; ++k) {
    const Eigen::MatrixXd& W = k + 1 < N ? r->Q : r->P;
    QGamma.middleRows(k * nx, nx).noalias() = W * Gamma.middleRows(k * nx, nx);
    QPhi.middleRows(k * nx, nx).noalias() = W * Phi.middleRows(k * nx, nx);
  }
  r->H.noalias() = 2.0 * Gamma.transpose() * QGamma;
  for (int k = 0; k < N; ++k) r->H.block(k * nu, k * nu, nu, nu) += 2.0 * r->R;
  r->H = 0.5 * (r->H + r->H.transpose()).eval();
  r->F.noalias() = 2.0 * Gamma.transpose() * QPhi;
}

// The bounds on U from the torque limit: -limit - u0 <= du_k <= limit - u0.
void Bounds(const MpcOptions& o, MpcResult* r) {
  const Eigen::Index nu = r->B.cols();
  r->lo = Eigen::VectorXd::Constant(r->horizon * nu, -kInfinity);
  r->hi = Eigen::VectorXd::Constant(r->horizon * nu, kInfinity);
  if (!o.torque_limit) return;
  for (int k = 0; k < r->horizon; ++k) {
    r->lo.segment(k * nu, nu) = -*o.torque_limit - r->u0;
    r->hi.segment(k * nu, nu) = *o.torque_limit - r->u0;
  }
}

// The soft rows of the state box b: Gamma U <= b - x0 - Phi dx_0 and -Gamma U <= b + x0 + Phi dx_0.
void SoftRows(const MpcOptions& o, const Eigen::MatrixXd& Phi, const Eigen::MatrixXd& Gamma,
              MpcResult* r) {
  const Eigen::Index rows = Gamma.rows();
  if (!o.state_box) {
    r->G.resize(0, Gamma.cols());
    r->h0.resize(0);
    r->S.resize(0, Phi.cols());
    return;
  }
  r->G.resize(2 * rows, Gamma.cols());
  r->G << Gamma, -Gamma;
  r->S.resize(2 * rows, Phi.cols());
  r->S << -Phi, Phi;
  const Eigen::VectorXd b = o.state_box->replicate(r->horizon, 1);
  const Eigen::VectorXd x0 = r->x0.replicate(r->horizon, 1);
  r->h0.resize(2 * rows);
  r->h0 << b - x0, b + x0;
  r->w = 2.0 * o.soft_penalty;
}

// The operating point must be holdable: its torque within the limit, its state in the box.
std::optional<std::string> OperatingPointOutside(const MpcOptions& o, const MpcResult& r) {
  if (o.torque_limit) {
    for (Eigen::Index i = 0; i < r.u0.size(); ++i) {
      if (std::abs(r.u0(i)) >= (*o.torque_limit)(i)) {
        return fmt::format(
            "the operating point needs {:.6g} N m at joint {}, at or beyond its "
            "torque limit {:.6g}",
            r.u0(i), i + 1, (*o.torque_limit)(i));
      }
    }
  }
  if (o.state_box) {
    for (Eigen::Index i = 0; i < r.x0.size(); ++i) {
      if (std::abs(r.x0(i)) >= (*o.state_box)(i)) {
        return fmt::format(
            "the operating point's state {} = {:.6g} is on or outside the state box "
            "(+-{:.6g}): it must lie inside",
            i + 1, r.x0(i), (*o.state_box)(i));
      }
    }
  }
  return std::nullopt;
}

}  // namespace

const char* ToString(MpcStatus status) {
  switch (status) {
    case MpcStatus::kSuccess:
      return "success";
    case MpcStatus::kNoTerminalCost:
      return "no terminal cost";
    case MpcStatus::kNotConvex:
      return "ill-conditioned";
    case MpcStatus::kInfeasibleOperatingPoint:
      return "infeasible operating point";
  }
  return "?";
}

MpcResult DesignMpc(const Eigen::Ref<const Eigen::MatrixXd>& A,
                    const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>& Q,
                    const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::VectorXd& x0,
                    const Eigen::VectorXd& u0, const MpcOptions& options) {
  RequireShapes(A, B, Q, R, x0, u0, options);
  MpcResult r;
  r.horizon = options.horizon;
  r.A = A;
  r.B = B;
  r.Q = Q;
  r.R = R;
  r.x0 = x0;
  r.u0 = u0;
  r.max_iterations = options.max_iterations;
  r.tolerance = options.tolerance;
  r.torque_limit = options.torque_limit;
  r.state_box = options.state_box;
  r.w = 2.0 * options.soft_penalty;

  // The terminal cost: the DARE's stabilising solution (its gain is the unconstrained law).
  const LqrResult lqr = DiscreteLqr(A, B, Q, R);
  if (!lqr.ok()) {
    r.status = MpcStatus::kNoTerminalCost;
    r.message = "the terminal cost's DARE: " + lqr.message;
    return r;
  }
  r.P = lqr.P;
  r.riccati_residual = lqr.relative_residual;
  if (auto why = OperatingPointOutside(options, r)) {
    r.status = MpcStatus::kInfeasibleOperatingPoint;
    r.message = *why;
    return r;
  }

  // The condensed problem.
  Eigen::MatrixXd Phi, Gamma;
  Predict(r.A, r.B, r.horizon, &Phi, &Gamma);
  Condense(Phi, Gamma, &r);
  Bounds(options, &r);
  SoftRows(options, Phi, Gamma, &r);

  // The unconstrained first move, -K dx_0: the first n rows of H^-1 F.
  // The condensed Hessian must be positive definite to working accuracy: its Cholesky factor's
  // diagonal spread squared (a lower bound of its condition number) below 1e14.
  const Eigen::LLT<Eigen::MatrixXd> llt(r.H);
  const Eigen::VectorXd diagonal = llt.matrixLLT().diagonal();
  const double spread = llt.info() == Eigen::Success ? diagonal.maxCoeff() / diagonal.minCoeff()
                                                     : std::numeric_limits<double>::infinity();
  if (!(spread * spread < 1e14)) {
    r.status = MpcStatus::kNotConvex;
    const std::string condition = std::isfinite(spread * spread)
                                      ? fmt::format("condition >= {:.2g}", spread * spread)
                                      : std::string("its Cholesky factorisation fails");
    r.message = fmt::format(
        "the condensed Hessian is not positive definite to working accuracy ({}): over {} "
        "samples the model's prediction grows beyond double precision (shorten horizon or "
        "sample_time, or weigh R up)",
        condition, r.horizon);
    return r;
  }
  r.K = llt.solve(r.F).topRows(B.cols());
  r.closed_loop_poles = Eigen::EigenSolver<Eigen::MatrixXd>(r.A - r.B * r.K, false).eigenvalues();
  r.status = MpcStatus::kSuccess;
  return r;
}

MpcController::MpcController(const MpcResult& design)
    : design_(&design),
      H_(design.H),
      G_(design.G),
      F_(design.F),
      S_(design.S),
      U_(Eigen::VectorXd::Zero(design.variables())),
      c_(design.variables()),
      h_(design.soft_rows()),
      dx_(design.A.rows()),
      work_(armctl_qp_work_doubles(design.variables(), design.soft_rows())),
      iwork_(armctl_qp_work_ints(design.variables())) {
  problem_.n = design.variables();
  problem_.m = design.soft_rows();
  problem_.H = H_.data();
  problem_.G = design.soft_rows() > 0 ? G_.data() : nullptr;
  problem_.w = design.w;
  problem_.lo = design.lo.data();
  problem_.hi = design.hi.data();
  problem_.max_iterations = design.max_iterations;
  problem_.tolerance = design.tolerance;
}

void MpcSolverReport::Add(const armctl_qp_report& r, double seconds) {
  ++steps;
  max_iterations = std::max(max_iterations, r.iterations);
  max_solve_seconds = std::max(max_solve_seconds, seconds);
  last_solve_seconds = seconds;
  steps_at_iteration_limit += r.status == ARMCTL_QP_ITERATION_LIMIT;
  steps_stalled += r.status == ARMCTL_QP_STALLED || r.status == ARMCTL_QP_NOT_CONVEX ||
                   r.status == ARMCTL_QP_INVALID_INPUT;
  steps_softened += r.violated_rows > 0;
}

void MpcController::Restart() {
  U_.setZero();
  warm_ = false;
  counts_ = {};
}

void MpcController::Step(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u,
                         armctl_qp_report* report) {
  const auto t0 = std::chrono::steady_clock::now();
  const MpcResult& d = *design_;
  const Eigen::Index nu = d.inputs();
  // The problem of this sample: its gradient term and the soft rows' bounds.
  // Each row's sum from the first column on, as the exported C forms it (mpc/control.c).
  dx_ = x - d.x0;
  const Eigen::Index nx = dx_.size();
  for (Eigen::Index i = 0; i < c_.size(); ++i) {
    double sum = F_(i, 0) * dx_(0);
    for (Eigen::Index j = 1; j < nx; ++j) sum = sum + F_(i, j) * dx_(j);
    c_(i) = sum;
  }
  for (Eigen::Index i = 0; i < h_.size(); ++i) {
    double sum = S_(i, 0) * dx_(0);
    for (Eigen::Index j = 1; j < nx; ++j) sum = sum + S_(i, j) * dx_(j);
    h_(i) = d.h0(i) + sum;
  }
  // The warm start: the previous plan shifted by one move, the last move zero.
  if (warm_) {
    const Eigen::Index tail = U_.size() - nu;
    for (Eigen::Index i = 0; i < tail; ++i) U_(i) = U_(i + nu);
    U_.tail(nu).setZero();
  }
  // u0 + du_0 (the C's order: u0[i] + z[i]).
  armctl_qp_report r;
  armctl_qp_solve(&problem_, c_.data(), d.soft_rows() > 0 ? h_.data() : nullptr, U_.data(),
                  work_.data(), iwork_.data(), &r);
  warm_ = true;
  for (Eigen::Index i = 0; i < nu; ++i) u(i) = d.u0(i) + U_(i);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // The run's counts.
  counts_.Add(r, seconds);
  if (report != nullptr) *report = r;
}

}  // namespace armctl::control
