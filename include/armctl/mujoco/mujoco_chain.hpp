#pragma once

// A serial arm as MuJoCo loads it, from an MJCF file or a URDF (MuJoCo reads both): the chain
// armctl's algorithms run on ([robot] mjcf = FILE), and MuJoCo's own inverse dynamics, mass
// matrix and forward dynamics of the same model, the independent reference of the tests and
// the benchmarks (issue 37).
//
// The conversion reads the body tree from the world: a body with one hinge (slide) joint is a
// revolute (prismatic) joint whose frame is the body's frame moved to the joint's anchor; a
// body without joints is welded to its parent and merged into it; the body's mass, centre of
// mass and inertia (principal moments turned by its inertial frame) are the link's; the dofs'
// damping and friction loss are the viscous and Coulomb friction; a joint's range is its
// travel and its motor's force range (times the gear; or a plain motor's control range times
// gain and gear) its effort; gravity is the
// model's. Refused, naming the body or joint and the reason: a branched tree, a ball or free
// joint, a body with more than one joint, a joint reference (qpos0) other than 0, armature or
// a joint spring (not modelled), a joint without a motor when the model has motors, an
// actuator that is not a plain torque motor (a servo, a bias or actuator dynamics), a force or
// control range that is not symmetric (armctl's motors are |u| <= effort), and equality
// constraints (coupled joints).

#include <Eigen/Core>
#include <filesystem>
#include <string>

#include "armctl/model/serial_chain.hpp"
#include "armctl/sim/chain_simulator.hpp"

namespace armctl::mujoco {

class MujocoChain {
 public:
  /// @throws std::invalid_argument with MuJoCo's message when the file does not load, or a
  /// refusal above.
  explicit MujocoChain(const std::filesystem::path& file);
  /// From MJCF text (MuJoCo's virtual file system; no file written), `name` in messages.
  MujocoChain(const std::string& mjcf, const std::string& name);
  ~MujocoChain();
  MujocoChain(const MujocoChain&) = delete;
  MujocoChain& operator=(const MujocoChain&) = delete;

  const model::SerialChain& chain() const { return chain_; }
  int dof() const { return chain_.dof(); }

  /// MuJoCo's M(q) qdd + C(q, qd) qd + G(q) (mj_rne; the joints' damping is a passive force
  /// in MuJoCo, not included).
  void InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& qdd, Eigen::VectorXd& tau);
  /// MuJoCo's M(q) (mj_fullM).
  void MassMatrix(const Eigen::VectorXd& q, Eigen::MatrixXd& M);
  /// MuJoCo's qdd under the joint torques tau (applied forces) with its passive damping
  /// (mj_forward).
  void ForwardDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& tau, Eigen::VectorXd& qdd);

  /// The chain under a digital controller in MuJoCo (its integrator and time step): the law
  /// sampled every options.sample_time on the state there, its torque (clamped to
  /// options.torque_limit) held as the joints' applied force, mj_step between; the output every
  /// options.output_dt. Both periods must be whole numbers of time steps (to 1e-9). An engine
  /// error or an instability warning ends the run as kFailed with MuJoCo's message; the state
  /// leaving options.state_bound as kDiverged. The tolerances are not used (MuJoCo's step).
  /// With an `observer` the law acts on its estimate, which follows the held torque and the
  /// last sample's angles over each physics step (sim::HeldObserverStep: exactly). The law (and
  /// the observer) read options.sensor; options.delay, a whole number of steps, delays each
  /// torque as sim::SimulateChain does.
  /// @throws std::invalid_argument for a continuous loop (no sample_time), periods that are not
  /// whole steps, x0 of other than 2 dof() entries, an observer not of the chain's size, or an
  /// invalid option.
  sim::ChainSimulationResult Simulate(const sim::ChainLaw& law, const Eigen::VectorXd& x0,
                                      const sim::ChainSimulationOptions& options,
                                      const sim::ChainObserver* observer = nullptr);
  /// As above under a controller with a state of its own, advanced at its samples
  /// (sim::ChainController); its state's rows in the result's w.
  sim::ChainSimulationResult Simulate(sim::ChainController& controller, const Eigen::VectorXd& x0,
                                      const sim::ChainSimulationOptions& options,
                                      const sim::ChainObserver* observer = nullptr);

 private:
  void Adopt(void* model, const std::string& name);
  void RequireSize(const Eigen::VectorXd& x) const;
  void SetState(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);
  void* model_ = nullptr;  // mjModel*
  void* data_ = nullptr;   // mjData*
  model::SerialChain chain_;
};

/// `chain` as MJCF: one body per link in its joint's frame (the joint at the body's origin),
/// the inertia by its principal axes (computed in double precision here: MuJoCo's compiler
/// diagonalises a full inertia to about 1e-8 only), damping, travel as range, a torque motor
/// per joint (unlimited), gravity, and MuJoCo's RK4 at `timestep`; Coulomb friction as the
/// joint's frictionloss (MuJoCo's friction constraint, which sticks; the chain's nonlinear plant
/// smooths the sign instead, sim::kCoulombVelocityScale). MuJoCo then simulates the arm armctl
/// models, up to its joint limits (which armctl's algorithms do not enforce).
/// `travel_limits` false: the joints without end stops (limited="false"), as armctl's plants.
std::string ChainMjcf(const model::SerialChain& chain, double timestep = 1e-3,
                      bool travel_limits = true);

/// The chain of an MJCF (or URDF) file, as MujocoChain reads it.
model::SerialChain LoadMjcf(const std::filesystem::path& file);

/// An arm's file by its extension: .urdf read by urdfdom (model/urdf.hpp), .xml or .mjcf by
/// MuJoCo (LoadMjcf). @throws std::invalid_argument for another extension, or as the reader.
model::SerialChain LoadArmFile(const std::filesystem::path& file);

}  // namespace armctl::mujoco
