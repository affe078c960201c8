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

int JointsOf(const NmpcArm& arm) {
  return std::holds_alternative<model::ArmParameters>(arm)
             ? 2
             : std::get<model::SerialChain>(arm).dof();
}

}  // namespace

HorizonReference HorizonReference::Hold(const Eigen::VectorXd& x_star,
                                        const Eigen::VectorXd& u_star, int horizon) {
  HorizonReference r;
  r.x.assign(static_cast<size_t>(horizon) + 1, x_star);
  r.u.assign(static_cast<size_t>(horizon), u_star);
  return r;
}

namespace {

void RequireSampleTime(double sample_time) {
  if (!(sample_time > 0.0) || !std::isfinite(sample_time)) {
    throw std::invalid_argument("sample_time: must be > 0");
  }
}

// The NMPC on `arm` of a linear MPC's design: its horizon, weights, terminal cost and limits.
NmpcResult OnArm(const MpcResult& linear, const NmpcArm& arm, double sample_time,
                 Linearisation linearisation) {
  NmpcResult r;
  r.status = linear.status;
  r.message = linear.message;
  r.arm = arm;
  r.sample_time = sample_time;
  r.horizon = linear.horizon;
  r.substeps = std::max(1, static_cast<int>(std::ceil(sample_time / kMaxSubstep - 1e-9)));
  r.x_target = linear.x0;
  r.u_target = linear.u0;
  r.Q = linear.Q;
  r.R = linear.R;
  r.torque_limit = linear.torque_limit;
  r.state_box = linear.state_box;
  r.w = linear.w;
  r.max_iterations = linear.max_iterations;
  r.tolerance = linear.tolerance;
  r.linearisation = linearisation;
  if (!linear.ok()) return r;
  r.P = linear.P;
  r.riccati_residual = linear.riccati_residual;
  r.K = linear.K;
  r.closed_loop_poles = linear.closed_loop_poles;
  return r;
}

}  // namespace

NmpcResult DesignNmpc(const NmpcArm& arm, const Eigen::VectorXd& x_target,
                      const Eigen::VectorXd& u_target, const Eigen::MatrixXd& A_zoh,
                      const Eigen::MatrixXd& B_zoh, double sample_time,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const MpcOptions& options) {
  const Eigen::Index n = JointsOf(arm);
  if (n < 1 || x_target.size() != 2 * n || u_target.size() != n || Q.rows() != 2 * n ||
      Q.cols() != 2 * n || R.rows() != n || R.cols() != n || A_zoh.rows() != 2 * n ||
      A_zoh.cols() != 2 * n || B_zoh.rows() != 2 * n || B_zoh.cols() != n) {
    throw std::invalid_argument(fmt::format(
        "DesignNmpc: the shapes of an arm of {} joints (x* and Q of {}, u* and R of {})", n, 2 * n,
        n));
  }
  RequireSampleTime(sample_time);
  // The limits and the terminal cost as the linear MPC has them (its checks and messages).
  return OnArm(DesignMpc(A_zoh, B_zoh, Q, R, x_target, u_target, options), arm, sample_time,
               Linearisation::kAlongThePlan);
}

NmpcResult AlongTheReference(const MpcResult& linear, const NmpcArm& arm, double sample_time) {
  const Eigen::Index n = JointsOf(arm);
  if (linear.x0.size() != 2 * n || linear.u0.size() != n) {
    throw std::invalid_argument(
        fmt::format("AlongTheReference: an MPC of {} joints on an arm of {}", linear.u0.size(), n));
  }
  RequireSampleTime(sample_time);
  return OnArm(linear, arm, sample_time, Linearisation::kAlongTheReference);
}

NmpcShooter::NmpcShooter(const NmpcResult& design) : design_(&design) {
  const Eigen::Index nx = design.states();
  const Eigen::Index nu = design.inputs();
  const Eigen::Index n = nx / 2;
  if (const auto* chain = std::get_if<model::SerialChain>(&design.arm)) chain_.emplace(*chain);
  q_.resize(n);
  qd_.resize(n);
  qdd_.resize(n);
  f_.resize(nx);
  xs_.resize(nx);
  xt_.resize(nx);
  A_ = Eigen::MatrixXd::Zero(nx, nx);
  B_ = Eigen::MatrixXd::Zero(nx, nu);
  Sx_.resize(nx, nx);
  Su_.resize(nx, nu);
  Sxt_.resize(nx, nx);
  Sut_.resize(nx, nu);
  for (Stage& k : k_) {
    k.dx.resize(nx);
    k.dSx.resize(nx, nx);
    k.dSu.resize(nx, nu);
  }
}

