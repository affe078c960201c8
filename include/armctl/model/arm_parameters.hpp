#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace armctl::model {

/// Physical parameters of the planar two-link arm (thesis Table 2.2). SI units throughout.
/// The defaults are the thesis's values.
struct ArmParameters {
  double m1 = 23.902;  ///< kg, mass of link 1
  double m2 = 3.88;    ///< kg, mass of link 2
  double l1 = 0.45;    ///< m, length of link 1
  double l2 = 0.45;    ///< m, length of link 2 (kinematics and geometry only)
  double lc1 = 0.091;  ///< m, joint 1 to the centre of mass of link 1
  double lc2 = 0.048;  ///< m, joint 2 to the centre of mass of link 2
  double I1 = 1.266;   ///< kg m^2, inertia of link 1 about its centre of mass
  double I2 = 0.093;   ///< kg m^2, inertia of link 2 about its centre of mass
  double g = 9.81;     ///< m/s^2, gravitational acceleration
  double d1 = 5.0;     ///< N m s/rad, viscous damping of joint 1
  double d2 = 5.0;     ///< N m s/rad, viscous damping of joint 2

  /// True when every field is finite and within its physical range (see ArmParameterFields()).
  /// Otherwise false, and *why (if given) names the first bad field, its value and the rule.
  bool Validate(std::string* why = nullptr) const;
};

/// The arm carrying a point mass of `mass` kg at the tip of link 2 (distance l2 from joint 2):
/// link 2's mass, centre of mass and inertia about it become those of link and payload together
/// (the inertia by the parallel-axis theorem), so m2, m2 lc2 and I2 + m2 lc2^2 each gain the
/// payload's share. `mass` = 0 returns `p` unchanged. Precondition: mass >= 0 and finite.
ArmParameters WithPayload(const ArmParameters& p, double mass);

/// The admissible range of a parameter.
enum class ParameterBound {
  kPositive,     ///< > 0
  kNonNegative,  ///< >= 0
};

/// Describes one field of ArmParameters: one table drives validation, scenario loading and
/// scenario printing, so the three never disagree.
struct ParameterField {
  std::string_view name;          ///< key in the [plant] table, e.g. "m1"
  double ArmParameters::*member;  ///< the field it sets
  std::string_view unit;          ///< SI unit, for comments and reports
  std::string_view description;   ///< one line, for comments and reports
  ParameterBound bound;           ///< admissible range
};

/// All fields of ArmParameters, in the order of Table 2.2.
std::span<const ParameterField> ArmParameterFields();

/// The reason a value is not admissible for a field, or nullopt when it is.
/// Example: "must be > 0 (got -1)".
std::optional<std::string> CheckParameterValue(const ParameterField& field, double value);

}  // namespace armctl::model
