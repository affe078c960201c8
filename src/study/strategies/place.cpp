// The "place" kind: a controller by pole placement (z-plane placement on the ZOH model of a
// direct discrete design), an observer by placement of the error poles (thesis sections 3.2
// and 3.4).

#include "kinds.hpp"

namespace armctl::study::kinds {

namespace {

// The poles a placement asks for in the design model's plane: s-plane poles of a discrete
// design map to z = exp(s T).
Eigen::VectorXcd PolesFor(const DesignModel& m, const scenario::PlaceSpec& k) {
  if (!m.sample_time || k.z_plane) return k.poles;
  return (k.poles * *m.sample_time).array().exp().matrix();
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& /*in*/,
                        const scenario::PlaceSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  control::PlacementResult r = control::PlacePoles(m.A, m.B, PolesFor(m, spec));
  d.warnings = r.warnings;
  if (r.status == control::PlacementStatus::kSuccess) {
    const bool discrete = d.sample_time.has_value();
    d.stable = Stable(r.achieved, discrete);
    WarnUnstable(r.achieved, false, discrete, &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ObserverDesign Design(ObserverDesign d, const DesignInput& /*in*/,
                      const scenario::PlaceSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  const bool discrete = d.sample_time.has_value();
  d.requested_poles = PolesFor(m, spec);
  control::ObserverDesign r =
      discrete ? control::DiscretePlaceObserver(m.A, m.C, d.requested_poles, d.form)
               : control::PlaceObserver(m.A, m.C, d.requested_poles);
  d.warnings = r.warnings;
  if (r.ok()) {
    d.stable = Stable(r.poles, discrete);
    WarnUnstable(r.poles, true, discrete, &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d,
                                      const control::PlacementResult& r) {
  ControllerCapabilities c;
  c.status = r.status;
  c.message = &r.message;
  c.type = "place";
  c.law = AffineLaw{&r.K, d.linearization.x0, d.linearization.u0};
  c.K = &r.K;
  c.poles = &r.achieved;
  c.operating_point = d.linearization.x0;
  return c;
}

}  // namespace armctl::study::kinds
