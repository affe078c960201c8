#pragma once

// Nonlinear model predictive control of the 2-link arm by real-time iterations (issue 39; Diehl,
// Bock & Schloeder 2005): the arm's nonlinear model over the horizon by multiple shooting, each
// interval integrated by RK4 (the sample split into substeps of at most 2.5 ms) together with
// its exact sensitivities A_k = dF/dx, B_k = dF/du from the model's analytic Jacobian
// (model::ForwardDynamicsJacobian), and at each sample one Gauss-Newton QP about the previous
// sample's trajectory shifted by one sample:
//
//   minimise   sum_{k=0}^{N-1} (x_k - x*)' Q (x_k - x*) + (u_k - u*)' R (u_k - u*)
//              + (x_N - x*)' P (x_N - x*) + soft_penalty sum |violation of the state box|^2
//   subject to x_{k+1} = F(xbar_k, ubar_k) + A_k dx_k + B_k du_k  (the defects included),
//              -limit <= ubar_k + du_k <= limit,  x_0 = the measured state,
//
// with (x*, u*) the target and the torque that holds it, P the DARE's solution at the target
// (as control/mpc.hpp's), condensed onto du and solved by control/box_qp.h. The first torque is
// applied; the trajectory takes the full step and shifts for the next sample.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "armctl/control/box_qp.h"
#include "armctl/control/mpc.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::control {

/// A designed NMPC: its arm, target, weights, terminal cost and limits (the QP is formed per
/// sample). Its status is an MpcStatus (the terminal cost's DARE, the target's holdability).
struct NmpcResult {
  MpcStatus status = MpcStatus::kNoTerminalCost;
  std::string message;
  model::ArmParameters arm;
  double sample_time = 0.0;  ///< s
  int horizon = 0;
  int substeps = 1;  ///< RK4 steps per sample
  Eigen::Vector4d x_target = Eigen::Vector4d::Zero();
  Eigen::Vector2d u_target = Eigen::Vector2d::Zero();
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  double riccati_residual = 0.0;
  std::optional<Eigen::Vector2d> torque_limit;
  std::optional<Eigen::Vector4d> state_box;
  double w = 0.0;  ///< 2 soft_penalty
  int max_iterations = 50;
  double tolerance = 1e-10;
  /// The law's linearisation at the target (the DARE's gain, as the linear MPC's without active
  /// limits) and eig(A - B K) of the ZOH model there.
  Eigen::MatrixXd K;
  Eigen::VectorXcd closed_loop_poles;

  bool ok() const { return status == MpcStatus::kSuccess; }
};

/// The NMPC of `arm` at the target (x*, u*) of `lin` (a linearisation at an equilibrium), its
/// ZOH model at `sample_time` giving the terminal cost. Q 4 x 4 PSD, R 2 x 2 PD.
/// @throws std::invalid_argument on shapes, non-finite entries or options out of range.
NmpcResult DesignNmpc(const model::ArmParameters& arm, const Eigen::Vector4d& x_target,
                      const Eigen::Vector2d& u_target, const Eigen::MatrixXd& A_zoh,
                      const Eigen::MatrixXd& B_zoh, double sample_time,
                      const Eigen::Ref<const Eigen::MatrixXd>& Q,
                      const Eigen::Ref<const Eigen::MatrixXd>& R, const MpcOptions& options);

/// One interval of the shooting: F(x, u) over the sample by RK4 with the design's substeps, and
/// its exact sensitivities A = dF/dx (4 x 4), B = dF/du (4 x 2).
struct ShootingInterval {
  Eigen::Vector4d x_next;
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
};
ShootingInterval Shoot(const NmpcResult& design, const Eigen::Vector4d& x,
                       const Eigen::Vector2d& u);

/// The controller an NMPC design runs: one real-time iteration per sample. Its working memory is
/// allocated once, here.
class NmpcController {
 public:
  explicit NmpcController(const NmpcResult& design);
  // Its QP problem points into its own matrices: a copy would solve with another's.
  NmpcController(const NmpcController&) = delete;
  NmpcController& operator=(const NmpcController&) = delete;
  /// The torque for the measured state x, within the torque limit; the QP's report in *report.
  Eigen::Vector2d Step(const Eigen::Vector4d& x, armctl_qp_report* report = nullptr);
  void Restart();
  const MpcSolverReport& solver_report() const { return counts_; }
  /// The current plan: the predicted states (N + 1) and torques (N), after the last Step.
  const std::vector<Eigen::Vector4d>& predicted_states() const { return xbar_; }
  const std::vector<Eigen::Vector2d>& planned_torques() const { return ubar_; }

 private:
  void Initialise(const Eigen::Vector4d& x);
  void Shift();
  void Condense(const Eigen::Vector4d& x);

  const NmpcResult* design_;
  Eigen::Index N_;
  std::vector<Eigen::Vector4d> xbar_;
  std::vector<Eigen::Vector2d> ubar_;
  std::vector<ShootingInterval> intervals_;
  Eigen::MatrixXd Gamma_;  // 4N x 2N
  Eigen::VectorXd e_;      // 4N: the free response with the defects
  Eigen::MatrixXd WGamma_;
  Eigen::MatrixXd H_;  // 2N x 2N, symmetric (its storage order is the C's row-major)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G_;
  Eigen::VectorXd c_, h_, lo_, hi_, dU_, residual_, dX_;
  std::vector<double> work_;
  std::vector<int> iwork_;
  armctl_qp_problem problem_;
  bool started_ = false;
  MpcSolverReport counts_;
};

}  // namespace armctl::control
