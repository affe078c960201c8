#pragma once

// Nonlinear model predictive control of an arm by real-time iterations (issue 39; Diehl, Bock &
// Schloeder 2005): the arm's nonlinear model over the horizon by multiple shooting, each
// interval integrated by RK4 (the sample split into substeps of at most 2.5 ms) together with
// its exact sensitivities A_k = dF/dx, B_k = dF/du from the model's exact first derivatives (the
// 2-link arm's analytic Jacobian, model::ForwardDynamicsJacobian, or a serial chain's,
// model::ChainDynamics::ForwardDynamicsDerivatives), and at each sample one Gauss-Newton QP about
// the previous sample's trajectory shifted by one sample:
//
//   minimise   sum_{k=0}^{N-1} (x_k - x*)' Q (x_k - x*) + (u_k - u*)' R (u_k - u*)
//              + (x_N - x*)' P (x_N - x*) + soft_penalty sum |violation of the state box|^2
//   subject to x_{k+1} = F(xbar_k, ubar_k) + A_k dx_k + B_k du_k  (the defects included),
//              -limit <= ubar_k + du_k <= limit,  x_0 = the measured state,
//
// with (x*, u*) the target and the torque that holds it, P the DARE's solution at the target
// (as control/mpc.hpp's), condensed onto du and solved by control/box_qp.h. The first torque is
// applied; the trajectory takes the full step and shifts for the next sample.
//
// Following a desired trajectory (NmpcController::Follow), the cost weighs x_k and u_k against
// its states and feed-forward torques in place of (x*, u*); linearised along the reference
// (Linearisation::kAlongTheReference), the trajectory each QP is formed about is the reference
// itself rather than the shifted plan: the linear time-varying MPC of tracking.

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "armctl/control/box_qp.h"
#include "armctl/control/mpc.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/serial_chain.hpp"

namespace armctl::control {

/// Where each sample's Gauss-Newton QP is linearised:
/// - along the previous sample's plan shifted by one sample: the real-time iteration of the
///   nonlinear MPC ("nmpc");
/// - along the desired trajectory itself, each sample afresh: the linear time-varying MPC of
///   tracking ("mpc" following a reference), whose model is the arm's linearisation along the
///   reference and whose defects F(x_ref_k, u_ref_k) - x_ref_k+1 are kept, so that an
///   inconsistent reference is predicted as the model moves it.
enum class Linearisation { kAlongThePlan, kAlongTheReference };

/// A desired trajectory over a horizon of N samples: the states x_k (k = 0..N, 2n entries) and
/// the feed-forward torques u_k (k = 0..N-1, n entries) that the cost weighs the plan against.
struct HorizonReference {
  std::vector<Eigen::VectorXd> x, u;
  /// N + 1 states of 2n and N torques of n, held at (x*, u*): a regulation's.
  static HorizonReference Hold(const Eigen::VectorXd& x_star, const Eigen::VectorXd& u_star,
                               int horizon);
};

/// The arm an NMPC predicts with: the 2-link arm, or a serial chain of n joints (its Coulomb
/// friction left out, as its linearisation leaves it out). The state is [q; qd].
using NmpcArm = std::variant<model::ArmParameters, model::SerialChain>;

/// A designed NMPC: its arm, target, weights, terminal cost and limits (the QP is formed per
/// sample). Its status is an MpcStatus (the terminal cost's DARE, the target's holdability).
struct NmpcResult {
  MpcStatus status = MpcStatus::kNoTerminalCost;
  std::string message;
  NmpcArm arm;
  double sample_time = 0.0;  ///< s
  int horizon = 0;
  int substeps = 1;          ///< RK4 steps per sample
  Eigen::VectorXd x_target;  ///< 2n
  Eigen::VectorXd u_target;  ///< n
  Eigen::MatrixXd Q, R, P;   ///< 2n x 2n, n x n, 2n x 2n
  double riccati_residual = 0.0;
  std::optional<Eigen::VectorXd> torque_limit;  ///< n
  std::optional<Eigen::VectorXd> state_box;     ///< 2n
  double w = 0.0;                               ///< 2 soft_penalty
  int max_iterations = 50;
  double tolerance = 1e-10;
  Linearisation linearisation = Linearisation::kAlongThePlan;
  /// The law's linearisation at the target (the DARE's gain, as the linear MPC's without active
  /// limits) and eig(A - B K) of the ZOH model there.
  Eigen::MatrixXd K;
  Eigen::VectorXcd closed_loop_poles;

