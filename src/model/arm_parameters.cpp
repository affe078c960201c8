#include "armctl/model/arm_parameters.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace armctl::model {

namespace {

constexpr std::array<ParameterField, 11> kFields{{
    {"m1", &ArmParameters::m1, "kg", "mass of link 1", ParameterBound::kPositive},
    {"m2", &ArmParameters::m2, "kg", "mass of link 2", ParameterBound::kPositive},
    {"l1", &ArmParameters::l1, "m", "length of link 1", ParameterBound::kPositive},
    {"l2", &ArmParameters::l2, "m", "length of link 2", ParameterBound::kPositive},
    {"lc1", &ArmParameters::lc1, "m", "joint 1 to centre of mass of link 1",
     ParameterBound::kNonNegative},
    {"lc2", &ArmParameters::lc2, "m", "joint 2 to centre of mass of link 2",
     ParameterBound::kNonNegative},
    {"I1", &ArmParameters::I1, "kg m^2", "inertia of link 1 about its centre of mass",
     ParameterBound::kPositive},
    {"I2", &ArmParameters::I2, "kg m^2", "inertia of link 2 about its centre of mass",
     ParameterBound::kPositive},
    {"g", &ArmParameters::g, "m/s^2", "gravitational acceleration", ParameterBound::kNonNegative},
    {"d1", &ArmParameters::d1, "N m s/rad", "viscous damping of joint 1",
     ParameterBound::kNonNegative},
    {"d2", &ArmParameters::d2, "N m s/rad", "viscous damping of joint 2",
     ParameterBound::kNonNegative},
}};

}  // namespace

std::span<const ParameterField> ArmParameterFields() { return kFields; }

std::optional<std::string> CheckParameterValue(const ParameterField& field, double value) {
  if (!std::isfinite(value)) return fmt::format("must be a finite number (got {})", value);
  switch (field.bound) {
    case ParameterBound::kPositive:
      if (!(value > 0.0)) return fmt::format("must be > 0 (got {})", value);
      break;
    case ParameterBound::kNonNegative:
      if (!(value >= 0.0)) return fmt::format("must be >= 0 (got {})", value);
      break;
  }
  return std::nullopt;
}

bool ArmParameters::Validate(std::string* why) const {
  for (const ParameterField& field : kFields) {
    if (auto reason = CheckParameterValue(field, this->*field.member)) {
      if (why != nullptr) *why = fmt::format("plant.{}: {}", field.name, *reason);
      return false;
    }
  }
  return true;
}

ArmParameters WithPayload(const ArmParameters& p, double mass) {
  if (mass == 0.0) return p;
  ArmParameters out = p;
  out.m2 = p.m2 + mass;
  out.lc2 = (p.m2 * p.lc2 + mass * p.l2) / out.m2;
  const double link = p.lc2 - out.lc2, tip = p.l2 - out.lc2;
  out.I2 = p.I2 + p.m2 * link * link + mass * tip * tip;
  return out;
}

}  // namespace armctl::model
