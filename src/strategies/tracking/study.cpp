// What the model-based tracking kinds share in the study layer: their design from a gain check
// and a law, their capabilities (a TrackingLawOf: each run builds its own law) and the facts of
// their brief reports.

#include "strategies/study.hpp"

#include <fmt/format.h>

#include "armctl/demand.hpp"
#include "armctl/linalg/decompositions.hpp"

namespace armctl::study::kinds {

ControllerDesign TrackingDesign(ControllerDesign d, const DesignInput& in,
                                control::TrackingLawStatus status, const std::string& why,
                                const TrackingLawMaker& make, bool judged_by_poles,
                                TrackingDesignOn* on) {
  ARMCTL_DEMAND(in.robot != nullptr, fmt::format("controller '{}': designed on a robot", d.name));
  const Eigen::Index n = in.robot->dof();
  on->arm = *in.robot;
  on->status = status;
  on->message = status == control::TrackingLawStatus::kSuccess ? std::string() : why;
  on->target = d.linearization.x0.head(n);
  if (status != control::TrackingLawStatus::kSuccess) return d;
  // The law linearised at rest at q*, on the arm the chain's linearisation models.
  const std::unique_ptr<control::TrackingLaw> law =
      make(control::WithoutCoulombFriction(*in.robot));
  const control::LinearisedLaw lin = control::Linearise(*law, on->target);
  on->linearised_K = lin.K;
  const linear::StateSpace& sys = d.linearization.sys;
  const Eigen::Index m = lin.Kw.cols();
  Eigen::MatrixXd loop(2 * n + m, 2 * n + m);
  loop << sys.A - sys.B * lin.K, -sys.B * lin.Kw, lin.Wx, lin.Ww;
  on->closed_loop_poles = loop.eigenvalues();
  on->law_states = m;
  // The target is the loop's equilibrium only when the law, with its initial state, holds it.
  const double miss = (lin.u_star - d.linearization.u0).cwiseAbs().maxCoeff();
  if (miss > 1e-6 * (1.0 + d.linearization.u0.cwiseAbs().maxCoeff()) ||
      (m > 0 && lin.r_star.cwiseAbs().maxCoeff() > 1e-9)) {
    d.warnings.push_back(fmt::format(
        "with its initial state the law does not hold q* (its torque there is {:.4g} N m off the "
        "holding torque): the poles are of its linearisation at q*, not about an equilibrium",
        miss));
  }
  if (judged_by_poles) {
    JudgePoles(on->closed_loop_poles, false, false, &d.stable, &d.warnings);
  } else {
    d.stable = true;
  }
  return d;
}

ControllerCapabilities TrackingCapabilities(const ControllerDesign& d, const TrackingDesignOn& on,
                                            const char* type, const TrackingLawMaker& make) {
  ControllerCapabilities c;
  c.status = on.status;
  c.message = &on.message;
  c.type = type;
  c.law = TrackingLawOf{[make, arm = on.arm] { return make(arm); }};
  c.K = &on.linearised_K;
  c.poles = &on.closed_loop_poles;
  c.operating_point = d.linearization.x0;
  c.own_state = on.law_states > 0;
  return c;
}

std::unique_ptr<sim::Controller> TrackingOnTwoLinkLoop(const ControllerDesign& d) {
  ARMCTL_DEMAND(false, fmt::format("controller '{}' ({}): a tracking kind runs on a robot's chain, "
                                   "not in a 2-link loop",
                                   d.name, d.type()));
  return nullptr;
}

void AddTrackingFacts(BriefReport& b, const ControllerDesign& d, const TrackingDesignOn& on) {
  b.Add("target", "target q*", on.target).unit = "rad";
  for (BriefFact& f : LinearBrief(d, on.linearised_K, on.closed_loop_poles).facts) {
    if (f.key == "K") f.label = "K, the law linearised at rest at q*";
    if (f.key == "at") continue;
    b.facts.push_back(std::move(f));
  }
}

}  // namespace armctl::study::kinds
