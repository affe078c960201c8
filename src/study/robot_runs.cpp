#include "robot_runs.hpp"

#include <fmt/format.h>

#include <optional>
#include <stdexcept>
#include <variant>

#include "armctl/demand.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/mujoco/mujoco_chain.hpp"
#include "armctl/overloaded.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/sim/metrics.hpp"
#include "armctl/study/mpc_chain_controller.hpp"
#include "armctl/study/tracking_controller.hpp"

namespace armctl::study::internal {

struct RobotPlant {
  model::SerialChain arm;
  std::optional<mujoco::MujocoChain> mujoco;
};

std::shared_ptr<RobotPlant> BuildRobotPlant(const model::SerialChain& arm,
                                            const scenario::SimulationSpec& spec) {
  auto plant = std::make_shared<RobotPlant>();
  plant->arm = arm;
  if (spec.plant == scenario::PlantKind::kMujoco) {
    // Without end stops, as the chain's own plants: the same arm on every plant.
    plant->mujoco.emplace(mujoco::ChainMjcf(arm, spec.mujoco_timestep, /*travel_limits=*/false),
                          arm.name);
  }
  return plant;
}

std::shared_ptr<RobotPlant> BuildRobotPlant(const scenario::Scenario& scenario,
                                            const scenario::SimulationSpec& spec) {
  return BuildRobotPlant(scenario.robot->chain, spec);
}

namespace {

// The run's options as the chain's simulators take them, on the plant's `arm`.
sim::ChainSimulationOptions ChainOptions(const scenario::SimulationSpec& spec,
                                         const model::SerialChain& arm) {
  const sim::SimulationOptions& o = spec.options;
  sim::ChainSimulationOptions c;
  c.t_end = o.t_end;
  c.output_dt = o.output_dt;
  c.rel_tol = o.rel_tol;
  c.abs_tol = o.abs_tol;
  c.torque_limit = spec.joint_torque_limit;
  if (o.sampling) {
    c.sample_time = o.sampling->sample_time;
    c.delay = o.sampling->delay;
    c.delay_is_solve_time = o.sampling->delay_is_solve_time;
    c.sensor = o.sampling->sensor;
  }
  c.state_bound = o.state_bound;
  c.max_steps = o.max_steps;
  c.disturbances = spec.disturbances;
  if (spec.payload) {
    c.plant_change =
        sim::PlantChange{spec.payload->start, model::WithPayload(arm, spec.payload->mass)};
  }
  return c;
}

// The run's controller: the design's law (linear feedback in error coordinates, a model-based
// tracking law, or an MPC solving a QP per sample) following the run's reference or holding the
// design's target; no torque without a controller. Its working memory is its own.
std::unique_ptr<sim::ChainController> ControllerOf(const ControllerDesign* controller,
                                                   const scenario::SimulationSpec& spec,
                                                   Eigen::Index n) {
  if (controller == nullptr) {
    return std::make_unique<TrackingController>(
        std::make_unique<control::AffineTrackingLaw>(Eigen::MatrixXd::Zero(n, 2 * n),
                                                     Eigen::VectorXd::Zero(n)),
        std::nullopt, Eigen::VectorXd::Zero(n));
  }
  const ControlLaw law = controller->law();
  const auto following = [&](std::unique_ptr<control::TrackingLaw> made) {
    return std::make_unique<TrackingController>(std::move(made), spec.reference,
                                                controller->linearization.x0.head(n));
  };
  const auto not_on_a_robot = [&]() -> std::unique_ptr<sim::ChainController> {
    ARMCTL_DEMAND(false, fmt::format("controller '{}': its law is the 2-link arm's (the scenario "
                                     "refuses it on a robot)",
                                     controller->name));
    return nullptr;
  };
  return std::visit(
      Overloaded{[&](const AffineLaw& l) -> std::unique_ptr<sim::ChainController> {
                   return following(std::make_unique<control::AffineTrackingLaw>(*l.K, l.u0));
                 },
                 [&](const TrackingLawOf& l) -> std::unique_ptr<sim::ChainController> {
                   return following(l.make());
                 },
                 [&](const PdGravityLaw&) { return not_on_a_robot(); },
                 [&](const PdcLaw&) { return not_on_a_robot(); },
                 [&](const MpcLaw& l) -> std::unique_ptr<sim::ChainController> {
                   // The design's arm predicts, whatever the plant's (a sampled arm, a payload).
                   if (l.linear != nullptr) {
                     ARMCTL_DEMAND(controller->chain && controller->sample_time,
                                   "an MPC on a robot: designed on its chain, at a period");
                     return std::make_unique<MpcChainController>(
                         *l.linear, *controller->chain, *controller->sample_time, spec.reference);
                   }
                   return std::make_unique<MpcChainController>(*l.nonlinear, spec.reference);
                 }},
      law);
}

// The first joint outside its travel and when, over the output grid.
std::optional<std::pair<int, double>> LeftTravel(const model::SerialChain& chain,
                                                 const sim::SimulationResult& r) {
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    for (size_t i = 0; i < chain.joints.size(); ++i) {
      const model::JointLimits& l = chain.joints[i].limits;
      const double q = r.x(k, static_cast<Eigen::Index>(i));
      if ((l.lower && q < *l.lower) || (l.upper && q > *l.upper)) {
        return std::pair{static_cast<int>(i) + 1, r.t(k)};
      }
    }
  }
  return std::nullopt;
}

// The chain's result as every run's: the output grid, the state, torque and estimate.
sim::SimulationResult AsSimulationResult(sim::ChainSimulationResult r) {
  sim::SimulationResult out;
  out.status = r.status;
  out.message = std::move(r.message);
  out.end_time = r.t.size() > 0 ? r.t(r.t.size() - 1) : 0.0;
  out.t = std::move(r.t);
  out.x = std::move(r.x);
  out.u = std::move(r.u);
  out.xhat = std::move(r.xhat);
  out.law_state = std::move(r.w);
  out.steps = r.steps;
  out.rhs_evaluations = r.rhs_evaluations;
  return out;
}

}  // namespace

