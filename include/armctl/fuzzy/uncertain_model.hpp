#pragma once

// The arm over a state box *and* a box of its parameters, as a polytope of linear systems: the
// basis of certified robust stability (roa/certified_region.hpp, CertifyRobust*) and of the
// robust PDC design (fuzzy/pdc_design.hpp, PdcOptions::robust).
//
// With the torque u = G_c(q) + v (G_c the compensated gravity: none, or the nominal arm's) and a
// payload mp at the tip of link 2 (distance l2 from joint 2),
//
//   M q'' = G_c(q) - G(q) - (Cr + D) q' + v,
//   M^-1 = w adj M,  adj M = [d, -(d + e); -(d + e), (a - d) + d + 2 e],  w = 1 / det M,
//   a - d = (a - d)_0 + mp l1^2,  d = d_0 + mp l2^2,  e = b c = b_0 c + mp l1 l2 c,
//   Cr + D = b [-2 r, -r; p, 0] + diag(d1, d2),
//   G_c(q) - G(q) = Gamma q,  Gamma = [s1 + s12, s12; s12, s12],
//
// with subscript 0 the link's own constants (model::Inertia without payload), c = cos q2,
// p = q1dot sin q2, r = q2dot sin q2 (the exact TS model's last two premises, shared with the
// controller: it computes them from the state), s1 = dg1 sinc q1, s12 = dg2 sinc(q1 + q2) (dg =
// the arm's gravity coefficients minus the compensated ones). x' = A x + B v is multilinear in
// the premises w, (a - d)_0, d_0, b_0, c, mp, b (in Cr, a premise of its own so that no premise
// appears squared), d1, d2, s1, s12 (unshared) and p, r (shared), so
// the tensor-product vertex model over their bounds reproduces it exactly at every state of the
// box and for every arm of the parameter box. A premise whose interval is a point (a certain
// parameter) adds no vertices. Keeping the payload a premise of its own keeps adj M positive
// definite at every corner (each corner is the adj of an arm with a payload); lumping it into
// a - d, d and e did not, and no gain was found for those corners.
//
// The bounds are sound because the link constants (a - d)_0, b_0, d_0, the gravity coefficients
// and d1, d2 are non-decreasing in every [plant] parameter and the payload: a range over the
// parameter box is the value on the lowest and the highest arm. det M <= d_hi (a - d)_hi -
// (b_lo c_lo)^2, and det M >= its value at q2 = 0, det M(0) = d (I1 + m1 lc1^2) + l1^2 m2' I2' >=
// d_lo (I1 + m1 lc1^2)_lo + l1_lo^2 m2_lo I2_lo (m2' I2': link 2 and payload's mass times their
// inertia about their centre of mass, at least the link's own). The ranges are treated as
// independent: conservative, never optimistic. A payload needs l1 and l2 certain (they are its
// coefficients).

#include <Eigen/Core>
#include <vector>

#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "armctl/model/base_parameters.hpp"

namespace armctl::fuzzy {

/// What the controller compensates of gravity.
enum class GravityCompensation {
  kNone,     ///< u = -K x: all of gravity is in the loop
  kNominal,  ///< u = G_nominal(q) - ...: the uncertain arm's share is left (a PDC)
};

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

/// The ranges, over a parameter box, of the constants the arm's dynamics depend on.
struct ArmRanges {
  model::ArmParameters nominal;  ///< the arm whose gravity a PDC compensates
  Interval a_minus_d, b, d;      ///< link constants without payload (model::Inertia), kg m^2
  Interval payload;              ///< kg
  double l1 = 0.0, l2 = 0.0;     ///< m: the payload's coefficients (certain when it varies)
  Interval g1, g2;               ///< gravity coefficients with payload, N m
  Interval d1, d2;               ///< joint damping, N m s/rad
  double det_lower_bound = 0.0;  ///< of det M over every q2 and arm, kg^2 m^4

  /// The ranges between the box's lowest arm (every parameter at its minimum) and its highest,
  /// both without payload, and a payload interval (kg).
  /// @throws std::invalid_argument when a constant of `lowest` exceeds the one of `highest`, for
  /// a bad payload interval, or a payload that varies with an uncertain l1 or l2.
  static ArmRanges Between(const model::ArmParameters& nominal, const model::ArmParameters& lowest,
                           const model::ArmParameters& highest, Interval payload = {});
  /// The ranges over a box of base parameters [lowest, highest] (model/base_parameters.hpp:
  /// a = J1, b = J12, d = J2, g = mg1, mg2, d1, d2; a - d in [J1 lo - J2 hi, J1 hi - J2 lo]),
  /// without payload; det M >= min over J2 in {lo, hi} of J2 (J1 lo - J2) - J12 hi^2 over every
  /// q2 and arm (exact: an arm of the box reaches it).
  /// @throws std::invalid_argument when lowest exceeds highest somewhere, or when that bound on
  /// det M is not positive (the box holds arms with a singular mass matrix).
  static ArmRanges FromBase(const model::ArmParameters& nominal,
                            const model::BaseParameters& lowest,
                            const model::BaseParameters& highest);
  /// The nominal arm alone (every interval a point).
  static ArmRanges Nominal(const model::ArmParameters& nominal);
  /// True when the arm of `link` (without payload) carrying `payload` lies in the ranges (to a
  /// relative 1e-12).
  bool Contains(const model::ArmParameters& link, double payload) const;
};

class UncertainArmModel {
 public:
  /// The polytope over |x_k| <= box_k and the ranges.
  /// @throws std::invalid_argument for a box entry <= 0, |q2| bound >= pi/2, or ranges so wide
  /// that det M may vanish.
  UncertainArmModel(const ArmRanges& ranges, const model::Vector4d& box,
                    GravityCompensation gravity);

  static constexpr int kSharedCorners = 4;  ///< of (p, r), r fastest (as in TsModel)
  int unshared_corners() const { return 1 << static_cast<int>(varying_.size()); }
  /// Every unshared premise, a point interval included (then it adds no corner).
  const std::vector<PremiseBound>& unshared_premises() const { return unshared_; }
  /// The shared premises' bounds: p, r.
  const std::vector<PremiseBound>& shared_premises() const { return shared_; }

  /// The open-loop vertex (A, B) of x' = A x + B v at shared corner s and unshared corner u.
  const Vertex& vertex(int s, int u) const {
    const int index = s * unshared_corners() + u;
    return vertices_[static_cast<size_t>(index)];
  }
  const model::Vector4d& box() const { return box_; }
  const ArmRanges& ranges() const { return ranges_; }
  GravityCompensation gravity() const { return gravity_; }

  /// The memberships of the shared corners (4) and the unshared ones (unshared_corners()) at
  /// state x on the arm of `link` carrying `payload` (an arm in the ranges): products of the
  /// linear memberships, clamped to [0, 1] outside the bounds.
  void Weights(const model::Vector4d& x, const model::ArmParameters& link, double payload,
               double* shared, std::vector<double>* unshared) const;
  /// The torque the loop compensates: 0, or the nominal arm's G(q).
  Eigen::Vector2d Compensation(const Eigen::Vector2d& q) const;

 private:
  // Every unshared premise's value on the arm at x (unshared_'s order).
  std::vector<double> UnsharedValues(const model::Vector4d& x, const model::ArmParameters& link,
                                     double payload) const;

  ArmRanges ranges_;
  model::Vector4d box_;
  GravityCompensation gravity_;
  std::vector<PremiseBound> shared_, unshared_;
  std::vector<int> varying_;  // indices into unshared_ of the premises that vary
  std::vector<Vertex> vertices_;
};

}  // namespace armctl::fuzzy
