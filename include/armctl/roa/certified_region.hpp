#pragma once

// Certified inner estimates of a closed loop's region of attraction about upright.
//
// Inside a state box the arm is embedded exactly in a polytope of linear systems (the "exact" TS
// model of fuzzy/ts_model.hpp, whose vertex model reproduces A(x), B(x) of the
// gravity-compensated arm), so a closed loop x' = A_cl(x) x is a convex combination of vertex
// matrices A_v. An ellipsoid E = {x : x' P x <= level} is certified when
//   - V = x' P x decreases on every vertex: A_v' P + P A_v < 0 (so along the true loop in the
//     box, x != 0), and
//   - E lies in the box and in the limits (|c' x| <= d for each bound row),
// for then E is invariant and every trajectory from E converges to 0. The certificate is an
// LMI solution re-checked by eigenvalues (lmi/problem.hpp), never the solver's word.
//
// Linear state feedback u = -K x runs without gravity compensation, so gravity enters the loop
// as well: G(q) = -[g1 sin q1 + g2 sin(q1 + q2); g2 sin(q1 + q2)], and with
// sin q1 = s1 q1, sin(q1 + q2) = s12 (q1 + q2), s1 in [sinc b1, 1], s12 in [sinc(b1 + b2), 1],
// -B(x) G(q) = B(x) Gamma(s1, s12) [q1; q2] with Gamma affine in (s1, s12). The loop matrix
// A(x) + B(x) ([Gamma 0] - K) is multilinear in the six premises, so its 16 x 4 = 64 vertices
// (the exact model's 16 times the gravity premises' 4 corners) embed it exactly.
// A PDC u = G(q) - sum h_i F_i x closes the compensated loop sum h_i h_j (A_i - B_i F_j): the
// vertex conditions are Tanaka & Wang's pairs (G_ii strict, G_ij + G_ji non-strict).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/fuzzy/uncertain_model.hpp"
#include "armctl/lmi/problem.hpp"
#include "armctl/model/arm_parameters.hpp"

namespace armctl::roa {

/// |c x| <= limit on the whole region (a box side, a torque or velocity limit).
struct Bound {
  Eigen::RowVectorXd c;
  double limit = 0.0;
  std::string name;
};

/// A polytopic loop: x' in co{A_v x}. `pair_sums` are matrices whose Lyapunov form need only be
/// <= 0 (a PDC's G_ij + G_ji); `vertices` must give < 0.
struct PolytopicLoop {
  std::vector<Eigen::MatrixXd> vertices;
  std::vector<Eigen::MatrixXd> pair_sums;
  std::vector<Bound> bounds;
};

/// E = {x : x' P x <= level}.
struct Ellipsoid {
  Eigen::MatrixXd P;
  double level = 1.0;
  double volume = 0.0;  ///< of E, in the state's units (rad^2 rad^2/s^2 for the arm)
};

/// The energy of the PD-plus-gravity loop (control/pd_gravity.hpp) about x* = (q*, 0), as a
/// function of dx = x - x*: V(dx) = 1/2 dq' M(q* + e) dq + 1/2 e' Kp e, the arm's kinetic energy
/// plus the PD spring's. Along the exact model's loop dV/dt = -dq' (Kd + D) dq <= 0.
struct EnergyFunction {
  model::ArmParameters arm;
  Eigen::Vector2d kp = Eigen::Vector2d::Zero();      ///< N m/rad
  Eigen::Vector2d target = Eigen::Vector2d::Zero();  ///< q*, rad
  double operator()(const model::Vector4d& dx) const;
};

/// A sublevel set {dx : V(dx) <= level} of an energy function; an infinite level is every
/// state (global asymptotic stability).
struct EnergyRegion {
  EnergyFunction V;
  double level = 0.0;  ///< J (kg m^2 rad^2/s^2); +inf: unbounded
  /// The half-widths of the box about x* the set is measured in (the study's certified box).
  model::Vector4d box = model::Vector4d::Zero();
  bool whole_box = false;  ///< every state of `box` is in the set (max of V over it <= level)
  /// The volume of the set inside `box` (rad^2 rad^2/s^2): the box's own when whole_box, else
  /// a midpoint-rule estimate on a grid of the box (EnergyRegionVolume).
  double volume = 0.0;
};

struct Certificate {
  lmi::LmiStatus status = lmi::LmiStatus::kNumericalTrouble;
  std::string message;                 ///< one line when there is no region
  std::optional<Ellipsoid> region;     ///< an ellipsoidal region, set only when certified
  std::optional<EnergyRegion> energy;  ///< or an energy sublevel set, set only when certified
  /// The certificate's margin: the smallest eigenvalue of P and of every -(A_v' P + P A_v) / ||P||
  /// (the strict conditions); > 0 when certified. (The bounds are met exactly, by the level.)
  /// An energy certificate's: the least of Kp's and (Kd + D)'s diagonals, the margins of V's
  /// definiteness and of its decrease (N m/rad and N m s/rad: a sign, not a comparable size).
  double min_eigenvalue = 0.0;
  std::string method;
  int solves = 0;
  bool ok() const { return region.has_value() || energy.has_value(); }