void NmpcShooter::Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& u) {
  if (!chain_) {
    const auto& arm = std::get<model::ArmParameters>(design_->arm);
    const model::Vector4d x4 = x;
    const Eigen::Vector2d u2 = u;
    const model::DynamicsJacobian J = model::ForwardDynamicsJacobian(arm, x4, u2);
    f_ = model::ForwardDynamics(arm, x4, u2);
    A_ = J.A;
    B_ = J.B;
    return;
  }
  // x = [q; qd]: f = [qd; qdd], A = [0 I; dqdd/dq dqdd/dqd], B = [0; dqdd/dtau].
  const Eigen::Index n = q_.size();
  q_ = x.head(n);
  qd_ = x.tail(n);
  chain_->ForwardDynamicsDerivatives(q_, qd_, u, qdd_, jacobians_);
  f_.head(n) = qd_;
  f_.tail(n) = qdd_;
  A_.topRightCorner(n, n).setIdentity();
  A_.bottomLeftCorner(n, n) = jacobians_.dqdd_dq;
  A_.bottomRightCorner(n, n) = jacobians_.dqdd_dqd;
  B_.bottomRows(n) = jacobians_.dqdd_dtau;
}

void NmpcShooter::Shoot(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u, ShootingInterval* out) {
  // RK4 on the state and its sensitivities together: the exact derivative of the RK4 map. Stage
  // i is the augmented right-hand side (f, A Sx, A Su + B) at the state of the stage before.
  const double h = design_->sample_time / design_->substeps;
  static constexpr double kAt[4] = {0.0, 0.5, 0.5, 1.0};
  static constexpr double kWeight[4] = {1.0, 2.0, 2.0, 1.0};
  xs_ = x;
  Sx_.setIdentity();
  Su_.setZero();
  for (int s = 0; s < design_->substeps; ++s) {
    for (int i = 0; i < 4; ++i) {
      if (i == 0) {
        xt_ = xs_;
        Sxt_ = Sx_;
        Sut_ = Su_;
      } else {
        const double a = kAt[i] * h;
        xt_ = xs_ + a * k_[i - 1].dx;
        Sxt_ = Sx_ + a * k_[i - 1].dSx;
        Sut_ = Su_ + a * k_[i - 1].dSu;
      }
      Evaluate(xt_, u);
      k_[i].dx = f_;
      k_[i].dSx.noalias() = A_ * Sxt_;
      k_[i].dSu.noalias() = A_ * Sut_;
      k_[i].dSu += B_;
    }
    for (int i = 0; i < 4; ++i) {
      const double b = kWeight[i] * h / 6.0;
      xs_ += b * k_[i].dx;
      Sx_ += b * k_[i].dSx;
      Su_ += b * k_[i].dSu;
    }
  }
  out->x_next = xs_;
  out->A = Sx_;
  out->B = Su_;
}

ShootingInterval Shoot(const NmpcResult& design, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& u) {
  NmpcShooter shooter(design);
  ShootingInterval out;
  shooter.Shoot(x, u, &out);
  return out;
}

