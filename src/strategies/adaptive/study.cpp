// The "adaptive" kind: u = Y theta^ - Kd s, theta^' = -Gamma Y' s (control/slotine_li.hpp),
// designed on a [robot]'s chain, its target q* the controller's `at`.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const AdaptiveDesignOn& r) {
  return [gains = r.gains,
          base = r.base](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::AdaptiveLaw>(arm, base, gains);
  };
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::AdaptiveSpec& spec) {
  ARMCTL_DEMAND(in.robot != nullptr, "adaptive: designed on a robot");
  AdaptiveDesignOn r;
  r.gains = spec.gains;
  r.base = spec.base;  // the reader's, of the same robot
  std::string why;
  const control::TrackingLawStatus status =
      control::CheckAdaptiveGains(r.gains, in.robot->dof(), r.base.rank, &why);
  d = TrackingDesign(std::move(d), in, status, why, LawOf(r), /*judged_by_poles=*/false, &r.on);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const AdaptiveDesignOn& r) {
  return TrackingCapabilities(d, r.on, "adaptive", LawOf(r));
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const AdaptiveDesignOn& /*r*/) {
  return TrackingOnTwoLinkLoop(d);
}

BriefReport BriefOf(const ControllerDesign& d, const AdaptiveDesignOn& r) {
  BriefReport b;
  b.Add("lambda", "lambda", r.gains.lambda).unit = "1/s";
  b.Add("Kd", "Kd", r.gains.Kd).unit = "N m s/rad";
  b.Add("gamma", "Gamma (diagonal)", r.gains.gamma);
  b.Add("theta0", "initial estimates", r.gains.theta0);
  b.Add("base_parameters", "base parameters", fmt::format("{}", fmt::join(r.base.names, ", ")));
  AddTrackingFacts(b, d, r.on);
  b.summary = fmt::format("u = Y theta^ - Kd s, theta^' = -Gamma Y' s, q* = [{}]",
                          fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
