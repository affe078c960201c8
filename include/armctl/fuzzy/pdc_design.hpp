#pragma once

// Parallel distributed compensation and the fuzzy observer by LMIs (thesis 4.3-4.5).
//
// Controller, in X = P^-1 and W_i = F_i X:
//   X > 0
//   (4.26)  X A_i' + A_i X - B_i W_i - W_i' B_i' + 2 alpha X < 0
//   (4.27)  X (A_i + A_j)' + (A_i + A_j) X - B_i W_j - W_j' B_i' - B_j W_i - W_i' B_j'
//           + 4 alpha X <= 0                                            (i < j)
//   state bounds   [X, X e_k; e_k' X, b_k^2] >= 0   (|x_k| <= b_k on x' X^-1 x <= 1)
//   initial state  [1, x0'; x0, X] >= 0             (4.29)-(4.30)
//   input bound    [X, W_i'; W_i, mu^2 I] >= 0      (4.31)
//   gain bound     X >= phi I,  [kappa phi I, W_i'; W_i, kappa phi I] >= 0   (a scalar phi > 0)
//                  so ||F_i|| <= ||W_i|| ||X^-1|| <= kappa phi / phi = kappa for every rule
// and u = G(q) - sum h_i(z) F_i x with F_i = W_i X^-1. The relaxed conditions of Tuan et al.
// (2001) replace (4.27) by  (2 / (r - 1)) G_ii + G_ij + G_ji < 0 for all i != j.
//
// Observer, in Q (= P) and N_i = Q K_i:
//   Q > 0,  A_i' Q + Q A_i - C' N_i' - N_i C + 2 alpha Q < 0,
//   (A_i + A_j)' Q + Q (A_i + A_j) - C' (N_i + N_j)' - (N_i + N_j) C + 4 alpha Q <= 0  (i < j)
// and xhat' = sum h_i (A_i xhat + B_i u + K_i (y - C xhat)), K_i = Q^-1 N_i.
//
// Robust design (PdcOptions::robust): the controller keeps the exact model's 16 rules, its
// memberships computed on the nominal arm; the arm is any of an uncertain polytope
// (fuzzy/uncertain_model.hpp) whose premises p, r are the rule's last two, so the plant and the
// controller share those memberships but not the others. With rule j = 4 a + s (a: the (1/det M,
// cos q2) corner, s: the (p, r) corner) and, for every unshared corner u and every a,
//   G(s, s') = X A_su' + A_su X - B_u W_{4a+s'} - W_{4a+s'}' B_u' + 2 alpha X,
// the conditions are G(s, s) < 0 and G(s, s') + G(s', s) <= 0 (s < s'): the thesis's pairs over
// the shared memberships, every combination over the rest. Certifies decay alpha on every arm
// and state of the boxes, at 40 nu LMIs (nu unshared corners).
//
// Direct discrete designs (a sample_time T): the same unknowns on the ZOH-discretised vertices
// (Ad_i, Bd_i) = c2d(A_i, B_i, T), with Tanaka & Wang's discrete-time conditions and the decay
// radius rho = exp(-alpha T) (the rate keeps its meaning, per second):
//   controller  [rho^2 X, H_ii'; H_ii, X] > 0,  [rho^2 X, S_ij'; S_ij, X] >= 0 (i < j),
//               H_ij = Ad_i X - Bd_i W_j, S_ij = (H_ij + H_ji) / 2; the bounds as above;
//   observer    [rho^2 Q, S_i'; S_i, Q] > 0, S_i = Q Ad_i - N_i C (a single sum: the error map
//               is sum h_i (Ad_i - K_i C) when the premises are shared), the predictor
//               xhat_{k+1} = sum h_i (Ad_i xhat_k + Bd_i u_k + K_i (y_k - C xhat_k)).
// They certify x_{k+1} = sum h_i h_j (Ad_i - Bd_i F_j) x_k, the discretised TS model: an
// approximation of the sampled arm (the exact TS embedding holds in continuous time; the
// premises are read only at the samples and G(q_k) is held while q moves).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/fuzzy/uncertain_model.hpp"
#include "armctl/lmi/problem.hpp"

