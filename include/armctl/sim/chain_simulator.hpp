#pragma once

// Closed-loop simulation of a serial chain of n joints (model/chain_dynamics.hpp) under a
// state-feedback law (issue 37): the n-joint counterpart of sim/simulator.hpp's continuous
// loop, for the arms read from URDF or MJCF. Adaptive Dormand-Prince 5(4) with dense output
// (Boost.Odeint) on x = [q; qd], the torque clamped to the actuators' limits; continuous, or a
// digital controller whose instants end the integrator's steps.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/sim/sampling.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::sim {

/// A torque on one joint from outside the controller (a push, a contact, a tool's reaction):
/// `torque` N m (N) on joint `joint` (0-based) for t in [start, start + duration), added to the
/// motor's; duration infinity makes it a step to the run's end. The run switches it on and off
/// at its edges only (the integrator stops there), never within a step.
struct JointDisturbance {
  int joint = 0;
  double start = 0.0;     ///< s, >= 0
  double duration = 0.0;  ///< s, > 0
  double torque = 0.0;    ///< N m (N), |torque| <= kMaxDisturbance
};
inline constexpr size_t kMaxDisturbances = 1000;  ///< per run: each edge restarts the integrator
/// The shortest pulse, s: shorter, its end would round onto its start.
inline constexpr double kMinDisturbanceDuration = 1e-6;
inline constexpr double kMaxDisturbance = 1e5;  ///< N m (N): beyond any arm's

/// From `start` on, the plant is `arm` (the same joints with other masses: a payload picked up
/// or put down during the run).
struct PlantChange {
  double start = 0.0;  ///< s, in [0, t_end]
  model::SerialChain arm;
};

struct ChainSimulationOptions {
  double t_end = 3.0;       ///< s, > 0
  double output_dt = 1e-2;  ///< s, > 0: the uniform output grid
  double rel_tol = 1e-8;    ///< dopri5, > 0
  double abs_tol = 1e-10;   ///< dopri5, > 0
  /// N m (N) per joint, > 0: |u_i| <= limit_i (+inf: that joint unlimited). nullopt: unlimited.
  std::optional<Eigen::VectorXd> torque_limit;
  /// s, > 0: a digital controller. The law is evaluated at t = k T on the state there and its
  /// (clamped) torque held until the next instant (zero-order hold). nullopt: a continuous loop.
  std::optional<double> sample_time;
  /// s, in [0, sample_time], a digital controller's only: the torque computed at t_k applies
  /// from t_k + delay (the previous one held until then; zero before the first).
  double delay = 0.0;
  /// A digital controller's only, with delay 0: each sample's torque applies after that
  /// sample's measured solve time (ChainController::last_solve_seconds), at most one period; a
  /// longer solve's at the next sample, counted in the result's late_samples. MuJoCo rounds the
  /// arrival to its physics step.
  bool delay_is_solve_time = false;
  /// A digital controller's sensors (sim/sampling.hpp): the angles quantised, noise on every
  /// state (noise_std 2n entries, or all zero), velocities measured or differenced. The law
  /// and the observer read the sensor, not the state. Default: exact.
  SensorModel sensor;
  double state_bound = 1e6;  ///< |x_i| beyond this ends the run as diverged
  long max_steps = 5'000'000;
  /// External torques during the run. The integrator stops at each one's start and end, so that
  /// no step straddles an edge. On the linear plant they enter through B.
  std::vector<JointDisturbance> disturbances;
  /// The plant's arm changing during the run (the nonlinear plant's only); the integrator stops
  /// at the change.
  std::optional<PlantChange> plant_change;

  /// False, with *why = "field: reason", when an option is out of range (`dof`: the chain's).
  bool Validate(int dof, std::string* why = nullptr) const;
};

/// u = law(t, x): the torque for the state x = [q; qd] (2n entries, u n entries, written in
/// place).
using ChainLaw = std::function<void(double t, const Eigen::VectorXd& x, Eigen::VectorXd& u)>;

/// A controller of the chain with a state of its own w (an integral action, an adaptive law's
/// estimates; none for most): u = Torque(t, x, w), w' = Rate(t, x, w). A continuous loop
/// integrates w with the plant. A digital controller computes u_k = Torque(t_k, y_k, w_k) on its
/// reading y_k and its rate r_k = Rate(t_k, y_k, w_k); at the next sample w_{k+1} = w_k + T r_k
/// (forward Euler, what a board runs), so that w is held, as the torque is, between samples.
/// Not for concurrent use: a run has its own.
class ChainController {
 public:
  virtual ~ChainController() = default;
  /// The size of w; 0 without one.
  virtual Eigen::Index state_size() const { return 0; }
  /// w at the start of the run (state_size() entries).
  virtual Eigen::VectorXd InitialState() const { return Eigen::VectorXd(); }
  /// u (n, written in place) at time t and state x (2n: the state, the reading or the estimate).
  virtual void Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                      Eigen::VectorXd& u) = 0;
  /// w' (state_size() entries, written in place).
  virtual void Rate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                    Eigen::VectorXd& wdot);
  /// The prefix of w's CSV columns; empty without a state.
  virtual std::string state_name() const { return ""; }
  /// An optimising controller's solver over the run so far (an MPC's); nullopt for the others.
  virtual std::optional<SolverReport> solver_report() const { return std::nullopt; }
  /// The wall time of the last Torque's solve, s (an MPC's); nullopt for the others.
  virtual std::optional<double> last_solve_seconds() const { return std::nullopt; }
};

