#include "robot_runs.hpp"

#include <fmt/format.h>

#include <optional>
#include <stdexcept>
#include <variant>

#include "armctl/demand.hpp"
#include "armctl/linear/chain_linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/mujoco/mujoco_chain.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/sim/metrics.hpp"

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

// The run's options as the chain's simulators take them.
sim::ChainSimulationOptions ChainOptions(const scenario::SimulationSpec& spec) {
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
    c.sensor = o.sampling->sensor;
  }
  c.state_bound = o.state_bound;
  c.max_steps = o.max_steps;
  return c;
}

// u = u0 - K (x - x0), or no torque without a controller; its scratch its own.
sim::ChainLaw AffineChainLaw(const ControllerDesign* controller, Eigen::Index n) {
  if (controller == nullptr) {
    return [n](double, const Eigen::VectorXd&, Eigen::VectorXd& u) { u.setZero(n); };
  }
  const ControlLaw law = controller->law();
  const auto* affine = std::get_if<AffineLaw>(&law);
  ARMCTL_DEMAND(affine != nullptr,
                fmt::format("controller '{}': a robot runs affine laws", controller->name));
  return [K = *affine->K, x0 = affine->x0, u0 = affine->u0, dx = Eigen::VectorXd(2 * n)](
             double, const Eigen::VectorXd& x, Eigen::VectorXd& u) mutable {
    dx = x - x0;
    u = u0;
    u.noalias() -= K * dx;
  };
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
  const sim::ChainLaw law = AffineChainLaw(controller, n);
  const sim::ChainSimulationOptions options = ChainOptions(spec);
  sim::ChainLoopParts parts;
  std::optional<linear::ArmLinearization> linear_plant;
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
    run->result = AsSimulationResult(
        plant.mujoco ? plant.mujoco->Simulate(law, spec.x0, options,
                                              parts.observer ? &*parts.observer : nullptr)
                     : sim::SimulateChain(dynamics, law, spec.x0, options, parts));
  } catch (const std::domain_error& e) {
    run->result = {};
    run->result.status = sim::SimulationStatus::kFailed;
    run->result.message = e.what();
    return;
  }
  run->target_is_final_sample = controller == nullptr;
  run->robot = true;
  run->left_travel = LeftTravel(plant.arm, run->result);
  if (run->result.ok() && run->result.t.size() >= 2) {
    run->target = controller != nullptr ? controller->linearization.x0
                                        : Eigen::VectorXd(run->result.x.bottomRows(1).transpose());
    run->metrics = sim::ComputeMetrics(run->result, run->target);
  }
}

}  // namespace armctl::study::internal
