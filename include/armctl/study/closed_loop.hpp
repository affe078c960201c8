#pragma once

// The one place a closed loop (plant + controller + observer + limits) is assembled from
// designs: simulate, sweep, validate and reproduce all build their runs here.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "armctl/mujoco/mujoco_plant.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/observer.hpp"
#include "armctl/sim/simulator.hpp"
#include "armctl/study/design.hpp"

namespace armctl::study {

/// The upright configuration q = 0: the designs' default operating point, and the point a
/// natural response's linear plant is linearised at.
inline Eigen::Vector2d UprightConfiguration() { return Eigen::Vector2d::Zero(); }

/// Compiled MuJoCo models, one per time step, shared by every run of a batch (no reload per
/// run). Thread-safe.
class MujocoModelCache {
 public:
  std::shared_ptr<const mujoco::MujocoModel> Get(const model::ArmParameters& arm, double timestep);

 private:
  std::mutex mutex_;
  std::map<double, std::shared_ptr<const mujoco::MujocoModel>> models_;
};

/// What a closed loop is made of. The designs must have succeeded.
struct LoopRequest {
  scenario::PlantKind plant = scenario::PlantKind::kNonlinear;
  double mujoco_timestep = 1e-4;                 ///< s, for the MuJoCo plant
  const ControllerDesign* controller = nullptr;  ///< null: the natural response
  const ObserverDesign* observer = nullptr;      ///< null: feedback of the true state
};

/// A closed loop that owns its parts.
struct BuiltLoop {
  std::unique_ptr<sim::OdePlant> ode_plant;  ///< one of the two plants is set
  std::unique_ptr<sim::SteppedPlant> stepped_plant;
  std::unique_ptr<sim::Controller> controller;
  std::unique_ptr<sim::Observer> observer;
  /// The metrics' reference: the controller's operating point; nullopt for a natural response
  /// (then the final sample, as lsiminfo).
  std::optional<model::Vector4d> target;
  /// A TS-fuzzy controller's model box (the metrics record when a run leaves it).
  std::optional<model::Vector4d> validity_box;

  /// The simulator's view of the loop from (x0, xhat0).
  sim::ClosedLoop View(const model::Vector4d& x0, const model::Vector4d& xhat0) const;
};

/// Assembles the loop. A design that failed is a contract violation (callers check first, see
/// MissingDesign). @throws std::invalid_argument when MuJoCo cannot build the arm.
BuiltLoop BuildLoop(const model::ArmParameters& arm, const LoopRequest& request,
                    MujocoModelCache* mujoco);

/// The observer of `design` as a digital controller sampling at `sample_time` runs it: a
/// direct discrete design as it is (it must be designed for that period: asserted), a
/// continuous one discretised (sim::ZohLuenbergerObserver, fuzzy::ZohTsObserver). The design
/// must have succeeded.
std::unique_ptr<sim::DiscreteObserver> DigitalObserver(const ObserverDesign& design,
                                                       double sample_time);

/// Why a run cannot be made (a design it needs failed: "controller 'k': ..."), or nullopt.
std::optional<std::string> MissingDesign(const DesignSet& designs,
                                         const std::optional<std::string>& controller,
                                         const std::optional<std::string>& observer);

}  // namespace armctl::study
