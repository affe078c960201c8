// The "computed-torque" kind: u = ID(q, qd, qdd_d - Kd e' - Kp e - Ki z)
// (control/computed_torque.hpp), designed on a [robot]'s chain, its target q* the controller's
// `at`.

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const ComputedTorqueDesignOn& r) {
  return [gains = r.gains](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::ComputedTorqueLaw>(arm, gains);
  };
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::ComputedTorqueSpec& spec) {
  ARMCTL_DEMAND(in.robot != nullptr, "computed-torque: designed on a robot");
  ComputedTorqueDesignOn r;
  r.gains = spec.gains;

  std::string why;
  const control::TrackingLawStatus status =
      control::CheckComputedTorqueGains(r.gains, in.robot->dof(), &why);
  d = TrackingDesign(std::move(d), in, status, why, LawOf(r), /*judged_by_poles=*/true, &r.on);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const ComputedTorqueDesignOn& r) {
  return TrackingCapabilities(d, r.on, "computed-torque", LawOf(r));
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const ComputedTorqueDesignOn& /*r*/) {
  return TrackingOnTwoLinkLoop(d);
}

BriefReport BriefOf(const ControllerDesign& d, const ComputedTorqueDesignOn& r) {
  BriefReport b;
  b.Add("Kp", "Kp", r.gains.Kp).unit = "1/s^2";
  b.Add("Kd", "Kd", r.gains.Kd).unit = "1/s";
  if (r.gains.Ki.size() > 0) b.Add("Ki", "Ki", r.gains.Ki).unit = "1/s^3";
  b.Add("error_poles", "error poles on the exact model",
        control::ComputedTorqueErrorPoles(r.gains));
  AddTrackingFacts(b, d, r.on);
  b.summary = fmt::format("u = ID(q, qd, qdd_d - Kd e' - Kp e - Ki z), q* = [{}]",
                          fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
