// The "pd-gravity" kind: PD control with gravity compensation, u = G(q) - Kp (q - q*) - Kd dq
// (control/pd_gravity.hpp), its target q* the controller's `at`. Globally asymptotically stable
// on the exact model; its region of attraction is certified by its energy function
// (roa::CertifyPdGravity).

#include "kinds.hpp"

namespace armctl::study::kinds {

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::PdGravitySpec& spec) {
  const Eigen::Vector2d target = d.linearization.x0.head<2>();
  const control::PdGains gains =
      spec.gains ? *spec.gains
                 : control::PdGainsFromBandwidth(in.plant, target, spec.bandwidth, spec.damping);
  PdGravityDesignOn r{in.plant, control::DesignPdGravity(d.linearization, gains)};
  if (r.pd.ok()) JudgePoles(r.pd.closed_loop_poles, false, false, &d.stable, &d.warnings);
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const PdGravityDesignOn& r) {
  ControllerCapabilities c;
  c.status = r.pd.status;
  c.message = &r.pd.message;
  c.type = "pd-gravity";
  c.law = PdGravityLaw{&r};
  c.K = &r.pd.linearised_K;
  c.poles = &r.pd.closed_loop_poles;
  c.operating_point = d.linearization.x0;
  return c;
}

}  // namespace armctl::study::kinds
