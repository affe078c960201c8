#pragma once

// The arm's dynamics are linear in seven base parameters: the combinations of masses, lengths
// and inertias that M, Cr, G and Dc actually depend on (the rest cannot be told apart from
// joint motion and torques alone). With q measured from upright, q2 relative to link 1:
//
//   tau = Y(q, qd, qdd) pi,   pi = [J1, J12, J2, mg1, mg2, d1, d2]
//
//   J1  = I1 + I2 + m1 lc1^2 + m2 (l1^2 + lc2^2)   kg m^2   (M11 = J1 + 2 J12 cos q2)
//   J12 = m2 l1 lc2                                kg m^2
//   J2  = I2 + m2 lc2^2                            kg m^2   (M22)
//   mg1 = (m1 lc1 + m2 l1) g                       N m      (gravity moments)
//   mg2 = m2 lc2 g                                 N m
//   d1, d2                                         N m s/rad
//
//   Y = [qdd1, c2 (2 qdd1 + qdd2) - s2 (2 qd1 qd2 + qd2^2), qdd2,        -s1, -s12, qd1, 0  ]
//       [0,    c2 qdd1 + s2 qd1^2,                          qdd1 + qdd2,  0,  -s12, 0,   qd2]
//
// Every full parameter set maps to one base set (BaseOf); a base set is realised by full sets
// with the same dynamics (Realize), which is how a [plant] given by base parameters becomes an
// arm every design and plant can use.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "armctl/model/arm_parameters.hpp"

namespace armctl::model {

inline constexpr int kBaseParameterCount = 7;

/// The base parameters, in the order of the regressor's columns.
using BaseParameters = Eigen::Matrix<double, kBaseParameterCount, 1>;

/// The names of the base parameters ("J1", "J12", "J2", "mg1", "mg2", "d1", "d2"), their units
/// and what each is, in column order.
struct BaseParameterInfo {
  std::string_view name;
  std::string_view unit;
  std::string_view description;
};
const std::array<BaseParameterInfo, kBaseParameterCount>& BaseParameterInfos();

/// The base parameters of a full parameter set.
BaseParameters BaseOf(const ArmParameters& p);

/// The 2 x 7 regressor at (q, qd, qdd): InverseDynamics(p, q, qd, qdd) = Y * BaseOf(p).
Eigen::Matrix<double, 2, kBaseParameterCount> Regressor(const Eigen::Vector2d& q,
                                                        const Eigen::Vector2d& qd,
                                                        const Eigen::Vector2d& qdd);

/// A full parameter set with the dynamics of `base` (BaseOf(Realize(...)) = base to rounding):
/// g and l2 from `like`, l1 = J12 g / mg2 (fixed by the base set), lc2 and lc1 as in `like` when
/// they give positive masses and inertias, else moved inside the range that does.
/// nullopt, with *why naming the reason, when no physical arm has these base parameters
/// (a non-positive inertia or moment, a negative damping, or J1 < J2 + m2 l1^2 + ...), and
/// *key naming the parameter the reason is about: a base parameter's name, or "g" (the base
/// set's gravity moments fix masses only with g > 0).
std::optional<ArmParameters> Realize(const BaseParameters& base, const ArmParameters& like,
                                     std::string* why = nullptr, std::string* key = nullptr);

}  // namespace armctl::model