void RunOnRobot(const DesignSet& designs, RobotPlant& plant, SimulationRun* run) {
  const scenario::SimulationSpec& spec = *run->spec;
  model::ChainDynamics dynamics(plant.arm);
  const Eigen::Index n = dynamics.dof();
  const ControllerDesign* controller =
      spec.controller ? designs.FindController(*spec.controller) : nullptr;
  const ObserverDesign* observer = spec.observer ? designs.FindObserver(*spec.observer) : nullptr;
  const std::unique_ptr<sim::ChainController> law = ControllerOf(controller, spec, n);
  const sim::ChainSimulationOptions options = ChainOptions(spec, plant.arm);
  sim::ChainLoopParts parts;
  std::optional<linear::ArmLinearization> linear_plant;
  long late = 0;  // samples whose solve outlasted the period (a delay of the solve time)
  if (observer != nullptr) {
    const control::ObserverDesign* luenberger = observer->luenberger();
    ARMCTL_DEMAND(luenberger != nullptr,
                  fmt::format("observer '{}': a robot runs Luenberger observers", observer->name));
    parts.observer = sim::ChainObserver{&observer->linearization, &luenberger->L, spec.xhat0};
  }
  try {
    // The linear plant: the plant's arm about the controller's configuration (a natural
    // response's: q = 0), held there by its own gravity.
    if (spec.plant == scenario::PlantKind::kLinear) {
      const Eigen::VectorXd at = controller != nullptr
                                     ? Eigen::VectorXd(controller->linearization.x0.head(n))
                                     : Eigen::VectorXd::Zero(n);
      linear_plant = linear::AsArmLinearization(linear::LinearizeChain(dynamics, at));
      parts.linear = &*linear_plant;
    }
    sim::ChainSimulationResult chain =
        plant.mujoco ? plant.mujoco->Simulate(*law, spec.x0, options,
                                              parts.observer ? &*parts.observer : nullptr)
                     : sim::SimulateChain(dynamics, *law, spec.x0, options, parts);
    late = chain.late_samples;
    run->result = AsSimulationResult(std::move(chain));
  } catch (const std::domain_error& e) {
    run->result = {};
    run->result.status = sim::SimulationStatus::kFailed;
    run->result.message = e.what();
    return;
  }
  run->target_is_final_sample = controller == nullptr;
  run->robot = true;
  run->left_travel = LeftTravel(plant.arm, run->result);
  if (run->result.law_state.size() > 0) run->result.law_state_name = law->state_name();
  run->result.solver = law->solver_report();
  if (run->result.solver) run->result.solver->steps_late = late;
  if (spec.reference) {
    // The desired angles on the output grid; the metrics' target is the reference's end.
    run->result.reference.resize(run->result.t.size(), n);
    for (Eigen::Index k = 0; k < run->result.t.size(); ++k) {
      run->result.reference.row(k) =
          control::DesiredAt(*spec.reference, run->result.t(k)).q.transpose();
    }
  }
  if (run->result.ok() && run->result.t.size() >= 2) {
    run->target = controller != nullptr ? controller->linearization.x0
                                        : Eigen::VectorXd(run->result.x.bottomRows(1).transpose());
    if (spec.reference) {
      const control::DesiredMotion end =
          control::DesiredAt(*spec.reference, run->result.t(run->result.t.size() - 1));
      run->target << end.q, end.qd;
    }
    sim::MetricsOptions mo;
    mo.torque_limit = spec.joint_torque_limit;
    run->metrics = sim::ComputeMetrics(run->result, run->target, mo);
  }
}

}  // namespace armctl::study::internal
