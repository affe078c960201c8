#pragma once

// A scenario is a whole study in one TOML file: the plant, and (in later modules) the
// controllers, observers and simulations run on it. See README.md for the format.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armctl/model/arm_parameters.hpp"
#include "armctl/scenario/scenario_error.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::scenario {

/// A design request: a [[controller]] or [[observer]] table. Linear types ("lqr", "place")
/// are designed on the linearisation at `at` (a configuration held by gravity torque); the
/// fuzzy types ("ts-pdc" for controllers, "ts" for observers) on a TS model over `box`.
struct LinearDesignSpec {
  std::string name;
  std::string type;                  ///< "lqr", "place", "ts-pdc" or "ts"
  Eigen::MatrixXd Q;                 ///< lqr: state weight, n x n symmetric PSD
  Eigen::MatrixXd R;                 ///< lqr: input (controller) or output (observer) weight, SPD
  std::optional<Eigen::MatrixXd> N;  ///< lqr (controller only): cross weight, n x m
  Eigen::VectorXcd poles;            ///< place: requested poles (conjugate pairs, each at most
                                     ///< 2 times)
  Eigen::Vector2d at = Eigen::Vector2d::Zero();  ///< rad, linearisation configuration
  // types "ts-pdc" and "ts"
  std::string ts_model = "thesis";          ///< "thesis", "exact" or "naive"
  model::Vector4d box{0.5, 0.5, 3.5, 3.5};  ///< |q1|, |q2| rad, |q1dot|, |q2dot| rad/s
  std::optional<double> decay;              ///< alpha; nullopt means "max" (bisection)
  std::optional<double> input_bound;        ///< N m, (4.31)
  std::optional<double> gain_bound;         ///< certified bound on every ||F_i||_2
  bool minimize_gain = false;               ///< gain_bound = "min": the gain-norm objective
  std::optional<model::Vector4d> ts_x0;     ///< initial-state condition (4.29)-(4.30)
  std::string conditions = "thesis";        ///< "thesis" or "tuan2001"
  std::string premises_from = "estimate";   ///< observers: "estimate" or "plant"
  int line = 0;                             ///< where the table starts, for messages
};

/// A [[simulation]] table: one closed-loop run.
struct SimulationSpec {
  std::string name;
  std::string plant = "nonlinear";                  ///< "linear", "nonlinear" or "mujoco"
  double mujoco_timestep = 1e-4;                    ///< s, the physics step of "mujoco"
  std::string controller = "none";                  ///< a controller's name, or "none"
  std::optional<std::string> observer;              ///< an observer's name
  model::Vector4d x0 = model::Vector4d::Zero();     ///< [rad, rad, rad/s, rad/s]
  model::Vector4d xhat0 = model::Vector4d::Zero();  ///< observer's initial estimate
  sim::SimulationOptions options;                   ///< t_end, integrator, limits, tolerances
  int line = 0;
};

/// The [sweep] table (thesis 4.6): decay rates of a fuzzy controller and observer over grids,
/// every pair simulated. Grids are [from, to, step].
struct SweepSpec {
  std::string controller;               ///< a "ts-pdc" controller, its decay replaced
  std::optional<std::string> observer;  ///< a "ts" observer, its decay replaced
  Eigen::Vector3d controller_decay{0.0, 1.0, 0.01};
  Eigen::Vector3d observer_decay{0.0, 1.0, 0.01};
  std::string plant = "nonlinear";
  model::Vector4d x0{0.5, 0.5, 0.0, 0.0};
  model::Vector4d xhat0 = model::Vector4d::Zero();
  sim::SimulationOptions options;  ///< t_end 1 s by default
  int line = 0;
};

struct Scenario {
  std::string name = "unnamed";               ///< short identifier, used in reports
  std::string description;                    ///< free text
  model::ArmParameters plant;                 ///< the [plant] table, defaults from Table 2.2
  std::vector<LinearDesignSpec> controllers;  ///< [[controller]] tables, in file order
  std::vector<LinearDesignSpec> observers;    ///< [[observer]] tables, in file order
  std::vector<SimulationSpec> simulations;    ///< [[simulation]] tables, in file order
  std::optional<SweepSpec> sweep;             ///< the [sweep] table
  std::string source;                         ///< where it was read from, for messages

  /// The controller or observer called `name`, or nullptr.
  const LinearDesignSpec* FindController(std::string_view name) const;
  const LinearDesignSpec* FindObserver(std::string_view name) const;
  const SimulationSpec* FindSimulation(std::string_view name) const;
};

/// Bounds on scenario text, checked before it is parsed: a scenario is a small file.
inline constexpr size_t kMaxScenarioBytes = 1 << 20;  ///< 1 MiB
inline constexpr int kMaxKeyParts = 16;               ///< parts of a dotted key or table header
inline constexpr int kMaxNesting = 32;                ///< depth of nested arrays and tables

/// Parses scenario text. `source_name` is used in error messages.
/// @throws ScenarioError naming file, line, key and reason for any bad input: TOML syntax,
///         unknown keys, wrong types, non-finite numbers, out-of-range parameters.
Scenario ParseScenario(std::string_view text, std::string_view source_name);

/// Reads and parses a scenario file: a regular file of at most kMaxScenarioBytes.
/// @throws ScenarioError, also when it cannot be read or is a folder, device or FIFO.
Scenario LoadScenarioFile(const std::filesystem::path& path);

/// The thesis scenario (scenarios/thesis.toml) as compiled into the library.
std::string_view ThesisScenarioText();

/// ParseScenario(ThesisScenarioText(), ...).
Scenario ThesisScenario();

/// The resolved scenario, every default filled in, as TOML that ParseScenario reads back to
/// the same study.
std::string ToToml(const Scenario& scenario);

}  // namespace armctl::scenario
