// The "sliding-mode" kind: u = ID(q, qd, qdd_d - Lambda e' - eta sat(s / phi))
// (control/sliding_mode.hpp), designed on a [robot]'s chain, its target q* the controller's `at`.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <numbers>
#include <optional>
#include <vector>

#include "armctl/demand.hpp"
#include "armctl/study/robustness.hpp"

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const SlidingModeDesignOn& r) {
  return [gains = r.gains](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::SlidingModeLaw>(arm, gains);
  };
}

// The arms a derived eta is checked against: the nominal one and the [uncertainty] box's
// vertices (up to kMaxVertexParameters parameters), else kSampledArms of its draws.
constexpr int kMaxVertexParameters = 6;
constexpr int kSampledArms = 64;

std::vector<model::SerialChain> UncertainArms(const model::SerialChain& nominal,
                                              const scenario::UncertaintySpec& u) {
  std::vector<model::SerialChain> arms = {nominal};
  const size_t k = u.parameters.size();
  if (k <= kMaxVertexParameters) {
    for (unsigned corner = 0; corner < (1u << k); ++corner) {
      std::vector<double> values(k);
      for (size_t i = 0; i < k; ++i) {
        values[i] = (corner >> i) & 1u ? u.parameters[i].max : u.parameters[i].min;
      }
      arms.push_back(SampledChain(nominal, u, values));
    }
  } else {
    for (int i = 0; i < kSampledArms; ++i) {
      arms.push_back(SampledChain(nominal, u, SampleParameters(u, u.seed, i)));
    }
  }
  return arms;
}

// The angles a derived eta covers: each joint's travel, a full turn about q* without one.
std::optional<control::SwitchingRegion> RegionOf(const model::SerialChain& arm,
                                                 const Eigen::VectorXd& target,
                                                 const scenario::SlidingModeSpec::DerivedEta& d,
                                                 std::string* why) {
  const Eigen::Index n = arm.dof();
  control::SwitchingRegion region{Eigen::VectorXd(n), Eigen::VectorXd(n), d.speed, d.acceleration};
  for (Eigen::Index i = 0; i < n; ++i) {
    const model::ChainJoint& joint = arm.joints[static_cast<size_t>(i)];
    if (joint.limits.lower && joint.limits.upper) {
      region.q_min(i) = *joint.limits.lower;
      region.q_max(i) = *joint.limits.upper;
    } else if (joint.type == model::JointType::kRevolute) {
      region.q_min(i) = target(i) - std::numbers::pi;
      region.q_max(i) = target(i) + std::numbers::pi;
    } else {
      *why = fmt::format("eta: joint {} is prismatic without travel limits: give eta", i + 1);
      return std::nullopt;
    }
  }
  return region;
}

// eta from [uncertainty] (control::DeriveSwitchingGain), into r->gains; the status and why.
control::TrackingLawStatus DeriveEta(const DesignInput& in, const Eigen::VectorXd& target,
                                     const scenario::SlidingModeSpec::DerivedEta& derived,
                                     SlidingModeDesignOn* r, std::string* why) {
  ARMCTL_DEMAND(in.uncertainty != nullptr, "sliding-mode: a derived eta has its [uncertainty]");
  const std::optional<control::SwitchingRegion> region = RegionOf(*in.robot, target, derived, why);
  if (!region) return control::TrackingLawStatus::kNoSwitchingGain;
  r->derived =
      control::DeriveSwitchingGain(*in.robot, UncertainArms(*in.robot, *in.uncertainty), *region);
  if (r->derived->status != control::TrackingLawStatus::kSuccess) {
    *why = "eta: " + r->derived->message;
    return r->derived->status;
  }
  r->gains.eta = r->derived->eta;
  return control::CheckSlidingModeGains(r->gains, in.robot->dof(), why);
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::SlidingModeSpec& spec) {
  ARMCTL_DEMAND(in.robot != nullptr, "sliding-mode: designed on a robot");
  SlidingModeDesignOn r;
  r.gains = spec.gains;

  std::string why;
  const control::TrackingLawStatus status =
      spec.derived_eta
          ? DeriveEta(in, d.linearization.x0.head(in.robot->dof()), *spec.derived_eta, &r, &why)
          : control::CheckSlidingModeGains(r.gains, in.robot->dof(), &why);
  d = TrackingDesign(std::move(d), in, status, why, LawOf(r), /*judged_by_poles=*/true, &r.on);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const SlidingModeDesignOn& r) {
  return TrackingCapabilities(d, r.on, "sliding-mode", LawOf(r));
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const SlidingModeDesignOn& /*r*/) {
  return TrackingOnTwoLinkLoop(d);
}

BriefReport BriefOf(const ControllerDesign& d, const SlidingModeDesignOn& r) {
  BriefReport b;
  b.Add("lambda", "lambda", r.gains.lambda).unit = "1/s";
  b.Add("eta", r.derived ? "eta (derived from [uncertainty])" : "eta", r.gains.eta).unit =
      "rad/s^2";
  if (r.derived && r.derived->status == control::TrackingLawStatus::kSuccess) {
    b.Add("eta_bound", "model error's bound on s'", r.derived->bound).unit = "rad/s^2";
    b.Add("inertia_error", "inertia error rho", r.derived->inertia_error);
    b.Add("eta_samples", "arms x states sampled", r.derived->arms * r.derived->states);
  }
  b.Add("boundary_layer", "boundary layer phi", r.gains.boundary_layer).unit = "rad/s";
  AddTrackingFacts(b, d, r.on);
  b.summary = fmt::format("u = ID(q, qd, qdd_d - Lambda e' - eta sat(s / phi)), q* = [{}]",
                          fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
