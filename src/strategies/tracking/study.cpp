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
                                const std::function<std::unique_ptr<control::TrackingLaw>()>& make,
                                TrackingDesignOn* on) {
  ARMCTL_DEMAND(in.robot != nullptr, fmt::format("controller '{}': designed on a robot", d.name));
  const Eigen::Index n = in.robot->dof();
  on->arm = *in.robot;
  on->status = status;
  on->message = status == control::TrackingLawStatus::kSuccess ? std::string() : why;
  on->target = d.linearization.x0.head(n);
  if (status != control::TrackingLawStatus::kSuccess) return d;
  // The law linearised at rest at q*, and the poles of the chain's linearisation under it.
  const std::unique_ptr<control::TrackingLaw> law = make();
  on->linearised_K = control::LinearisedGain(*law, on->target);
  const linear::StateSpace& sys = d.linearization.sys;
  on->closed_loop_poles = Eigen::MatrixXd(sys.A - sys.B * on->linearised_K).eigenvalues();
  JudgePoles(on->closed_loop_poles, false, false, &d.stable, &d.warnings);
  return d;
}

ControllerCapabilities TrackingCapabilities(
    const ControllerDesign& d, const TrackingDesignOn& on, const char* type,
    std::function<std::unique_ptr<control::TrackingLaw>()> make) {
  ControllerCapabilities c;
  c.status = on.status;
  c.message = &on.message;
  c.type = type;
  c.law = TrackingLawOf{&on, std::move(make)};
  c.K = &on.linearised_K;
  c.poles = &on.closed_loop_poles;
  c.operating_point = d.linearization.x0;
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
