#pragma once

// Linear model predictive control on the zero-order-hold model of a linearisation (issue 39).
// In the deviations dx = x - x0, du = u - u0 from the operating point (x0, u0), the model
// dx_{k+1} = A dx_k + B du_k (A, B the ZOH model at the period T) and the horizon N, each
// sample solves
//
//   minimise   sum_{k=0}^{N-1} (dx_k' Q dx_k + du_k' R du_k) + dx_N' P dx_N
//              + soft_penalty sum_{k=1}^{N} |violation of the state box by x_k|^2
//   subject to -limit <= u0 + du_k <= limit,   k = 0..N-1,
//
// P the stabilising solution of the DARE of (A, B, Q, R), so that without active limits the
// first move is the discrete LQR's (the tail's cost is the LQR's cost-to-go). The state box
// |q_i| <= b_i, |dq_i| <= b_{n+i} (absolute, not deviations) is soft: a disturbed state never
// makes the problem infeasible, and a violation is priced. The problem is condensed: with
// X = [dx_1; ...; dx_N] = Phi dx_0 + Gamma U, U = [du_0; ...; du_{N-1}], it is
//
//   minimise 1/2 U' H U + (F dx_0)' U + 1/2 w sum_i max(0, G_i U - h_i(dx_0))^2,  lo <= U <= hi,
//
// with H = 2 (Gamma' Qbar Gamma + Rbar), F = 2 Gamma' Qbar Phi, Qbar = diag(Q, ..., Q, P),
// G = [Gamma; -Gamma] (the box's upper and lower rows), h = h0 + S dx_0 and w = 2 soft_penalty,
// solved by control/box_qp.h (the C the exported units run too). Condensed, because the only
// hard constraints are then bounds, and because at N = 10-50 on an arm of n <= 7 joints the
// dense nN x nN Newton system is small (BENCHMARKS.md).

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "armctl/control/box_qp.h"
#include "armctl/control/lqr.hpp"

namespace armctl::control {

enum class MpcStatus {
  kSuccess,
  kNoTerminalCost,  ///< the DARE of (A, B, Q, R) gave no stabilising solution (message: why)
  kNotConvex,       ///< the condensed Hessian is not positive definite to working accuracy (cond >=
                    ///< 1e14)
  /// The operating point cannot be held within the limits: its torque u0 beyond the torque
  /// limit, or its state outside the state box.
  kInfeasibleOperatingPoint,
};
const char* ToString(MpcStatus status);

/// What an MPC is asked for besides its model and weights.
struct MpcOptions {
  int horizon = 20;  ///< N >= 1 samples
  /// The joints' torque limits, N m (n); nullopt: unlimited (the MPC is then the LQR).
  std::optional<Eigen::VectorXd> torque_limit;
  /// The soft state box (2n, > 0): |q_i| <= b_i, |dq_i| <= b_{n+i}; nullopt: none.
  std::optional<Eigen::VectorXd> state_box;
  double soft_penalty = 0.0;  ///< the price of a squared violation of the box (with state_box)
  int max_iterations = 50;    ///< the QP's iterations per sample, >= 1
  double tolerance = 1e-10;   ///< the QP's relative projected-gradient tolerance
};

/// A designed MPC: the condensed problem (see the file comment) and its unconstrained law.
struct MpcResult {
  MpcStatus status = MpcStatus::kNoTerminalCost;
  std::string message;         ///< empty on success
  int horizon = 0;             ///< N
  Eigen::MatrixXd A, B, Q, R;  ///< the ZOH model and the weights, 2n x 2n, 2n x n
  Eigen::MatrixXd P;           ///< the DARE's stabilising solution: the terminal cost
  double riccati_residual = 0.0;
  Eigen::VectorXd x0, u0;  ///< the operating point (2n) and its torque (n)
  Eigen::MatrixXd H;       ///< nN x nN, symmetric positive definite
  Eigen::MatrixXd F;       ///< nN x 2n: the gradient term is F dx_0
  Eigen::VectorXd lo, hi;  ///< nN: the bounds on U (+-inf without a torque limit)
  Eigen::MatrixXd G;       ///< 4nN x nN soft rows [Gamma; -Gamma]; 0 rows without a box
  Eigen::VectorXd h0;      ///< their bounds at dx_0 = 0 (4nN)
  Eigen::MatrixXd S;       ///< 4nN x 2n: h = h0 + S dx_0
  double w = 0.0;          ///< 2 soft_penalty
  int max_iterations = 50;
  double tolerance = 1e-10;
  /// The limits it plans within, as asked (MpcOptions): the torques' (n) and the soft box (2n).
  std::optional<Eigen::VectorXd> torque_limit, state_box;
  /// The first move without active limits, du_0 = -K dx_0 (n x 2n): the first n rows of
  /// H^-1 F, which equal the DARE's gain; eig(A - B K) its poles.
  Eigen::MatrixXd K;
  Eigen::VectorXcd closed_loop_poles;

