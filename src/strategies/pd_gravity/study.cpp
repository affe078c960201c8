// The "pd-gravity" kind: PD control with gravity compensation, u = G(q) - Kp (q - q*) - Kd dq
// (control/pd_gravity.hpp), its target q* the controller's `at`. Globally asymptotically stable
// on the exact model; its region of attraction is certified by its energy function
// (roa::CertifyPdGravity).

#include "strategies/study.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace armctl::study::kinds {

namespace {

TrackingLawMaker LawOf(const ChainPdGravityDesignOn& r) {
  return [gains = r.gains](const model::SerialChain& arm) -> std::unique_ptr<control::TrackingLaw> {
    return std::make_unique<control::ChainPdGravityLaw>(arm, gains);
  };
}

// On a [robot]: the law on its chain, in the tracking kinds' frame (linearised at rest at q*).
ControllerDesign DesignOnChain(ControllerDesign d, const DesignInput& in,
                               const scenario::PdGravitySpec& spec) {
  ChainPdGravityDesignOn r;
  const Eigen::VectorXd target = d.linearization.x0.head(in.robot->dof());
  if (spec.chain_gains) {
    r.gains = *spec.chain_gains;
  } else {
    model::ChainDynamics dynamics(*in.robot);
    r.gains = control::ChainPdGainsFromBandwidth(dynamics, target, spec.bandwidth, spec.damping);
  }
  std::string why;
  control::TrackingLawStatus status = control::CheckChainPdGains(r.gains, in.robot->dof(), &why);
  if (status != control::TrackingLawStatus::kSuccess && !spec.chain_gains &&
      why.starts_with("kd") && r.gains.kd.minCoeff() <= 0.0) {
    why +=
        " (from the bandwidth: kd <= 0 means a joint's damping alone damps it more than "
        "asked: raise the bandwidth or give kp and kd)";
  }
  d = TrackingDesign(std::move(d), in, status, why, LawOf(r), /*judged_by_poles=*/true, &r.on);
  d.result = std::move(r);
  return d;
}

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::PdGravitySpec& spec) {
  if (in.robot != nullptr) return DesignOnChain(std::move(d), in, spec);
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

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const ChainPdGravityDesignOn& r) {
  return TrackingCapabilities(d, r.on, "pd-gravity", LawOf(r));
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const ChainPdGravityDesignOn& /*r*/) {
  return TrackingOnTwoLinkLoop(d);
}

BriefReport BriefOf(const ControllerDesign& d, const ChainPdGravityDesignOn& r) {
  BriefReport b;
  b.Add("kp", "Kp (diagonal)", r.gains.kp).unit = "N m/rad";
  b.Add("kd", "Kd (diagonal)", r.gains.kd).unit = "N m s/rad";
  AddTrackingFacts(b, d, r.on);
  b.summary = fmt::format("u = G(q) - Kp (q - q_d) - Kd (qd - qd_d), q* = [{}]",
                          fmt::join(r.on.target, ", "));
  return b;
}

}  // namespace armctl::study::kinds
