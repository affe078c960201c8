// The "mpc" kind: linear MPC on the ZOH model of the linearisation at `at` (control/mpc.hpp),
// planning within [actuators]'s torque limits (a [robot]'s efforts); its block in a 2-link loop
// solves one QP per sample (on a robot, study/mpc_chain_controller.hpp).

#include "strategies/study.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/control/mpc_terminal_set.hpp"
#include "armctl/demand.hpp"

namespace armctl::study::kinds {

namespace {

// An MPC in the 2-link simulator: a fresh controller per run (Controller::ForRun), whose
// solver counts the run reports.
class MpcLoopController final : public sim::Controller {
 public:
  MpcLoopController(const control::MpcResult& design, double sample_time)
      : design_(&design), sample_time_(sample_time), mpc_(design), u_(2) {}

  Eigen::Vector2d Control(const model::Vector4d& x) const override {
    mpc_.Step(x, u_);
    return u_;
  }
  std::unique_ptr<sim::Controller> ForRun() const override {
    return std::make_unique<MpcLoopController>(*design_, sample_time_);
  }
  std::optional<double> sample_time() const override { return sample_time_; }
  std::optional<sim::SolverReport> solver_report() const override {
    return SolverReportOf(mpc_.solver_report());
  }
  std::optional<double> last_solve_seconds() const override {
    return mpc_.solver_report().last_solve_seconds;
  }

 private:
  const control::MpcResult* design_;
  double sample_time_;
  // A run's solver state: Control is called once per sample of that run alone (ForRun).
  mutable control::MpcController mpc_;
  mutable Eigen::VectorXd u_;
};

}  // namespace

control::MpcOptions MpcOptionsOf(const scenario::MpcSpec& spec) {
  control::MpcOptions o;
  o.horizon = spec.horizon;
  o.torque_limit = spec.torque_limit;
  o.state_box = spec.state_box;
  o.soft_penalty = spec.soft_penalty;
  o.max_iterations = spec.max_iterations;
  return o;
}

void WarnUnplannedLimits(const DesignInput& in, const scenario::MpcSpec& spec,
                         const char* unlimited, std::vector<std::string>* warnings) {
  if (!spec.torque_limit) {
    warnings->push_back(fmt::format(
        "{}: {}",
        in.robot != nullptr ? "the robot file gives no joint an effort" : "no [actuators]",
        unlimited));
  }
  if (spec.rate_limit_unplanned) {
    warnings->emplace_back(
        "[actuators] rate_limit applies to its runs but is not planned for: the actuators slew "
        "the planned torques (the QP bounds the torques only)");
  }
  if (spec.velocity_limit_unplanned) {
    warnings->emplace_back(
        "[actuators] velocity_limit applies to its runs but is not planned for (a state_box "
        "plans the speeds, softly)");
  }
}

sim::SolverReport SolverReportOf(const control::MpcSolverReport& r) {
  sim::SolverReport q;
  q.steps = r.steps;
  q.max_iterations = r.max_iterations;
  q.max_solve_seconds = r.max_solve_seconds;
  q.steps_at_iteration_limit = r.steps_at_iteration_limit;
  q.steps_softened = r.steps_softened;
  q.steps_stalled = r.steps_stalled;
  return q;
}

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::MpcSpec& spec) {
  ARMCTL_DEMAND(d.sample_time.has_value(), "mpc: the scenario requires its sample_time");
  const DesignModel m = ModelFor(d.linearization.sys, d.sample_time);
  const control::MpcOptions o = MpcOptionsOf(spec);
  control::MpcResult r =
      control::DesignMpc(m.A, m.B, spec.Q, spec.R, d.linearization.x0, d.linearization.u0, o);
  if (r.ok()) {
    JudgePoles(r.closed_loop_poles, false, true, &d.stable, &d.warnings);
    WarnUnplannedLimits(
        in, spec, "the MPC plans without torque limits, and is then the discrete LQR", &d.warnings);
  }
  d.result = std::move(r);
  return d;
}

ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::MpcResult& r) {
  ControllerCapabilities c;
  c.status = r.status;
  c.message = &r.message;
  c.type = "mpc";
  c.law = MpcLaw{&r, nullptr};
  c.K = &r.K;
  c.poles = &r.closed_loop_poles;
  c.operating_point = d.linearization.x0;
  c.riccati_P = &r.P;
  return c;
}

std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::MpcResult& r) {
  ARMCTL_DEMAND(d.linearization.x0.size() == 4,
                fmt::format("'{}': an MPC of {} joints in the 2-link simulator", d.name,
                            d.linearization.u0.size()));
  return std::make_unique<MpcLoopController>(r, *d.sample_time);
}

BriefReport BriefOf(const ControllerDesign& d, const control::MpcResult& r) {
  BriefReport b = LinearBrief(d, r.K, r.closed_loop_poles);
  b.summary += fmt::format("; horizon {} samples, {} QP variables", r.horizon, r.variables());
  b.facts[0].label = "K (unconstrained first move)";
  b.Add("horizon", "horizon", r.horizon).unit = "samples";
  b.Add("torque_limit", "torque limit", r.torque_limit ? BriefValue(*r.torque_limit) : BriefValue())
      .unit = "N m";
  b.Add("soft_rows", "soft state-box rows", r.soft_rows());
  b.Add("max_iterations", "QP iterations per sample at most", r.max_iterations);
  b.Add("P", "", r.P);
  b.Add("riccati_residual", "relative Riccati residual (terminal cost)", r.riccati_residual, 3);
  // The terminal-set argument, of the prediction model (control/mpc_terminal_set.hpp).
  if (r.ok()) {
    const control::MpcTerminalSet t = control::TerminalSetOf(r);
    if (std::isinf(t.level)) {  // null in the JSON, words in the text
      b.Add("terminal_level", "", BriefValue());
      b.Add("terminal_certified_cost", "", BriefValue());
      b.Add("", "terminal set X_f",
            std::string("every state (nothing limits the DARE's law): its model is certified "
                        "everywhere"));
    } else {
      b.Add("terminal_level", "terminal set X_f, dx' P dx at most", t.level, 4).note =
          "at " + t.limited_by;
      b.Add("terminal_certified_cost",
            "certified on its model (not the arm) where the plan costs at most", t.certified_cost,
            4);
    }
  }
  return b;
}

}  // namespace armctl::study::kinds
