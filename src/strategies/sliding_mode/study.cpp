// The "sliding-mode" kind: u = ID(q, qd, qdd_d - Lambda e' - eta sat(s / phi))
// (control/sliding_mode.hpp), designed on a [robot]'s chain, its target q* the controller's `at`.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const SlidingModeDesignOn& r) {
  return [gains = r.gains](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::SlidingModeLaw>(arm, gains);
  };
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::SlidingModeSpec& spec) {
  ARMCTL_DEMAND(in.robot != nullptr, "sliding-mode: designed on a robot");
  SlidingModeDesignOn r;
  r.gains = spec.gains;

  std::string why;
  const control::TrackingLawStatus status =
      control::CheckSlidingModeGains(r.gains, in.robot->dof(), &why);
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
  b.Add("eta", "eta", r.gains.eta).unit = "rad/s^2";
  b.Add("boundary_layer", "boundary layer phi", r.gains.boundary_layer).unit = "rad/s";
  AddTrackingFacts(b, d, r.on);
  b.summary = fmt::format("u = ID(q, qd, qdd_d - Lambda e' - eta sat(s / phi)), q* = [{}]",
                          fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
