// The "lqr" kind: a controller by lqr(A, B, Q, R, N) (dlqr on the ZOH model of a direct
// discrete design), an observer by duality with C (thesis sections 3.3 and 3.5).

#include "kinds.hpp"

namespace armctl::study::kinds {

ControllerDesign Design(ControllerDesign d, const DesignInput& /*in*/,
                        const scenario::LqrSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  control::LqrOptions options;
  options.N = spec.N;
  control::LqrResult r = m.sample_time ? control::DiscreteLqr(m.A, m.B, spec.Q, spec.R, options)
                                       : control::Lqr(m.A, m.B, spec.Q, spec.R, options);
  if (r.status == control::LqrStatus::kSuccess) {
    const bool discrete = d.sample_time.has_value();
    d.stable = Stable(r.closed_loop_poles, discrete);
    WarnUnstable(r.closed_loop_poles, false, discrete, &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ObserverDesign Design(ObserverDesign d, const DesignInput& /*in*/, const scenario::LqrSpec& spec) {
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  const bool discrete = d.sample_time.has_value();
  control::ObserverDesign r = discrete
                                  ? control::DiscreteLqrObserver(m.A, m.C, spec.Q, spec.R, d.form)
                                  : control::LqrObserver(m.A, m.C, spec.Q, spec.R);
  d.warnings = r.warnings;
  if (r.ok()) {
    d.stable = Stable(r.poles, discrete);
    WarnUnstable(r.poles, true, discrete, &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::LqrResult& r) {
  ControllerCapabilities c;
  c.status = r.status;
  c.message = &r.message;
  c.type = "lqr";
  c.law = AffineLaw{&r.K, d.linearization.x0, d.linearization.u0};
  c.K = &r.K;
  c.poles = &r.closed_loop_poles;
  c.operating_point = d.linearization.x0;
  c.riccati_P = &r.P;
  return c;
}

}  // namespace armctl::study::kinds
