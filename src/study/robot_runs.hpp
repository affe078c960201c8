#pragma once

// The runs of a [robot] scenario (issue 37): the [[simulation]] tables on the chain's own plants
// (nonlinear, linear) or in MuJoCo, under the designs made on its linearisation.

#include <memory>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study::internal {

/// A run's plant: for MuJoCo its compiled model (BuildRobotPlant compiles it; the robustness
/// study builds one per sampled arm, on its worker threads).
struct RobotPlant;

/// The plant of `spec` on the arm `arm` (the scenario's robot, or one sampled about it): for
/// "mujoco" the chain as MJCF (mujoco::ChainMjcf) at the run's mujoco_timestep, the same arm the
/// chain's algorithms model. @throws std::invalid_argument when MuJoCo cannot build it.
std::shared_ptr<RobotPlant> BuildRobotPlant(const model::SerialChain& arm,
                                            const scenario::SimulationSpec& spec);

/// BuildRobotPlant on the scenario's own robot.
std::shared_ptr<RobotPlant> BuildRobotPlant(const scenario::Scenario& scenario,
                                            const scenario::SimulationSpec& spec);

/// Runs `run->spec` (run->skipped unset: its designs exist and succeeded) on the plant's arm
/// and measures it: the controller's affine law u = u0 - K (x - x0) (designed on the
/// scenario's robot), on the observer's estimate where the run has one; the linear plant is
/// the plant's arm linearised about the controller's configuration (a natural response's: q =
/// 0); the metrics' target is the controller's operating point (a natural response's final
/// sample).
void RunOnRobot(const DesignSet& designs, RobotPlant& plant, SimulationRun* run);

}  // namespace armctl::study::internal