namespace armctl::fuzzy {

enum class PdcConditions {
  kThesis,    ///< (4.26)-(4.27)
  kTuan2001,  ///< Tuan, Apkarian, Narikiyo, Yamamoto (2001), Theorem 2.2
};

/// "thesis" or "tuan2001" (the scenario's spelling).
const char* ToString(PdcConditions conditions);

struct PdcOptions {
  double decay = 0.0;  ///< alpha of (4.28), >= 0
  PdcConditions conditions = PdcConditions::kThesis;
  bool state_bounds = true;           ///< the box as Schur-complement LMIs
  std::optional<Vector4d> x0;         ///< initial state inside the invariant ellipsoid
  std::optional<double> input_bound;  ///< mu of (4.31), N m
  std::optional<double> gain_bound;   ///< kappa: certify ||F_i||_2 <= kappa for every rule
  std::optional<double> sample_time;  ///< s: a direct discrete design (thesis conditions only)
  /// A robust design: stability and decay on every arm of this polytope (see below) instead of
  /// the model's own vertices. Needs the exact model, the same box, the nominal gravity
  /// compensation, the thesis conditions and continuous time.
  std::shared_ptr<const UncertainArmModel> robust;
  lmi::LmiOptions lmi;  ///< solver, margins, variable bound
};

struct FuzzyDesign {
  /// kFeasible: the gains come from a point whose LMIs passed the eigenvalue re-check (the
  /// certificate); anything else: no gains.
  lmi::LmiStatus status = lmi::LmiStatus::kNumericalTrouble;
  std::string message;                          ///< one line when !ok()
  std::vector<Eigen::Matrix<double, 2, 4>> F;   ///< controller gains (empty for an observer)
  std::vector<Eigen::Matrix<double, 4, 2>> K;   ///< observer gains (empty for a controller)
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  ///< Lyapunov matrix (controller: X^-1)
  double decay = 0.0;
  std::optional<double> sample_time;  ///< s, of a direct discrete design (radius exp(-decay T))
  double lmi_max_eigenvalue = 0.0;    ///< max over the LMIs (as "< 0") of lambda_max; < 0 when met
  double max_gain_norm = 0.0;         ///< max_i ||F_i||_2 (or ||K_i||_2)
  double cond_X = 0.0;                ///< condition number of X (controller) or Q (observer)
  std::string solver;
  double solve_time_s = 0.0;  ///< of the last LMI solve (the one that gave these gains)
  int solves = 1;             ///< > 1 when the decay rate was maximised or the gain bound minimised
  std::optional<double> gain_bound;  ///< the certified kappa >= max_i ||F_i||_2, when imposed
  int robust_vertices = 0;           ///< plant vertices of a robust design's polytope (0: nominal)
  bool ok() const { return status == lmi::LmiStatus::kFeasible; }
};

/// A PDC design at the given decay rate. Infeasibility is a status, never gains.
FuzzyDesign DesignPdc(const TsModel& model, const PdcOptions& options);

/// The largest decay rate in [0, upper] to `tolerance` (the generalized eigenvalue problem, by
/// bisection), and its certified design.
FuzzyDesign MaximizePdcDecay(const TsModel& model, PdcOptions options, double upper = 5.0,
                             double tolerance = 1e-3);

/// The gain-norm objective: the smallest certified gain bound kappa (see the header) at the
/// options' decay rate and constraints, by bisection to a relative `tolerance`, and its design.
/// The starting bound comes from the design without one, so the result is never worse.
FuzzyDesign MinimizePdcGain(const TsModel& model, PdcOptions options, double tolerance = 1e-2);

struct ObserverOptions {
  double decay = 0.0;
  std::optional<double> sample_time;  ///< s: a direct discrete design
  lmi::LmiOptions lmi;
};

/// The fuzzy observer at the given decay rate (C = [I 0]).
FuzzyDesign DesignFuzzyObserver(const TsModel& model, const ObserverOptions& options);

}  // namespace armctl::fuzzy
