// The "nmpc" kind: nonlinear MPC of the arm (the 2-link [plant] or a [robot]'s chain) by
// real-time iterations (control/nmpc.hpp), at the target `at` with the terminal cost of its ZOH
// linearisation there, within [actuators]'s torque limits (a [robot]'s efforts); its block in a
// 2-link loop makes one Gauss-Newton QP per sample (on a robot,
// study/mpc_chain_controller.hpp).

#include "strategies/study.hpp"

#include <fmt/format.h>

#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

// An NMPC in the 2-link simulator: a fresh controller (its trajectory) per run.
class NmpcLoopController final : public sim::Controller {
 public:
  explicit NmpcLoopController(const control::NmpcResult& design)
      : design_(&design), nmpc_(design) {}

  Eigen::Vector2d Control(const model::Vector4d& x) const override { return nmpc_.Step(x); }
  std::unique_ptr<sim::Controller> ForRun() const override {
    return std::make_unique<NmpcLoopController>(*design_);
  }
  std::optional<double> sample_time() const override { return design_->sample_time; }
  std::optional<sim::SolverReport> solver_report() const override {
    return SolverReportOf(nmpc_.solver_report());
  }
  std::optional<double> last_solve_seconds() const override {
    return nmpc_.solver_report().last_solve_seconds;
  }

 private:
  const control::NmpcResult* design_;
  // A run's trajectory: Control is called once per sample of that run alone (ForRun).
  mutable control::NmpcController nmpc_;
};

}  // namespace

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::NmpcSpec& spec) {
  ARMCTL_DEMAND(d.sample_time.has_value(), "nmpc: the scenario requires its sample_time");
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  const control::MpcOptions o = MpcOptionsOf(spec);
  // The arm it predicts with: the [robot]'s chain without its Coulomb friction (as the chain's
  // linearisation leaves it out), or the 2-link [plant].
  const control::NmpcArm arm = in.robot != nullptr
                                   ? control::NmpcArm(control::WithoutCoulombFriction(*in.robot))
                                   : control::NmpcArm(in.plant);
  control::NmpcResult r = control::DesignNmpc(arm, d.linearization.x0, d.linearization.u0, m.A, m.B,
                                              *d.sample_time, spec.Q, spec.R, o);
  if (r.ok()) {
    JudgePoles(r.closed_loop_poles, false, true, &d.stable, &d.warnings);
    WarnUnplannedLimits(in, spec, "the NMPC plans without torque limits", &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::NmpcResult& r) {
  ControllerCapabilities c;
  c.status = r.status;
  c.message = &r.message;
  c.type = "nmpc";
  c.law = MpcLaw{nullptr, &r};
  c.K = &r.K;
  c.poles = &r.closed_loop_poles;
  c.operating_point = d.linearization.x0;
  c.riccati_P = nullptr;  // P is the terminal cost of the linearisation, not of this loop
  return c;
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::NmpcResult& r) {
  ARMCTL_DEMAND(d.linearization.x0.size() == 4,
                fmt::format("'{}': an NMPC of {} joints in the 2-link simulator", d.name,
                            d.linearization.u0.size()));
  return std::make_unique<NmpcLoopController>(r);
}

BriefReport BriefOf(const ControllerDesign& d, const control::NmpcResult& r) {
  BriefReport b = LinearBrief(d, r.K, r.closed_loop_poles);
  b.summary +=
      fmt::format("; horizon {} samples, RK4 with {} substeps per sample", r.horizon, r.substeps);
  b.facts[0].label = "K (its linearisation at the target)";
  b.Add("horizon", "horizon", r.horizon).unit = "samples";
  b.Add("substeps", "RK4 substeps per sample", r.substeps);
  b.Add("torque_limit", "torque limit", r.torque_limit ? BriefValue(*r.torque_limit) : BriefValue())
      .unit = "N m";
  b.Add("soft_rows", "soft state-box rows",
        r.state_box ? static_cast<int>(2 * r.states() * r.horizon) : 0);
  b.Add("state_box", "soft state box", r.state_box ? BriefValue(*r.state_box) : BriefValue()).unit =
      "rad, rad/s";
  b.Add("max_iterations", "QP iterations per sample at most", r.max_iterations);
  b.Add("P", "", Eigen::MatrixXd(r.P));
  b.Add("riccati_residual", "relative Riccati residual (terminal cost)", r.riccati_residual, 3);
  return b;
}

}  // namespace armctl::study::kinds
