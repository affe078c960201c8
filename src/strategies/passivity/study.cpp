// The "passivity" kind: u = M qr'' + C qr' + D qr' + G - Kd s (control/slotine_li.hpp), designed on
// a [robot]'s chain, its target q* the controller's `at`.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const PassivityDesignOn& r) {
  return [gains = r.gains](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::PassivityLaw>(arm, gains);
  };
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::PassivitySpec& spec) {
  ARMCTL_DEMAND(in.robot != nullptr, "passivity: designed on a robot");
  PassivityDesignOn r;
  r.gains = spec.gains;

  std::string why;
  const control::TrackingLawStatus status =
      control::CheckPassivityGains(r.gains, in.robot->dof(), &why);
  d = TrackingDesign(std::move(d), in, status, why, LawOf(r), /*judged_by_poles=*/true, &r.on);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const PassivityDesignOn& r) {
  return TrackingCapabilities(d, r.on, "passivity", LawOf(r));
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const PassivityDesignOn& /*r*/) {
  return TrackingOnTwoLinkLoop(d);
}

BriefReport BriefOf(const ControllerDesign& d, const PassivityDesignOn& r) {
  BriefReport b;
  b.Add("lambda", "lambda", r.gains.lambda).unit = "1/s";
  b.Add("Kd", "Kd", r.gains.Kd).unit = "N m s/rad";
  AddTrackingFacts(b, d, r.on);
  b.summary =
      fmt::format("u = M qr'' + C qr' + D qr' + G - Kd s, q* = [{}]", fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
