// The "pd-gravity" kind: PD control with gravity compensation, u = G(q) - Kp (q - q*) - Kd dq
// (control/pd_gravity.hpp), its target q* the controller's `at`. Globally asymptotically stable
// on the exact model; its region of attraction is certified by its energy function
// (roa::CertifyPdGravity).

#include "strategies/study.hpp"

#include <fmt/format.h>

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

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& /*d*/,
                                                const PdGravityDesignOn& r) {
  model::Vector4d target;
  target << r.pd.target, 0.0, 0.0;
  return std::make_unique<sim::StateFeedbackController>(r.pd.K, target, r.arm);
}

BriefReport BriefOf(const ControllerDesign& d, const PdGravityDesignOn& r) {
  BriefReport b;
  b.Add("kp", "Kp (diagonal)", Eigen::VectorXd(r.pd.gains.kp)).unit = "N m/rad";
  b.Add("kd", "Kd (diagonal)", Eigen::VectorXd(r.pd.gains.kd)).unit = "N m s/rad";
  b.Add("target", "", Eigen::VectorXd(r.pd.target));
  // K is the law's linearisation at the target (what the poles are of).
  for (BriefFact& f : LinearBrief(d, r.pd.linearised_K, r.pd.closed_loop_poles).facts) {
    if (f.key == "K") f.label = "K, the law linearised at q*";
    b.facts.push_back(std::move(f));
  }
  b.summary =
      fmt::format("u = G(q) - Kp (q - q*) - Kd dq, q* = [{}, {}]", r.pd.target(0), r.pd.target(1));
  return b;
}

}  // namespace armctl::study::kinds
