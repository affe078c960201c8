#pragma once

// Takagi-Sugeno models of the gravity-compensated arm by sector nonlinearity (thesis 4.1-4.2):
//
//   xdot = A(x) x + B(x) u,   A(x) = [0 I; 0 -M^-1 (Cr + Dc)],   B(x) = [0; M^-1],
//
// with u the torque beyond the gravity compensation G(q). Each premise z_j(x) is bounded over
// a state box |x_k| <= box_k and written as a convex combination of its bounds with the two
// linear memberships M_j1 = (hi - z) / (hi - lo), M_j2 = (z - lo) / (hi - lo); the 2^p rules
// are the products. Rule i takes premise j at its maximum when bit (p - 1 - j) of i is set, so
// rule 0 is "all at the minimum" and the last premise varies fastest (the thesis's order).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::fuzzy {

using model::Vector4d;

enum class TsModelKind {
  /// The thesis's 5 premises: a33, a34, a43, a44 of A(x) and cos(q2); B_i = M^-1 at the two
  /// extremes of cos(q2). 32 rules. Approximates B(x) (docs/thesis-notes.md, item 5).
  kThesis,
  /// A(x), B(x) are multilinear in w = 1/det M, c = cos q2, p = q1dot sin q2, r = q2dot sin q2,
  /// and the tensor-product vertex model is exact for multilinear maps: 4 premises, 16 rules,
  /// sum h_i (A_i, B_i) = (A(x), B(x)) everywhere in the box.
  kExact,
  /// One premise per non-constant entry (a33, a34, a43, a44, (M^-1)_11, (M^-1)_12,
  /// (M^-1)_22): exact too, but 7 premises and 128 rules.
  kNaive,
};

const char* ToString(TsModelKind kind);

struct Vertex {
  Eigen::Matrix4d A;
  Eigen::Matrix<double, 4, 2> B;
};

struct PremiseBound {
  std::string name;
  double lo = 0.0;
  double hi = 0.0;
};

/// The state box of a sector-nonlinearity model: every entry > 0 and finite, |q2| < pi/2 (so
/// cos q2 > 0 and monotone in |q2|). @throws std::invalid_argument naming the entry otherwise.
void RequireSectorBox(const Vector4d& box);

class TsModel {
 public:
  /// Builds the model over the box |q1| <= box(0), |q2| <= box(1), |q1dot| <= box(2),
  /// |q2dot| <= box(3). The premise bounds are computed so that no state in the box gives a
  /// premise outside them (see ts_model.cpp for how).
  /// @throws std::invalid_argument for a box entry <= 0 or |q2| bound >= pi/2.
  TsModel(const model::ArmParameters& p, TsModelKind kind, const Vector4d& box);

  TsModelKind kind() const { return kind_; }
  int premises() const { return static_cast<int>(bounds_.size()); }
  int rules() const { return static_cast<int>(vertices_.size()); }
  const std::vector<Vertex>& vertices() const { return vertices_; }
  const std::vector<PremiseBound>& premise_bounds() const { return bounds_; }
  const Vector4d& box() const { return box_; }
  const model::ArmParameters& parameters() const { return p_; }

  /// The premise values z(x).
  void Premises(const Vector4d& x, double* z) const;
  /// Normalised weights h_i(z(x)) >= 0, sum 1, into h (rules() entries). Outside the box the
  /// memberships are clamped to [0, 1]: the model is then no longer exact.
  void Weights(const Vector4d& x, double* h) const;
  /// sum h_i A_i and sum h_i B_i at x.
  Eigen::Matrix4d BlendedA(const Vector4d& x) const;
  Eigen::Matrix<double, 4, 2> BlendedB(const Vector4d& x) const;

  /// The true A(x) and B(x) of the compensated model, for comparison.
  Eigen::Matrix4d TrueA(const Vector4d& x) const;
  Eigen::Matrix<double, 4, 2> TrueB(const Vector4d& x) const;

 private:
  model::ArmParameters p_;
  TsModelKind kind_;
  Vector4d box_;
  std::vector<PremiseBound> bounds_;
  std::vector<Vertex> vertices_;
};

}  // namespace armctl::fuzzy
