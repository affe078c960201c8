#include "armctl/control/nmpc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::control {

namespace {

constexpr double kUnlimited = std::numeric_limits<double>::infinity();
constexpr double kMaxSubstep = 2.5e-3;  // s: RK4's step within a sample

using Matrix42d = Eigen::Matrix<double, 4, 2>;

// The augmented right-hand side of RK4 on (x, Sx, Su): f, A Sx, A Su + B at the held torque.
struct Stage {
  Eigen::Vector4d dx;
  Eigen::Matrix4d dSx;
  Matrix42d dSu;
};

// The horizon as an index (the controller's sizes are products of it).
Eigen::Index Horizon(const NmpcResult& d) { return d.horizon; }

Stage Derivative(const model::ArmParameters& arm, const Eigen::Vector4d& x,
                 const Eigen::Vector2d& u, const Eigen::Matrix4d& Sx, const Matrix42d& Su) {
  const model::DynamicsJacobian J = model::ForwardDynamicsJacobian(arm, x, u);
  return {model::ForwardDynamics(arm, x, u), J.A * Sx, J.A * Su + J.B};
}

}  // namespace

NmpcResult DesignNmpc(const model::ArmParameters& arm, const Eigen::Vector4d& x_target,
                      const Eigen::Vector2d& u_target, const Eigen::MatrixXd& A_zoh,
                      const Eigen::MatrixXd& B_zoh, double sample_time,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const MpcOptions& options) {
  if (Q.rows() != 4 || Q.cols() != 4 || R.rows() != 2 || R.cols() != 2 || A_zoh.rows() != 4 ||
      A_zoh.cols() != 4 || B_zoh.rows() != 4 || B_zoh.cols() != 2) {
    throw std::invalid_argument("DesignNmpc: the 2-link arm's shapes (Q 4 x 4, R 2 x 2)");
  }
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    throw std::invalid_argument("sample_time: must be > 0");
  }
  // The limits and the terminal cost as the linear MPC has them (its checks and messages).
  const MpcResult linear = DesignMpc(A_zoh, B_zoh, Q, R, x_target, u_target, options);
  NmpcResult r;
  r.status = linear.status;
  r.message = linear.message;
  r.arm = arm;
  r.sample_time = sample_time;
  r.horizon = options.horizon;
  r.substeps = std::max(1, static_cast<int>(std::ceil(sample_time / kMaxSubstep - 1e-9)));
  r.x_target = x_target;
  r.u_target = u_target;
  r.Q = Q;
  r.R = R;
  if (options.torque_limit) r.torque_limit = Eigen::Vector2d(*options.torque_limit);
  if (options.state_box) r.state_box = Eigen::Vector4d(*options.state_box);
  r.w = 2.0 * options.soft_penalty;
  r.max_iterations = options.max_iterations;
  r.tolerance = options.tolerance;
  if (!linear.ok()) return r;
  r.P = linear.P;
  r.riccati_residual = linear.riccati_residual;
  r.K = linear.K;
  r.closed_loop_poles = linear.closed_loop_poles;
  return r;
}

ShootingInterval Shoot(const NmpcResult& d, const Eigen::Vector4d& x, const Eigen::Vector2d& u) {
  // RK4 on the state and its sensitivities together: the exact derivative of the RK4 map.
  const double h = d.sample_time / d.substeps;
  Eigen::Vector4d xs = x;
  Eigen::Matrix4d Sx = Eigen::Matrix4d::Identity();
  Matrix42d Su = Matrix42d::Zero();
  for (int s = 0; s < d.substeps; ++s) {
    const Stage k1 = Derivative(d.arm, xs, u, Sx, Su);
    const Stage k2 =
        Derivative(d.arm, xs + 0.5 * h * k1.dx, u, Sx + 0.5 * h * k1.dSx, Su + 0.5 * h * k1.dSu);
    const Stage k3 =
        Derivative(d.arm, xs + 0.5 * h * k2.dx, u, Sx + 0.5 * h * k2.dSx, Su + 0.5 * h * k2.dSu);
    const Stage k4 = Derivative(d.arm, xs + h * k3.dx, u, Sx + h * k3.dSx, Su + h * k3.dSu);
    xs += (h / 6.0) * (k1.dx + 2.0 * k2.dx + 2.0 * k3.dx + k4.dx);
    Sx += (h / 6.0) * (k1.dSx + 2.0 * k2.dSx + 2.0 * k3.dSx + k4.dSx);
    Su += (h / 6.0) * (k1.dSu + 2.0 * k2.dSu + 2.0 * k3.dSu + k4.dSu);
  }
  return {xs, Sx, Su};
}