  bool ok() const { return status == MpcStatus::kSuccess; }
  Eigen::Index states() const { return x_target.size(); }
  Eigen::Index inputs() const { return u_target.size(); }
};

/// A linear MPC's design as the time-varying MPC of tracking on `arm`: its horizon, weights,
/// terminal cost, limits and box, linearised along the reference at each sample
/// (Linearisation::kAlongTheReference). `arm` is the one the linear MPC's model linearises.
NmpcResult AlongTheReference(const MpcResult& linear, const NmpcArm& arm, double sample_time);

/// The NMPC of `arm` at the target (x*, u*) of a linearisation at an equilibrium, its ZOH model
/// (A_zoh, B_zoh) at `sample_time` giving the terminal cost. With n the arm's joints: x* and Q
/// of 2n, u* and R of n; Q PSD, R PD.
/// @throws std::invalid_argument on shapes, non-finite entries or options out of range.
NmpcResult DesignNmpc(const NmpcArm& arm, const Eigen::VectorXd& x_target,
                      const Eigen::VectorXd& u_target, const Eigen::MatrixXd& A_zoh,
                      const Eigen::MatrixXd& B_zoh, double sample_time,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const MpcOptions& options);

/// One interval of the shooting: F(x, u) over the sample, and its exact sensitivities
/// A = dF/dx (2n x 2n), B = dF/du (2n x n).
struct ShootingInterval {
  Eigen::VectorXd x_next;
  Eigen::MatrixXd A, B;
};

/// The shooting of a design's arm: F(x, u) by RK4 with the design's substeps, together with its
/// sensitivities (the exact derivative of the RK4 map). Its working memory (and a chain's
/// dynamics) is its own, allocated once: not for concurrent use.
class NmpcShooter {
 public:
  explicit NmpcShooter(const NmpcResult& design);
  void Shoot(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
             ShootingInterval* out);

 private:
  // x' = f(x, u) and its Jacobians A, B into f_, A_, B_.
  void Evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u);

  struct Stage {
    Eigen::VectorXd dx;
    Eigen::MatrixXd dSx, dSu;
  };
  const NmpcResult* design_;
  std::optional<model::ChainDynamics> chain_;
  model::ForwardDynamicsJacobians jacobians_;
  Eigen::VectorXd q_, qd_, qdd_, f_, xs_, xt_;
  Eigen::MatrixXd A_, B_, Sx_, Su_, Sxt_, Sut_;
  Stage k_[4];
};

/// One interval of `design`'s shooting from a shooter of its own (tests, benchmarks).
ShootingInterval Shoot(const NmpcResult& design, const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& u);

/// The controller an NMPC design runs: one real-time iteration per sample. Its working memory is
/// allocated once, here.
class NmpcController {
 public:
  explicit NmpcController(const NmpcResult& design);
  // Its QP problem points into its own matrices: a copy would solve with another's.
  NmpcController(const NmpcController&) = delete;
  NmpcController& operator=(const NmpcController&) = delete;
  /// The torque for the measured state x (2n), within the torque limit; the QP's report in
  /// *report. The reference is valid until the next Step. The cost weighs the plan against the
  /// trajectory of the last Follow, or against the target (x*, u*) without one.
  const Eigen::VectorXd& Step(const Eigen::Ref<const Eigen::VectorXd>& x,
                              armctl_qp_report* report = nullptr);
  /// The desired trajectory from the next Step's sample on (copied into the controller's own
  /// memory: no allocation after the first). @throws std::invalid_argument when it is not of
  /// N + 1 states and N torques of the design's sizes, or not finite.
  void Follow(const HorizonReference& reference);
  void Restart();
  const MpcSolverReport& solver_report() const { return counts_; }
  /// The current plan: the predicted states (N + 1) and torques (N), after the last Step.
  const std::vector<Eigen::VectorXd>& predicted_states() const { return xbar_; }
  const std::vector<Eigen::VectorXd>& planned_torques() const { return ubar_; }

 private:
  void Initialise(const Eigen::Ref<const Eigen::VectorXd>& x);
  void Shift();
  void Condense(const Eigen::Ref<const Eigen::VectorXd>& x);
  // Condense, false when the prediction is not finite (or the model fails along it).
  bool TryCondense(const Eigen::Ref<const Eigen::VectorXd>& x);
  // The torque of a sample without a QP, counted as one not solved.
  const Eigen::VectorXd& Unsolved(std::chrono::steady_clock::time_point t0,
                                  armctl_qp_report* report);

  const NmpcResult* design_;
  Eigen::Index nx_, nu_, N_;
  NmpcShooter shooter_;
  std::vector<Eigen::VectorXd> xbar_;
  std::vector<Eigen::VectorXd> ubar_;
  HorizonReference reference_;  // the target held, or the last Follow's
  std::vector<ShootingInterval> intervals_;
  Eigen::MatrixXd Gamma_;  // nx N x nu N
  Eigen::VectorXd e_;      // nx N: the free response with the defects
  Eigen::VectorXd ek_;     // nx: one step of it
  Eigen::MatrixXd WGamma_;
  Eigen::MatrixXd H_;  // nu N x nu N, symmetric (its storage order is the C's row-major)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G_;
  Eigen::VectorXd c_, h_, lo_, hi_, dU_, residual_, dX_, u_;
  std::vector<double> work_;
  std::vector<int> iwork_;
  armctl_qp_problem problem_;
  bool started_ = false;
  MpcSolverReport counts_;
};

}  // namespace armctl::control
