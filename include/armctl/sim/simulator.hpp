#pragma once

// Closed-loop simulation of plant + controller (+ observer) (thesis sections 2.3, 3.5, 4.6).

#include <Eigen/Core>
#include <optional>
#include <string>

#include "armctl/sim/controller.hpp"
#include "armctl/sim/observer.hpp"
#include "armctl/sim/plant.hpp"
#include "armctl/sim/sampling.hpp"

namespace armctl::sim {

enum class Integrator {
  kDopri5,  ///< adaptive Dormand-Prince 5(4) with dense output (Boost.Odeint)
  kRk4,     ///< classic fixed-step Runge-Kutta 4
};

/// An option out of its range: the field, named as a scenario names it, and why.
struct InvalidOption {
  std::string field;
  std::string reason;
};

struct SimulationOptions {
  double t_end = 2.0;       ///< s, > 0
  double output_dt = 1e-3;  ///< s, uniform output grid
  Integrator integrator = Integrator::kDopri5;
  double rel_tol = 1e-8;   ///< dopri5
  double abs_tol = 1e-10;  ///< dopri5
  double max_step = 0.0;   ///< s, dopri5; 0 means no limit
  double dt = 1e-4;        ///< s, rk4 step; output_dt must be a multiple of it
  std::optional<Eigen::Vector2d> velocity_limit;  ///< rad/s per joint: saturated integrator
  std::optional<Eigen::Vector2d> torque_limit;    ///< N m per joint: |u_i| <= limit_i
  /// N m/s per joint: a digital controller's torque changes by at most rate_i T from one sample
  /// to the next (from 0 before the first); needs `sampling`.
  std::optional<Eigen::Vector2d> rate_limit;
  double state_bound = 1e6;  ///< |x_i| beyond this ends the run as diverged
  long max_steps = 5'000'000;
  /// A digital controller (sampling.hpp): the controller and observer act at the sample
  /// instants and the torque is held. nullopt: a continuous loop.
  std::optional<Sampling> sampling;

  /// Runs whose output would exceed this many samples (t_end / output_dt + 1; 80 bytes each
  /// with an observer) are refused by Validate: about 80 MB, never an out-of-memory.
  static constexpr double kMaxOutputSamples = 1e6;

  /// The same run as a continuous loop: no sampling, and so no rate limit (a digital
  /// controller's slew).
  void DropSampling() {
    sampling.reset();
    rate_limit.reset();
  }

  /// The first option out of its range, or nullopt.
  std::optional<InvalidOption> Check() const;
  /// The sampling's fields (part of Check).
  std::optional<InvalidOption> CheckSampling(const Sampling& sampling) const;
  /// False, with *why = "field: reason", when an option is out of range.
  bool Validate(std::string* why = nullptr) const;
};

enum class SimulationStatus {
  kOk,
  kDiverged,  ///< non-finite state, state beyond state_bound, or too many steps
  kFailed,    ///< the plant engine reported an error
};

const char* ToString(SimulationStatus status);

/// The closed loop to simulate. controller and observer may be null (natural response; state
/// feedback on the true state).
struct ClosedLoop {
  PlantRef plant = static_cast<const OdePlant*>(nullptr);
  const Controller* controller = nullptr;
  const Observer* observer = nullptr;
  model::Vector4d x0 = model::Vector4d::Zero();
  model::Vector4d xhat0 = model::Vector4d::Zero();
};

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;    ///< one line, when not ok
  double end_time = 0.0;  ///< s: t_end, or when it diverged
  Eigen::VectorXd t;      ///< output grid up to end_time
  Eigen::MatrixXd x;      ///< rows of [q1, q2, q1dot, q2dot]
  Eigen::MatrixXd u;      ///< rows of [tau1, tau2] as applied (after saturation; held when sampled)
  Eigen::MatrixXd xhat;   ///< rows of the estimate; empty without observer
  /// Rows of the desired angles q_d (n) when the run follows a reference; empty otherwise.
  Eigen::MatrixXd reference;
  /// Rows of the controller's own state (an adaptive law's estimates), named law_state_name
  /// (CSV columns law_state_name1, ...); empty without one.
  Eigen::MatrixXd law_state;
  std::string law_state_name;
  /// An optimising controller's solver over the run (an MPC's); nullopt for the others.
  std::optional<SolverReport> solver;
  long steps = 0;  ///< accepted integrator (or physics) steps
  long rhs_evaluations = 0;
  Eigen::Vector2d time_at_velocity_limit = Eigen::Vector2d::Zero();  ///< s, per joint
  long velocity_limit_switches = 0;  ///< located entries into and exits from the limit
  bool ok() const { return status == SimulationStatus::kOk; }
};

/// Runs the closed loop from x0 (and xhat0) over [0, t_end].
/// ODE plants are integrated together with the observer; the controller acts in continuous
/// time. Stepped plants advance by their physics step with the input held (zero-order hold),
/// the observer following by RK4 over each step with y interpolated linearly.
/// The velocity limit is a saturated integrator: a joint that reaches +-limit is held there
/// (zero acceleration) until its free acceleration turns inward. The switches are events,
/// located by bisection on the dense output (dopri5) or on shortened steps (rk4), and the
/// integration restarts at each, so no step straddles a discontinuity. An initial velocity
/// beyond the limit is projected onto it.
/// @throws std::invalid_argument when the options or the initial states are invalid. A loop
/// without a plant is a contract violation (asserted).
SimulationResult Simulate(const ClosedLoop& loop, const SimulationOptions& options);

}  // namespace armctl::sim
