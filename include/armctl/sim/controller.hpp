#pragma once

// Controllers of the closed-loop simulations: u = Control(x), where x is the state the
// controller is given (the true state, or an observer's estimate).

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::sim {

/// What an optimising controller's solver did over a run (an MPC's QP, one per sample).
struct SolverReport {
  long steps = 0;                     ///< samples solved
  int max_iterations = 0;             ///< the most iterations of one sample
  double max_solve_seconds = 0.0;     ///< the longest solve, wall time, s
  long steps_at_iteration_limit = 0;  ///< samples that ended at the iteration limit
  long steps_softened = 0;            ///< samples whose solution violates its soft constraints
  long steps_stalled = 0;             ///< samples whose solver stopped short of optimal otherwise
  /// Samples whose solve took longer than the period, applied at the next sample (a run whose
  /// delay is the solve time; 0 otherwise).
  long steps_late = 0;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Joint torques for the state x, N m. Must be cheap and allocation-free.
  virtual Eigen::Vector2d Control(const model::Vector4d& x) const = 0;
  /// A controller with a state of its own across samples (an MPC's warm start and counts): a
  /// fresh one for one run, so that runs sharing a loop neither race nor see each other's
  /// state (Simulate runs it in place of this one). nullptr: stateless.
  virtual std::unique_ptr<Controller> ForRun() const { return nullptr; }
  /// The only period a digital controller runs at (an MPC's); nullopt: any, or continuous.
  virtual std::optional<double> sample_time() const { return std::nullopt; }
  /// Its solver's report over the run, or nullopt: it has none.
  virtual std::optional<SolverReport> solver_report() const { return std::nullopt; }
  /// The wall-clock time of the last Control call's solve, s (a controller that solves an
  /// optimisation per sample); nullopt for a law evaluated in negligible time.
  virtual std::optional<double> last_solve_seconds() const { return std::nullopt; }
};

/// Linear state feedback about an operating point, u = u0 - K (x - x0), optionally with
/// gravity compensation: u = G(q) - K (x - x0) (section 2.3; then u0 is not added).
class StateFeedbackController final : public Controller {
 public:
  /// K is 2 x 4. With a `gravity` model, the feedforward is G(q) at the current q.
  StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K, const model::Vector4d& x0,
                          const Eigen::Vector2d& u0);
  StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K, const model::Vector4d& x0,
                          const model::ArmParameters& gravity);
  Eigen::Vector2d Control(const model::Vector4d& x) const override;

 private:
  Eigen::Matrix<double, 2, 4> K_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
  bool compensate_gravity_ = false;
  model::ArmParameters p_;
};

}  // namespace armctl::sim
