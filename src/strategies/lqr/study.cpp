// The "lqr" kind: a controller by lqr(A, B, Q, R, N) (dlqr on the ZOH model of a direct
// discrete design), an observer by duality with C (thesis sections 3.3 and 3.5).

#include "strategies/study.hpp"

namespace armctl::study::kinds {

ControllerDesign Design(ControllerDesign d, const DesignInput& /*in*/,
                        const scenario::LqrSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  control::LqrOptions options;
  options.N = spec.N;
  control::LqrResult r = m.sample_time ? control::DiscreteLqr(m.A, m.B, spec.Q, spec.R, options)
                                       : control::Lqr(m.A, m.B, spec.Q, spec.R, options);
  if (r.status == control::LqrStatus::kSuccess) {
    JudgePoles(r.closed_loop_poles, false, d.sample_time.has_value(), &d.stable, &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ObserverDesign Design(ObserverDesign d, const DesignInput& /*in*/, const scenario::LqrSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  control::ObserverDesign r = d.sample_time
                                  ? control::DiscreteLqrObserver(m.A, m.C, spec.Q, spec.R, d.form)
                                  : control::LqrObserver(m.A, m.C, spec.Q, spec.R);
  return WithLuenberger(std::move(d), std::move(r));
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::LqrResult& r) {
  ControllerCapabilities c =
      AffineCapabilities(d, r.status, r.message, "lqr", r.K, r.closed_loop_poles);
  c.riccati_P = &r.P;
  return c;
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::LqrResult& r) {
  return AffineController(d, r.K);
}

BriefReport BriefOf(const ControllerDesign& d, const control::LqrResult& r) {
  BriefReport b = LinearBrief(d, r.K, r.closed_loop_poles);
  b.Add("P", "", r.P);
  b.Add("riccati_residual", "relative Riccati residual", r.relative_residual, 3);
  return b;
}

}  // namespace armctl::study::kinds