  bool ok() const { return status == MpcStatus::kSuccess; }
  int inputs() const { return static_cast<int>(B.cols()); }
  int variables() const { return static_cast<int>(H.rows()); }
  int soft_rows() const { return static_cast<int>(G.rows()); }
};

/// The MPC of the ZOH model (A, B) at the operating point (x0, u0) with weights Q (2n x 2n,
/// symmetric positive semidefinite) and R (n x n, symmetric positive definite).
/// @throws std::invalid_argument on wrong shapes, non-finite entries or options out of range.
MpcResult DesignMpc(const Eigen::Ref<const Eigen::MatrixXd>& A,
                    const Eigen::Ref<const Eigen::MatrixXd>& B,
                    const Eigen::Ref<const Eigen::MatrixXd>& Q,
                    const Eigen::Ref<const Eigen::MatrixXd>& R, const Eigen::VectorXd& x0,
                    const Eigen::VectorXd& u0, const MpcOptions& options);

/// What an MPC's solver did over a run.
struct MpcSolverReport {
  long steps = 0;                     ///< samples solved
  int max_iterations = 0;             ///< the most iterations of one sample
  double max_solve_seconds = 0.0;     ///< the longest solve, wall time, s
  double last_solve_seconds = 0.0;    ///< the last solve's wall time, s
  long steps_at_iteration_limit = 0;  ///< samples that ended at max_iterations (not optimal)
  long steps_softened = 0;            ///< samples whose solution violates the state box
  /// Samples whose search found no decrease, or with no QP (a state or prediction not finite).
  long steps_stalled = 0;

  /// Counts one solve that took `seconds`.
  void Add(const armctl_qp_report& r, double seconds);
};

/// The controller an MPC design runs: one QP per sample, warm-started from the previous
/// sample's solution shifted by one move. Its working memory is allocated once, here.
class MpcController {
 public:
  explicit MpcController(const MpcResult& design);
  // Its QP problem points into its own matrices: a copy would solve with another's.
  MpcController(const MpcController&) = delete;
  MpcController& operator=(const MpcController&) = delete;
  /// The torque u0 + du_0 for the state x (2n) into u (n), within the torque limit; the
  /// solve's report in *report when given. Allocation-free.
  void Step(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> u,
            armctl_qp_report* report = nullptr);
  /// Forgets the warm start and the counts (the start of a run).
  void Restart();
  const MpcSolverReport& solver_report() const { return counts_; }
  /// The last solution U (nN): the planned moves du_0..du_{N-1}.
  const Eigen::VectorXd& plan() const { return U_; }

 private:
  const MpcResult* design_;
  armctl_qp_problem problem_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> H_, G_, F_, S_;
  Eigen::VectorXd U_, c_, h_, dx_;
  std::vector<double> work_;
  std::vector<int> iwork_;
  bool warm_ = false;
  MpcSolverReport counts_;
};

}  // namespace armctl::control
