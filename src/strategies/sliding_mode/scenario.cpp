// The "sliding-mode" kind's keys: lambda, eta and boundary_layer per joint; its target q* the
// controller's `at`.

#include "strategies/scenario.hpp"

namespace armctl::scenario::kinds {

KindRules Rules(Tag<SlidingModeSpec>, Role /*role*/) {
  KindRules r{"sliding-mode", {"at", "lambda", "eta", "boundary_layer"}};
  r.any_arm = r.robot_only = true;
  return r;
}

SlidingModeSpec Read(TableReader& reader, Tag<SlidingModeSpec>, const ReadContext& context) {
  constexpr std::string_view type = "sliding-mode";
  RequireContinuousLaw(reader, context, type);
  const Eigen::Index n = context.joints;
  SlidingModeSpec spec;
  spec.gains.lambda = RequirePerJoint(reader, "lambda", n, type);
  spec.gains.eta = RequirePerJoint(reader, "eta", n, type);
  spec.gains.boundary_layer = RequirePerJoint(reader, "boundary_layer", n, type);
  std::string why;
  if (control::CheckSlidingModeGains(spec.gains, n, &why) != control::TrackingLawStatus::kSuccess) {
    FailGains(reader, why);
  }
  return spec;
}

std::string ToToml(const SlidingModeSpec& spec) {
  return PerJointToml("lambda", spec.gains.lambda, "1/s") +
         PerJointToml("eta", spec.gains.eta, "rad/s^2") +
         PerJointToml("boundary_layer", spec.gains.boundary_layer, "rad/s");
}

}  // namespace armctl::scenario::kinds
