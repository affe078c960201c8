// The "adaptive" kind's keys: lambda and Kd per joint, gamma and theta0 per base parameter of the
// robot (a number: every one); its target q* the controller's `at`.

#include "strategies/scenario.hpp"

#include <fmt/format.h>

#include "armctl/demand.hpp"
#include "armctl/ident/chain_base_parameters.hpp"
#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

KindRules Rules(Tag<AdaptiveSpec>, Role /*role*/) {
  KindRules r{"adaptive", {"at", "lambda", "Kd", "gamma", "theta0"}};
  r.any_arm = r.robot_only = true;
  return r;
}

AdaptiveSpec Read(TableReader& reader, Tag<AdaptiveSpec>, const ReadContext& context) {
  constexpr std::string_view type = "adaptive";
  RequireContinuousLaw(reader, context, type);
  ARMCTL_DEMAND(context.robot != nullptr, "adaptive: read on a [robot]");
  const Eigen::Index n = context.joints;
  // The robot's base parameters, the estimates' count (the design finds the same set).
  model::ChainDynamics dynamics(*context.robot);
  AdaptiveSpec spec;
  spec.base = ident::FindBaseParameters(dynamics);
  const Eigen::Index r = spec.base.rank;
  spec.gains.lambda = RequirePerJoint(reader, "lambda", n, type);
  spec.gains.Kd = RequirePerJoint(reader, "Kd", n, type);
  if (reader.Get("gamma") == nullptr) {
    reader.Fail("gamma", fmt::format("required for type \"adaptive\" (a number, or {} numbers: one "
                                     "per base parameter of the robot)",
                                     r));
  }
  spec.gains.gamma = *reader.NumberOrList("gamma", r, "one per base parameter");
  spec.gains.theta0 =
      reader.NumberOrList("theta0", r, "one per base parameter").value_or(Eigen::VectorXd::Zero(r));
  std::string why;
  if (control::CheckAdaptiveGains(spec.gains, n, r, &why) != control::TrackingLawStatus::kSuccess) {
    FailGains(reader, why);
  }
  return spec;
}

std::string ToToml(const AdaptiveSpec& spec) {
  return PerJointToml("lambda", spec.gains.lambda, "1/s") +
         PerJointToml("Kd", spec.gains.Kd, "N m s/rad") +
         PerJointToml("gamma", spec.gains.gamma, "one per base parameter") +
         PerJointToml("theta0", spec.gains.theta0, "the initial estimates");
}

}  // namespace armctl::scenario::kinds
