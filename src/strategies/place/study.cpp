// The "place" kind: a controller by pole placement (z-plane placement on the ZOH model of a
// direct discrete design), an observer by placement of the error poles (thesis sections 3.2
// and 3.4).

#include "strategies/study.hpp"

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
    JudgePoles(r.achieved, false, d.sample_time.has_value(), &d.stable, &d.warnings);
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
  return WithLuenberger(std::move(d), std::move(r));
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d,
                                      const control::PlacementResult& r) {
  return AffineCapabilities(d, r.status, r.message, "place", r.K, r.achieved);
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::PlacementResult& r) {
  return AffineController(d, r.K);
}

BriefReport BriefOf(const ControllerDesign& d, const control::PlacementResult& r) {
  BriefReport b = LinearBrief(d, r.K, r.achieved);
  b.Add("requested_poles", "", r.requested);
  b.Add("eigenvector_condition", "eigenvector condition number", r.eigenvector_condition, 4);
  b.Add("max_relative_pole_error", "largest relative pole error", r.max_relative_error, 3);
  return b;
}

}  // namespace armctl::study::kinds
