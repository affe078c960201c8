#pragma once

// The terminal-set argument for a linear MPC without a terminal constraint (control/mpc.hpp),
// after Limon, Alamo, Salas and Camacho, "On the stability of constrained MPC without terminal
// constraint", IEEE TAC 51(5), 2006. On the MPC's own prediction model
// dx_{k+1} = A dx_k + B du_k, with P the DARE's solution and K its gain:
//
//   - X_f = {dx : dx' P dx <= c_f} is the largest sublevel set of the terminal cost on which the
//     DARE's law du = -K dx keeps every torque u0 - K dx within its limit and every state
//     x0 + dx within the soft box (so that no penalty is paid there). X_f is invariant under
//     that law, and V_f(dx) = dx' P dx decreases along it by exactly the stage cost
//     (P - (A - BK)' P (A - BK) = Q + K' R K).
//   - Outside X_f every stage costs at least d = c_f lambda_min(Q, P) (dx' Q dx >= d there).
//   - Then every dx whose optimal cost V_N(dx) is at most N d + c_f has its plan's last state in
//     X_f (were it outside, so would be every planned state, and the cost would exceed that
//     bound), and the shifted plan with the DARE's move appended is a plan whose cost is
//     V_N(dx) minus the first stage's: the optimal cost decreases by at least the stage cost at
//     each sample, that set is invariant, and the model's closed loop converges to the
//     operating point.
//
// The certificate is of the prediction model (the ZOH linearisation), regulating to the
// operating point with the QP solved to optimality; not of the nonlinear arm, whose regions are
// sampled. Any plan's cost bounds V_N from above, so a plan within N d + c_f certifies its state
// whether or not the solver reached the optimum.

#include <Eigen/Core>
#include <string>

#include "armctl/control/mpc.hpp"

namespace armctl::control {

struct MpcTerminalSet {
  /// c_f, the level of X_f in dx' P dx; +inf when nothing limits the DARE's law (no torque
  /// limit, no box): then every state is certified.
  double level = 0.0;
  /// The constraint X_f touches: "|u2| <= 15", "|dq1| <= 2 (state_box)"; empty when level is
  /// +inf. A level of 0 (nothing certified) when P is not positive definite, saying so.
  std::string limited_by;
  /// d: the least stage cost outside X_f, c_f times the least generalised eigenvalue of (Q, P).
  double stage_bound = 0.0;
  /// N d + c_f: a state whose plan costs at most this is certified.
  double certified_cost = 0.0;
};

/// X_f and the certified cost of a successful design (a precondition).
MpcTerminalSet TerminalSetOf(const MpcResult& design);

/// The cost of the plan U (nN moves du_0..du_{N-1}) from dx_0 on the prediction model: the
/// stage costs, the terminal cost and the soft box's penalties (control/mpc.hpp's objective,
/// with its constant term), by rolling the model forward. Precondition: the design's sizes.
double PlanCost(const MpcResult& design, const Eigen::Ref<const Eigen::VectorXd>& dx0,
                const Eigen::Ref<const Eigen::VectorXd>& U);

/// Whether the plan of a cold solve at the state x (2n, absolute) costs at most t's certified
/// cost: x is then certified on the prediction model (a plan short of the optimum still bounds
/// V_N from above). Allocates its own controller.
bool TerminalSetCertifies(const MpcResult& design, const MpcTerminalSet& t,
                          const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace armctl::control
