// The "passivity" kind's keys: lambda and Kd per joint; its target q* the controller's `at`.

#include "strategies/scenario.hpp"

namespace armctl::scenario::kinds {

KindRules Rules(Tag<PassivitySpec>, Role /*role*/) {
  KindRules r{"passivity", {"at", "lambda", "Kd"}};
  r.any_arm = r.robot_only = true;
  return r;
}

PassivitySpec Read(TableReader& reader, Tag<PassivitySpec>, const ReadContext& context) {
  constexpr std::string_view type = "passivity";
  RequireContinuousLaw(reader, context, type);
  const Eigen::Index n = context.joints;
  PassivitySpec spec;
  spec.gains.lambda = RequirePerJoint(reader, "lambda", n, type);
  spec.gains.Kd = RequirePerJoint(reader, "Kd", n, type);
  std::string why;
  if (control::CheckPassivityGains(spec.gains, n, &why) != control::TrackingLawStatus::kSuccess) {
    FailGains(reader, why);
  }
  return spec;
}

std::string ToToml(const PassivitySpec& spec) {
  return PerJointToml("lambda", spec.gains.lambda, "1/s") +
         PerJointToml("Kd", spec.gains.Kd, "N m s/rad");
}

}  // namespace armctl::scenario::kinds