/// A ChainLaw as a controller without a state of its own.
class LawController final : public ChainController {
 public:
  explicit LawController(ChainLaw law) : law_(std::move(law)) {}
  void Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& /*w*/,
              Eigen::VectorXd& u) override {
    law_(t, x, u);
  }

 private:
  ChainLaw law_;
};

/// A Luenberger observer of the chain's joint angles: xhat' = A (xhat - x0) + B (u - u0)
/// + L (q - qhat) on `model`'s linearisation, integrated with the plant; the law then acts on
/// xhat, not on x. In a digital loop q is the last sample's reading, held as the torque is (the
/// 2-link simulator's continuous observer on held measurements).
struct ChainObserver {
  const linear::ArmLinearization* model = nullptr;  ///< 2n states, n inputs
  const Eigen::MatrixXd* L = nullptr;               ///< 2n x n
  Eigen::VectorXd xhat0;                            ///< 2n
};

/// A chain's observer over one step h of a stepped plant (MuJoCo's), its torque and reading
/// held: the exact solution of its linear ODE, e = xhat - x0 under e' = (A - L C) e + B (u - u0)
/// + L (y - q0), by the zero-order hold of that system.
class HeldObserverStep {
 public:
  /// @throws std::invalid_argument when the observer's parts are missing or not of one chain's
  /// sizes, or h <= 0.
  HeldObserverStep(const ChainObserver& observer, double h);

  /// xhat after h from xhat, the torque u (n) and the angles read y (n) held over the step.
  void Advance(const Eigen::VectorXd& u, const Eigen::VectorXd& y, Eigen::VectorXd& xhat);

 private:
  Eigen::MatrixXd phi_, gamma_;
  Eigen::VectorXd x0_, u0_, e_, w_;
};

/// What a chain's loop has besides the law: the plant is the nonlinear chain unless `linear`
/// gives its linearisation (x' = A (x - x0) + B (u - u0)); an observer where given.
struct ChainLoopParts {
  const linear::ArmLinearization* linear = nullptr;
  std::optional<ChainObserver> observer;
};

struct ChainSimulationResult {
  SimulationStatus status = SimulationStatus::kOk;
  std::string message;   ///< empty when kOk, else one line
  Eigen::VectorXd t;     ///< s, the output grid (to where the run ended)
  Eigen::MatrixXd x;     ///< samples x 2n: q then qd
  Eigen::MatrixXd u;     ///< samples x n: the applied (clamped) torque
  Eigen::MatrixXd xhat;  ///< samples x 2n: the observer's estimate; empty without one
  /// samples x state_size(): the controller's own state (ChainController), in a digital loop
  /// the one the last sample's torque was computed with; empty without one.
  Eigen::MatrixXd w;
  long steps = 0;  ///< accepted integrator steps
  /// Samples whose solve took longer than the period (delay_is_solve_time): applied at the next.
  long late_samples = 0;
  /// Right-hand side evaluations: dopri5's (its rejected steps included); MuJoCo's RK4, 4 per
  /// physics step.
  long rhs_evaluations = 0;
  bool ok() const { return status == SimulationStatus::kOk; }
  /// The run's end: its status and message, the output cut to the `recorded` samples written.
  ChainSimulationResult& Finish(SimulationStatus end, std::string why, Eigen::Index recorded);
};

/// Simulates xdot = [qd; FD(q, qd, clamp(law(t, x)) - F tanh(qd / v))] from x0 over [0, t_end]
/// (F the joints' Coulomb friction, v model::CoulombVelocityScales; the linear plant, which has no
/// Coulomb friction, and the observer of `parts` where given).
/// @throws std::invalid_argument when x0 has not 2 dof() entries, an option is invalid, the
/// law writes other than dof() torques, or a part is not of the chain's size; std::domain_error
/// when M(q) becomes singular to working precision on the way (ChainDynamics::ForwardDynamics).
ChainSimulationResult SimulateChain(model::ChainDynamics& dynamics, const ChainLaw& law,
                                    const Eigen::VectorXd& x0,
                                    const ChainSimulationOptions& options = {},
                                    const ChainLoopParts& parts = {});

/// As above under a controller with a state of its own (ChainController; its state's rows in
/// the result's w). @throws also when its InitialState is not of state_size() entries.
ChainSimulationResult SimulateChain(model::ChainDynamics& dynamics, ChainController& controller,
                                    const Eigen::VectorXd& x0,
                                    const ChainSimulationOptions& options = {},
                                    const ChainLoopParts& parts = {});

}  // namespace armctl::sim