NmpcController::NmpcController(const NmpcResult& design)
    : design_(&design),
      N_(design.horizon),
      xbar_(static_cast<size_t>(design.horizon) + 1, Eigen::Vector4d::Zero()),
      ubar_(static_cast<size_t>(design.horizon), Eigen::Vector2d::Zero()),
      intervals_(static_cast<size_t>(design.horizon)),
      Gamma_(Eigen::MatrixXd::Zero(4 * Horizon(design), 2 * Horizon(design))),
      e_(4 * Horizon(design)),
      WGamma_(4 * Horizon(design), 2 * Horizon(design)),
      H_(2 * Horizon(design), 2 * Horizon(design)),
      G_(design.state_box ? 8 * Horizon(design) : 0, 2 * Horizon(design)),
      c_(2 * Horizon(design)),
      h_(design.state_box ? 8 * Horizon(design) : 0),
      lo_(2 * Horizon(design)),
      hi_(2 * Horizon(design)),
      dU_(2 * Horizon(design)),
      residual_(4 * Horizon(design)),
      dX_(4 * Horizon(design)),
      work_(
          armctl_qp_work_doubles(2 * Horizon(design), design.state_box ? 8 * Horizon(design) : 0)),
      iwork_(armctl_qp_work_ints(2 * Horizon(design))) {
  problem_.n = static_cast<int>(2 * N_);
  problem_.m = static_cast<int>(G_.rows());
  problem_.H = H_.data();
  problem_.G = G_.rows() > 0 ? G_.data() : nullptr;
  problem_.w = design.w;
  problem_.lo = lo_.data();
  problem_.hi = hi_.data();
  problem_.max_iterations = design.max_iterations;
  problem_.tolerance = design.tolerance;
}

void NmpcController::Restart() {
  started_ = false;
  counts_ = {};
}

void NmpcController::Initialise(const Eigen::Vector4d& x) {
  for (auto& xk : xbar_) xk = x;
  for (auto& uk : ubar_) uk = design_->u_target;
}

void NmpcController::Shift() {
  for (Eigen::Index k = 0; k < N_; ++k)
    xbar_[static_cast<size_t>(k)] = xbar_[static_cast<size_t>(k) + 1];
  for (Eigen::Index k = 0; k + 1 < N_; ++k) {
    ubar_[static_cast<size_t>(k)] = ubar_[static_cast<size_t>(k) + 1];
  }
}