  /// The certificate's Lyapunov function at dx = x - centre (x' P x, or the energy); a
  /// certified region is {dx : Value(dx) <= Level()}. Only when ok().
  double Value(const Eigen::VectorXd& dx) const;
  double Level() const;
  bool Contains(const Eigen::VectorXd& dx) const { return Value(dx) <= Level(); }
  /// The region's volume in the state's units. Only when ok().
  double Volume() const;
  /// The region's boundary at rest (dq = 0) in the (q1, q2) plane, about the centre: `points` + 1
  /// points, the last equal to the first. Only when ok().
  std::vector<Eigen::Vector2d> SliceAtRest(int points) const;
};

/// The volume of {x : x' P x <= level} in dimension n = rows(P).
double EllipsoidVolume(const Eigen::MatrixXd& P, double level);

/// The largest-trace ellipsoid {x' X^-1 x <= 1} certified for `loop`: in X = P^-1,
/// A_v X + X A_v' < 0, S_ij X + X S_ij' <= 0, c X c' <= limit^2, maximising tr X (the LMI layer
/// has a linear objective only: the trace, not log det, so the set is the one with the largest
/// sum of squared semi-axes); the level is then raised to touch the tightest bound exactly (the
/// LMIs keep a 1e-3 room from them). Re-checked by eigenvalues as every LMI design.
Certificate LargestInvariantEllipsoid(const PolytopicLoop& loop, const lmi::LmiOptions& options);

/// Checks a given ellipsoid {x' P x <= level} for `loop` by eigenvalues alone (no solver):
/// -(A_v' P + P A_v) > 0 on every vertex, the pair sums >= 0 in the same sense, and
/// level c P^-1 c' <= limit^2 for every bound.
Certificate CheckEllipsoid(const PolytopicLoop& loop, const Eigen::MatrixXd& P, double level);

/// The box and limits an arm's region must lie in: |x_k| <= box_k, |qdot_i| <= velocity_limit_i
/// when set.
std::vector<Bound> StateBounds(const model::Vector4d& box,
                               const std::optional<Eigen::Vector2d>& velocity_limit);

/// The 64 vertex matrices of u = -K x on the arm over `box` (about upright). Order: exact-model
/// rule i (fuzzy/ts_model.hpp's order) times gravity corner g = 2 * (s1 at max) + (s12 at max).
/// @throws std::invalid_argument when the box is not admissible (|q2| < pi/2, |q1| + |q2| < pi).
std::vector<Eigen::MatrixXd> StateFeedbackVertices(const model::ArmParameters& arm,
                                                   const Eigen::Matrix<double, 2, 4>& K,
                                                   const model::Vector4d& box);

/// The premise memberships of the 4 gravity corners at x (products, in the vertex order above).
std::array<double, 4> GravityWeights(const model::Vector4d& box, const model::Vector4d& x);

/// What limits an arm's region besides its vertices.
struct ArmLimits {
  model::Vector4d box{0.5, 0.5, 3.5, 3.5};
  std::optional<Eigen::Vector2d> torque_limit;    ///< |u_j| <= limit_j, N m
  std::optional<Eigen::Vector2d> velocity_limit;  ///< rad/s per joint
};

/// The certified region of u = -K x (a linear design about upright) by the LMIs above.
Certificate CertifyStateFeedback(const model::ArmParameters& arm,
                                 const Eigen::Matrix<double, 2, 4>& K, const ArmLimits& limits,
                                 const lmi::LmiOptions& options);

/// The classical estimate with a given Lyapunov matrix (an LQR's Riccati P): the largest level
/// c, by bisection to a relative `tolerance`, for which {x' P x <= c} is certified with the
/// vertices rebuilt over the ellipsoid's own bounding box (b_k = sqrt(c (P^-1)_kk)), clipped to
/// `limits.box` and the torque and velocity limits.
Certificate CertifyLevel(const model::ArmParameters& arm, const Eigen::Matrix<double, 2, 4>& K,
                         const Eigen::Matrix4d& P, const ArmLimits& limits,
                         double tolerance = 1e-3);

/// The certified region of a PDC u = G(q) - sum h_i F_i x by its (exact) TS model's vertices;
/// the set lies inside `limits.box` clipped to the model's box (where the vertices hold). With
/// a torque limit, each rule's |F_i,j x| is kept below limit_j minus the largest |G_j(q)| over
/// that box (sufficient, not necessary).
Certificate CertifyPdc(const fuzzy::TsModel& model,
                       const std::vector<Eigen::Matrix<double, 2, 4>>& F, const ArmLimits& limits,
                       const lmi::LmiOptions& options);

/// The certified region of the PD-plus-gravity loop u = G(q) - Kp (q - q*) - Kd dq on `arm` (the
/// exact model; Takegaki & Arimoto): the largest sublevel set of its energy function in which
/// no torque or velocity limit of `limits` is reached (none given: every state), so that the
/// law and the model are the ones the argument is about; its volume is measured in `limits.box`
/// about x*. The level is from bounds that hold for every q: |e_j| <= sqrt(2 c / Kp_j),
/// |dq|^2 <= 2 c / min_q lambda_min(M(q)), |G_j(q)| <= its largest value. No solver, so
/// `solves` is 0 and the status kFeasible when certified.
Certificate CertifyPdGravity(const model::ArmParameters& arm, const Eigen::Vector2d& kp,
                             const Eigen::Vector2d& kd, const Eigen::Vector2d& target,
                             const ArmLimits& limits);

/// The volume of {dx : V(dx) <= level} inside the box of half-widths `box` about x*, by the
/// midpoint rule on `cells` cells per axis.
double EnergyRegionVolume(const EnergyFunction& V, double level, const model::Vector4d& box,
                          int cells = 24);

// Certified robust stability (issue 16): one P for every arm of a parameter box at once. The
// loop is embedded in the uncertain arm's polytope (fuzzy/uncertain_model.hpp), whose vertices
// hold for every state of the box and every arm of the parameter box, so a certified ellipsoid
// is invariant and attracting on each of those arms: quadratic stability over the box, with a
// region that holds for all of them. Not found is a status: the conditions are sufficient.

/// u = -K x about upright; `arm` without gravity compensation, over `limits.box`.
/// @throws std::invalid_argument when the polytope is not of that kind or box.
Certificate CertifyRobustStateFeedback(const fuzzy::UncertainArmModel& arm,
                                       const Eigen::Matrix<double, 2, 4>& K,
                                       const ArmLimits& limits, const lmi::LmiOptions& options);

/// A PDC u = G_nominal(q) - sum h_j F_j x; `arm` with the nominal gravity compensation. An exact
/// model over `arm`'s box shares its (p, r) memberships with the polytope (the pair conditions
/// of DesignRobustPdc); another model's rules pair with every vertex (each rule's loop must
/// decrease V). The region lies in limits.box clipped to the polytope's box.
Certificate CertifyRobustPdc(const fuzzy::TsModel& model,
                             const std::vector<Eigen::Matrix<double, 2, 4>>& F,
                             const fuzzy::UncertainArmModel& arm, const ArmLimits& limits,
                             const lmi::LmiOptions& options);

}  // namespace armctl::roa