NmpcController::NmpcController(const NmpcResult& design)
    : design_(&design),
      nx_(design.states()),
      nu_(design.inputs()),
      N_(design.horizon),
      shooter_(design),
      xbar_(static_cast<size_t>(design.horizon) + 1, Eigen::VectorXd::Zero(design.states())),
      ubar_(static_cast<size_t>(design.horizon), Eigen::VectorXd::Zero(design.inputs())),
      reference_(HorizonReference::Hold(design.x_target, design.u_target, design.horizon)),
      intervals_(static_cast<size_t>(design.horizon)),
      Gamma_(Eigen::MatrixXd::Zero(nx_ * N_, nu_ * N_)),
      e_(nx_ * N_),
      ek_(nx_),
      WGamma_(nx_ * N_, nu_ * N_),
      H_(nu_ * N_, nu_ * N_),
      G_(design.state_box ? 2 * nx_ * N_ : 0, nu_ * N_),
      c_(nu_ * N_),
      h_(design.state_box ? 2 * nx_ * N_ : 0),
      lo_(nu_ * N_),
      hi_(nu_ * N_),
      dU_(nu_ * N_),
      residual_(nx_ * N_),
      dX_(nx_ * N_),
      u_(nu_),
      work_(armctl_qp_work_doubles(static_cast<int>(nu_ * N_), static_cast<int>(G_.rows()))),
      iwork_(armctl_qp_work_ints(static_cast<int>(nu_ * N_))) {
  for (ShootingInterval& s : intervals_) {
    s.x_next.resize(nx_);
    s.A.resize(nx_, nx_);
    s.B.resize(nx_, nu_);
  }
  problem_.n = static_cast<int>(nu_ * N_);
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

void NmpcController::Follow(const HorizonReference& reference) {
  const auto fits = [](const std::vector<Eigen::VectorXd>& v, size_t count, Eigen::Index size) {
    return v.size() == count && std::all_of(v.begin(), v.end(), [size](const Eigen::VectorXd& e) {
             return e.size() == size && e.allFinite();
           });
  };
  const auto N = static_cast<size_t>(N_);
  if (!fits(reference.x, N + 1, nx_) || !fits(reference.u, N, nu_)) {
    throw std::invalid_argument(fmt::format(
        "NmpcController::Follow: {} finite states of {} and {} torques of {}", N + 1, nx_, N, nu_));
  }
  for (size_t k = 0; k <= N; ++k) reference_.x[k] = reference.x[k];
  for (size_t k = 0; k < N; ++k) reference_.u[k] = reference.u[k];
}

// The trajectory a cold start linearises along: the measured state held, with the reference's
// torques (the target's when regulating).
void NmpcController::Initialise(const Eigen::Ref<const Eigen::VectorXd>& x) {
  for (auto& xk : xbar_) xk = x;
  for (size_t k = 0; k < ubar_.size(); ++k) ubar_[k] = reference_.u[k];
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
void NmpcController::Condense(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const NmpcResult& d = *design_;
  const auto at = [](Eigen::Index k) { return static_cast<size_t>(k); };
  for (Eigen::Index k = 0; k < N_; ++k)
    shooter_.Shoot(xbar_[at(k)], ubar_[at(k)], &intervals_[at(k)]);
  // The free response with the defects: e_{k+1} = A_k e_k + F_k - xbar_{k+1}, e_0 = x - xbar_0.
  ek_ = x - xbar_[0];
  for (Eigen::Index k = 0; k < N_; ++k) {
    const ShootingInterval& s = intervals_[at(k)];
    e_.segment(nx_ * k, nx_).noalias() = s.A * ek_;
    e_.segment(nx_ * k, nx_) += s.x_next - xbar_[at(k) + 1];
    ek_ = e_.segment(nx_ * k, nx_);
  }
  // Gamma's block (k, j): B_j at k = j, A_k times the block above for k > j.
  Gamma_.setZero();
  for (Eigen::Index j = 0; j < N_; ++j) {
    Gamma_.block(nx_ * j, nu_ * j, nx_, nu_) = intervals_[at(j)].B;
    for (Eigen::Index k = j + 1; k < N_; ++k) {
      Gamma_.block(nx_ * k, nu_ * j, nx_, nu_).noalias() =
          intervals_[at(k)].A * Gamma_.block(nx_ * (k - 1), nu_ * j, nx_, nu_);
    }
  }
  // H = 2 (Gamma' W Gamma + Rbar), c = 2 Gamma' W (Xbar + e - X*) + 2 Rbar (Ubar - U*). Gamma is
  // block lower triangular: row block k of W Gamma has k + 1 column blocks, and H's block (i, j)
  // for i <= j sums over the row blocks k >= j only (a sixth of the dense product's work); the
  // lower triangle is the upper's mirror, so H is symmetric to the last bit.
  for (Eigen::Index k = 0; k < N_; ++k) {
    const Eigen::MatrixXd& W = k + 1 < N_ ? d.Q : d.P;
    WGamma_.block(nx_ * k, 0, nx_, nu_ * (k + 1)).noalias() =
        W * Gamma_.block(nx_ * k, 0, nx_, nu_ * (k + 1));
    dX_.segment(nx_ * k, nx_) =
        xbar_[at(k) + 1] + e_.segment(nx_ * k, nx_) - reference_.x[at(k) + 1];
    residual_.segment(nx_ * k, nx_).noalias() = W * dX_.segment(nx_ * k, nx_);
  }
  for (Eigen::Index j = 0; j < N_; ++j) {
    const Eigen::Index rows = nx_ * (N_ - j);
    H_.block(0, nu_ * j, nu_ * (j + 1), nu_).noalias() =
        2.0 * Gamma_.block(nx_ * j, 0, rows, nu_ * (j + 1)).transpose() *
        WGamma_.block(nx_ * j, nu_ * j, rows, nu_);
  }
  c_.noalias() = 2.0 * Gamma_.transpose() * residual_;
  for (Eigen::Index k = 0; k < N_; ++k) {
    H_.block(nu_ * k, nu_ * k, nu_, nu_) += 2.0 * d.R;
    u_ = ubar_[at(k)] - reference_.u[at(k)];
    c_.segment(nu_ * k, nu_).noalias() += 2.0 * d.R * u_;
  }
  for (Eigen::Index i = 0; i < H_.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < H_.cols(); ++j) H_(j, i) = H_(i, j);
  }
  // The torque bounds about the trajectory's torques.
  for (Eigen::Index k = 0; k < N_; ++k) {
    const Eigen::VectorXd& u = ubar_[at(k)];
    for (Eigen::Index i = 0; i < nu_; ++i) {
      lo_(nu_ * k + i) = d.torque_limit ? -(*d.torque_limit)(i)-u(i) : -kUnlimited;
      hi_(nu_ * k + i) = d.torque_limit ? (*d.torque_limit)(i)-u(i) : kUnlimited;
    }
  }
  // The soft box about the prediction at dU = 0: Gamma dU <= b - xpred, -Gamma dU <= b + xpred.
  if (d.state_box) {
    const Eigen::Index rows = nx_ * N_;
    G_.topRows(rows) = Gamma_;
    G_.bottomRows(rows) = -Gamma_;
    for (Eigen::Index k = 0; k < N_; ++k) {
      dX_.segment(nx_ * k, nx_) = xbar_[at(k) + 1] + e_.segment(nx_ * k, nx_);
      h_.segment(nx_ * k, nx_) = *d.state_box - dX_.segment(nx_ * k, nx_);
      h_.segment(rows + nx_ * k, nx_) = *d.state_box + dX_.segment(nx_ * k, nx_);
    }
  }
}

bool NmpcController::TryCondense(const Eigen::Ref<const Eigen::VectorXd>& x) {
  try {
    Condense(x);
  } catch (const std::domain_error&) {
    return false;  // the model's mass matrix not positive definite along the prediction
  }
  return H_.allFinite() && c_.allFinite() && e_.allFinite() && (h_.size() == 0 || h_.allFinite());
}

// No QP this sample: the reference's first torque (the target's holding torque when
// regulating), within the limits; counted as a solve that was not optimal, and a fresh start
// at the next sample.
const Eigen::VectorXd& NmpcController::Unsolved(std::chrono::steady_clock::time_point t0,
                                                armctl_qp_report* report) {
  started_ = false;
  const armctl_qp_report invalid{ARMCTL_QP_INVALID_INPUT, 0, 0, 0, 0.0, NAN};
  counts_.Add(invalid,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  if (report != nullptr) *report = invalid;
  u_ = reference_.u[0];
  if (design_->torque_limit)
    u_ = u_.cwiseMax(-*design_->torque_limit).cwiseMin(*design_->torque_limit);
  return u_;
}

const Eigen::VectorXd& NmpcController::Step(const Eigen::Ref<const Eigen::VectorXd>& x,
                                            armctl_qp_report* report) {
  const auto t0 = std::chrono::steady_clock::now();
  // A state that is not finite: no iteration on it (it would poison the trajectory).
  if (!x.allFinite()) return Unsolved(t0, report);
  // The trajectory: the reference itself; or the previous sample's shifted, or the measured
  // state held at the start. A prediction that leaves the doubles (a plan along which the
  // model's speeds overflow, its mass matrix then not finite) is formed again from the
  // measured state held; failing that too, no QP this sample.
  if (design_->linearisation == Linearisation::kAlongTheReference) {
    for (size_t k = 0; k < xbar_.size(); ++k) xbar_[k] = reference_.x[k];
    for (size_t k = 0; k < ubar_.size(); ++k) ubar_[k] = reference_.u[k];
  } else if (started_) {
    Shift();
  } else {
    Initialise(x);
  }
  started_ = true;
  if (!TryCondense(x)) {
    if (design_->linearisation == Linearisation::kAlongTheReference) return Unsolved(t0, report);
    Initialise(x);
    if (!TryCondense(x)) return Unsolved(t0, report);
  }
  // One QP, from no correction.
  dU_.setZero();
  armctl_qp_report r;
  armctl_qp_solve(&problem_, c_.data(), h_.size() > 0 ? h_.data() : nullptr, dU_.data(),
                  work_.data(), iwork_.data(), &r);
  // The full step on the trajectory: its torques and the states the QP predicts.
  dX_ = e_;
  dX_.noalias() += Gamma_ * dU_;
  xbar_[0] = x;
  for (Eigen::Index k = 0; k < N_; ++k) {
    ubar_[static_cast<size_t>(k)] += dU_.segment(nu_ * k, nu_);
    xbar_[static_cast<size_t>(k) + 1] += dX_.segment(nx_ * k, nx_);
  }
  u_ = ubar_[0];
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  counts_.Add(r, seconds);
  if (report != nullptr) *report = r;
  return u_;
}

}  // namespace armctl::control