// The Gauss-Newton QP about the trajectory: the intervals and their sensitivities, the
// condensed prediction dX = e + Gamma dU, the cost's Hessian and gradient, the bounds and the
// soft rows.
void NmpcController::Condense(const Eigen::Vector4d& x) {
  const NmpcResult& d = *design_;
  for (Eigen::Index k = 0; k < N_; ++k) {
    intervals_[static_cast<size_t>(k)] =
        Shoot(d, xbar_[static_cast<size_t>(k)], ubar_[static_cast<size_t>(k)]);
  }
  // The free response with the defects: e_{k+1} = A_k e_k + F_k - xbar_{k+1}, e_0 = x - xbar_0.
  Eigen::Vector4d e = x - xbar_[0];
  for (Eigen::Index k = 0; k < N_; ++k) {
    const ShootingInterval& s = intervals_[static_cast<size_t>(k)];
    e = s.A * e + (s.x_next - xbar_[static_cast<size_t>(k) + 1]);
    e_.segment<4>(4 * k) = e;
  }
  // Gamma's block (k, j): B_j at k = j, A_k times the block above for k > j.
  Gamma_.setZero();
  for (Eigen::Index j = 0; j < N_; ++j) {
    Gamma_.block<4, 2>(4 * j, 2 * j) = intervals_[static_cast<size_t>(j)].B;
    for (Eigen::Index k = j + 1; k < N_; ++k) {
      Gamma_.block<4, 2>(4 * k, 2 * j).noalias() =
          intervals_[static_cast<size_t>(k)].A * Gamma_.block<4, 2>(4 * (k - 1), 2 * j);
    }
  }
  // H = 2 (Gamma' W Gamma + Rbar), c = 2 Gamma' W (Xbar + e - X*) + 2 Rbar (Ubar - U*).
  Eigen::VectorXd& residual = residual_;
  for (Eigen::Index k = 0; k < N_; ++k) {
    const Eigen::Matrix4d& W = k + 1 < N_ ? d.Q : d.P;
    WGamma_.middleRows<4>(4 * k).noalias() = W * Gamma_.middleRows<4>(4 * k);
    residual.segment<4>(4 * k) =
        W * (xbar_[static_cast<size_t>(k) + 1] + e_.segment<4>(4 * k) - d.x_target);
  }
  H_.noalias() = 2.0 * Gamma_.transpose() * WGamma_;
  c_.noalias() = 2.0 * Gamma_.transpose() * residual;
  for (Eigen::Index k = 0; k < N_; ++k) {
    H_.block<2, 2>(2 * k, 2 * k) += 2.0 * d.R;
    c_.segment<2>(2 * k) += 2.0 * d.R * (ubar_[static_cast<size_t>(k)] - d.u_target);
  }
  // Symmetric to the last bit, in place (no temporary).
  for (Eigen::Index i = 0; i < H_.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < H_.cols(); ++j) {
      const double mean = 0.5 * (H_(i, j) + H_(j, i));
      H_(i, j) = mean;
      H_(j, i) = mean;
    }
  }
  // The torque bounds about the trajectory's torques.
  for (Eigen::Index k = 0; k < N_; ++k) {
    const Eigen::Vector2d& u = ubar_[static_cast<size_t>(k)];
    for (int i = 0; i < 2; ++i) {
      lo_(2 * k + i) = d.torque_limit ? -(*d.torque_limit)(i)-u(i) : -kUnlimited;
      hi_(2 * k + i) = d.torque_limit ? (*d.torque_limit)(i)-u(i) : kUnlimited;
    }
  }
  // The soft box about the prediction at dU = 0: Gamma dU <= b - xpred, -Gamma dU <= b + xpred.
  if (d.state_box) {
    const Eigen::Index rows = 4 * N_;
    G_.topRows(rows) = Gamma_;
    G_.bottomRows(rows) = -Gamma_;
    for (Eigen::Index k = 0; k < N_; ++k) {
      const Eigen::Vector4d prediction = xbar_[static_cast<size_t>(k) + 1] + e_.segment<4>(4 * k);
      h_.segment<4>(4 * k) = *d.state_box - prediction;
      h_.segment<4>(rows + 4 * k) = *d.state_box + prediction;
    }
  }
}

Eigen::Vector2d NmpcController::Step(const Eigen::Vector4d& x, armctl_qp_report* report) {
  const auto t0 = std::chrono::steady_clock::now();
  // A state that is not finite: no iteration on it (it would poison the trajectory); the torque
  // that holds the target, within the limits, and a fresh start at the next sample.
  if (!x.allFinite()) {
    started_ = false;
    const armctl_qp_report invalid{ARMCTL_QP_INVALID_INPUT, 0, 0, 0, 0.0, NAN};
    counts_.Add(invalid, 0.0);
    if (report != nullptr) *report = invalid;
    Eigen::Vector2d u = design_->u_target;
    if (design_->torque_limit)
      u = u.cwiseMax(-*design_->torque_limit).cwiseMin(*design_->torque_limit);
    return u;
  }
  // The trajectory: the previous sample's shifted, or the measured state held at the start.
  if (started_) {
    Shift();
  } else {
    Initialise(x);
  }
  started_ = true;
  Condense(x);
  // One QP, from no correction.
  dU_.setZero();
  armctl_qp_report r;
  armctl_qp_solve(&problem_, c_.data(), h_.size() > 0 ? h_.data() : nullptr, dU_.data(),
                  work_.data(), iwork_.data(), &r);
  // The full step on the trajectory: its torques and the states the QP predicts.
  Eigen::VectorXd& dX = dX_;
  dX = e_;
  dX.noalias() += Gamma_ * dU_;
  xbar_[0] = x;
  for (Eigen::Index k = 0; k < N_; ++k) {
    ubar_[static_cast<size_t>(k)] += dU_.segment<2>(2 * k);
    xbar_[static_cast<size_t>(k) + 1] += dX.segment<4>(4 * k);
  }
  Eigen::Vector2d u = ubar_[0];
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  counts_.Add(r, seconds);
  if (report != nullptr) *report = r;
  return u;
}

}  // namespace armctl::control
