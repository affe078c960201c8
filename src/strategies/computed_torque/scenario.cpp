// The "computed-torque" kind's keys: Kp and Kd (and Ki) per joint, or natural_frequency and
// damping_ratio; its target q* the controller's `at`.

#include "strategies/scenario.hpp"

#include <fmt/format.h>

namespace armctl::scenario::kinds {

KindRules Rules(Tag<ComputedTorqueSpec>, Role /*role*/) {
  KindRules r{"computed-torque", {"at", "Kp", "Kd", "Ki", "natural_frequency", "damping_ratio"}};
  r.any_arm = r.robot_only = true;
  return r;
}

ComputedTorqueSpec Read(TableReader& reader, Tag<ComputedTorqueSpec>, const ReadContext& context) {
  constexpr std::string_view type = "computed-torque";
  RequireContinuousLaw(reader, context, type);
  const Eigen::Index n = context.joints;
  ComputedTorqueSpec spec;
  const auto kp = reader.NumberOrList("Kp", n, "1/s^2 per joint"),
             kd = reader.NumberOrList("Kd", n, "1/s per joint");
  const auto wn = reader.NumberOrList("natural_frequency", n, "rad/s per joint");
  if (wn && (kp || kd)) {
    reader.Fail("natural_frequency", "give Kp and Kd, or natural_frequency, not both");
  }
  if (wn) {
    spec.natural_frequency = *wn;
    spec.damping_ratio =
        reader.NumberOrList("damping_ratio", n, "per joint").value_or(Eigen::VectorXd::Ones(n));
    std::string why;
    if (!control::ValidGains(*spec.natural_frequency, n, 1e4, "natural_frequency", &why) ||
        !control::ValidGains(*spec.damping_ratio, n, 100.0, "damping_ratio", &why)) {
      FailGains(reader, why);
    }
    spec.gains = control::ComputedTorqueGainsFrom(*spec.natural_frequency, *spec.damping_ratio);
  } else {
    reader.Forbid("damping_ratio", "Kp and Kd (it goes with natural_frequency)");
    spec.gains.Kp = RequirePerJoint(reader, "Kp", n, type);
    spec.gains.Kd = RequirePerJoint(reader, "Kd", n, type);
  }
  if (auto ki = reader.NumberOrList("Ki", n, "1/s^3 per joint")) spec.gains.Ki = *ki;
  std::string why;
  if (control::CheckComputedTorqueGains(spec.gains, n, &why) !=
      control::TrackingLawStatus::kSuccess) {
    FailGains(reader, why);
  }
  return spec;
}

std::string ToToml(const ComputedTorqueSpec& spec) {
  std::string out;
  if (spec.natural_frequency) {
    out = PerJointToml("natural_frequency", *spec.natural_frequency, "rad/s") +
          PerJointToml("damping_ratio", *spec.damping_ratio, "");
  } else {
    out = PerJointToml("Kp", spec.gains.Kp, "1/s^2") + PerJointToml("Kd", spec.gains.Kd, "1/s");
  }
  if (spec.gains.Ki.size() > 0) out += PerJointToml("Ki", spec.gains.Ki, "1/s^3");
  return out;
}

}  // namespace armctl::scenario::kinds
