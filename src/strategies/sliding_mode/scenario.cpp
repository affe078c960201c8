// The "sliding-mode" kind's keys: lambda, eta and boundary_layer per joint; its target q* the
// controller's `at`.

#include "strategies/scenario.hpp"

#include <fmt/format.h>

#include <utility>

namespace armctl::scenario::kinds {

namespace {

// Without eta: the region its derivation covers, speed by default the file's velocity limits.
SlidingModeSpec::DerivedEta ReadDerivedEta(TableReader& reader, const ReadContext& context) {
  const Eigen::Index n = context.joints;
  SlidingModeSpec::DerivedEta d;
  if (auto v = reader.NumberOrList("speed", n, "rad/s per joint")) {
    d.speed = *v;
  } else {
    d.speed.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto& limit = context.robot->joints[static_cast<size_t>(i)].limits.velocity;
      if (!limit) {
        reader.Fail("speed", fmt::format("required without eta: joint {} has no velocity limit in "
                                         "the file (rad/s per joint the derived gain covers)",
                                         i + 1));
      }
      d.speed(i) = *limit;
    }
  }
  const auto acceleration = reader.NumberOrList("acceleration", n, "rad/s^2 per joint");
  if (!acceleration) {
    reader.Fail("acceleration",
                "required without eta (eta is then derived from [uncertainty]): the largest "
                "|qdd_d - lambda e'| (rad/s^2 per joint) the gain covers");
  }
  d.acceleration = *acceleration;
  for (const auto& [key, v] :
       {std::pair{"speed", &d.speed}, std::pair{"acceleration", &d.acceleration}}) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!((*v)(i) >= 0.0 && (*v)(i) <= control::kMaxTrackingGain)) {
        reader.Fail(key, fmt::format("entry {} must be in [0, {:g}] (got {})", i + 1,
                                     control::kMaxTrackingGain, (*v)(i)));
      }
    }
  }
  return d;
}

}  // namespace

KindRules Rules(Tag<SlidingModeSpec>, Role /*role*/) {
  KindRules r{"sliding-mode", {"at", "lambda", "eta", "boundary_layer", "speed", "acceleration"}};
  r.any_arm = r.robot_only = true;
  return r;
}

SlidingModeSpec Read(TableReader& reader, Tag<SlidingModeSpec>, const ReadContext& context) {
  constexpr std::string_view type = "sliding-mode";
  RequireContinuousLaw(reader, context, type);
  const Eigen::Index n = context.joints;
  SlidingModeSpec spec;
  spec.gains.lambda = RequirePerJoint(reader, "lambda", n, type);
  spec.gains.boundary_layer = RequirePerJoint(reader, "boundary_layer", n, type);
  if (auto eta = reader.NumberOrList("eta", n, "rad/s^2 per joint")) {
    spec.gains.eta = *eta;
    for (const char* key : {"speed", "acceleration"}) {
      reader.Forbid(key,
                    "a sliding-mode law with a given eta (omit eta to derive it from "
                    "[uncertainty] over a region)");
    }
  } else {
    spec.derived_eta = ReadDerivedEta(reader, context);
  }
  // A derived eta is checked by its design; the other gains here.
  control::SlidingModeGains checked = spec.gains;
  if (spec.derived_eta) checked.eta = Eigen::VectorXd::Ones(n);
  std::string why;
  if (control::CheckSlidingModeGains(checked, n, &why) != control::TrackingLawStatus::kSuccess) {
    FailGains(reader, why);
  }
  return spec;
}

std::string ToToml(const SlidingModeSpec& spec) {
  const std::string eta =
      spec.derived_eta ? PerJointToml("speed", spec.derived_eta->speed, "rad/s") +
                             PerJointToml("acceleration", spec.derived_eta->acceleration, "rad/s^2")
                       : PerJointToml("eta", spec.gains.eta, "rad/s^2");
  return PerJointToml("lambda", spec.gains.lambda, "1/s") + eta +
         PerJointToml("boundary_layer", spec.gains.boundary_layer, "rad/s");
}

}  // namespace armctl::scenario::kinds
