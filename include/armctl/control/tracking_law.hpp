#pragma once

// Laws that make a serial chain of n joints follow a desired motion (issue 38): the model-based
// controllers of robotics (computed torque, sliding mode, Slotine-Li's passivity-based and
// adaptive laws) and linear state feedback in error coordinates. A law reads the state
// x = [q; qd] (2n), the desired motion at that instant and a state of its own w (an integral
// action, an adaptive law's estimates; none for most), and writes the torques u (n):
//   u = Torque(d, x, w),   w' = Rate(d, x, w).
// A continuous loop integrates w with the plant; a digital controller advances it at its samples
// by forward Euler (sim::ChainController), what a board runs.
//
// The model a law is built on is a chain (model/serial_chain.hpp), its inverse dynamics
// including the joints' viscous damping and, where the chain has it, Coulomb friction as the
// plant applies it (-F tanh(qd / v), model/chain_dynamics.hpp): on the exact model the
// compensation is exact.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "armctl/model/chain_dynamics.hpp"
#include "armctl/model/serial_chain.hpp"

namespace armctl::control {

/// A point of a desired joint motion: q_d (rad), its velocity (rad/s) and acceleration
/// (rad/s^2), n entries each. A regulation's is (q*, 0, 0).
struct DesiredMotion {
  Eigen::VectorXd q, qd, qdd;
  /// (q, 0, 0): rest at q.
  static DesiredMotion RestAt(const Eigen::VectorXd& q);
};

enum class TrackingLawStatus {
  kSuccess,
  kInvalidGains,  ///< a gain not finite, of the wrong size or out of its range (the message names
                  ///< it)
  kNoSwitchingGain,  ///< no sliding-mode gain dominates the model error (its inertia error is
                     ///< too large, or there is none to switch against)
};

const char* ToString(TrackingLawStatus status);

/// A law that follows a desired motion. Not for concurrent use (it holds its model's working
/// memory): a thread, or a run, makes its own (Clone).
class TrackingLaw {
 public:
  virtual ~TrackingLaw() = default;
  /// The size of the law's own state w; 0 without one.
  virtual Eigen::Index state_size() const { return 0; }
  /// w at the start of a run (state_size() entries).
  virtual Eigen::VectorXd InitialState() const { return Eigen::VectorXd(); }
  /// The prefix of w's CSV columns ("theta": theta1, theta2, ...); empty without a state.
  virtual std::string state_name() const { return ""; }
  /// u (n, written in place) at the state x (2n) for the desired motion d and the law's state w.
  virtual void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                      Eigen::VectorXd& u) = 0;
  /// w' (state_size() entries, written in place); nothing without a state.
  virtual void Rate(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                    Eigen::VectorXd& wdot);
  /// An independent copy (its own working memory).
  virtual std::unique_ptr<TrackingLaw> Clone() const = 0;
};

/// The torques of a chain model that the model-based laws compose: inverse dynamics with the
/// joints' friction as the plant has it, and the Coriolis matrix's product of Christoffel
/// symbols. Its working memory is its own (no call allocates after the first).
class ModelTorques {
 public:
  explicit ModelTorques(const model::SerialChain& arm);

  int dof() const { return dynamics_.dof(); }
  model::ChainDynamics& dynamics() { return dynamics_; }

  /// M(q) qdd + C(q, qd) qd + D qd + G(q) + F tanh(qd / v): the torque that gives the model the
  /// acceleration qdd at (q, qd), Coulomb friction included (zero where the chain has none).
  void InverseDynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& qdd, Eigen::VectorXd& tau);
  /// M(q) a + C(q, qd) v + D v + G(q) with C of Christoffel symbols of the first kind,
  /// C_ij = sum_k c_ijk qd_k: the torque of Slotine and Li's reference motion (v = qr', a =
  /// qr''). C(q, qd) v is the polarisation of the velocity torques h(b) = C(q, b) b, the
  /// symmetric bilinear form B(qd, v) = (h(qd + v) - h(qd - v)) / 4, three inverse dynamics;
  /// dM/dt - 2 C is skew-symmetric. Coulomb friction is not included.
  void ReferenceTorque(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       const Eigen::VectorXd& v, const Eigen::VectorXd& a, Eigen::VectorXd& tau);
  /// F tanh(qd / v) of each joint (zero without Coulomb friction).
  void CoulombTorque(const Eigen::VectorXd& qd, Eigen::VectorXd& tau) const;
  /// The joints' viscous damping, N m s/rad.
  const Eigen::VectorXd& damping() const { return damping_; }

 private:
  model::ChainDynamics dynamics_;
  Eigen::VectorXd damping_, coulomb_, coulomb_scale_;
  bool has_coulomb_ = false;
  Eigen::VectorXd zero_, b_, t1_, t2_;
};

/// A law linearised about the rest state x* = (q*, 0) with the desired motion (q*, 0, 0) and its
/// own state at w0 = InitialState(), by central differences (steps of 1e-6):
///   u = u* - K (x - x*) - Kw (w - w0),   w' = r* + Wx (x - x*) + Ww (w - w0)   (+ second order).
/// Build the law on the arm without Coulomb friction (WithoutCoulombFriction) to linearise it as
/// linear::LinearizeChain models the plant (without it).
struct LinearisedLaw {
  Eigen::MatrixXd K;       ///< n x 2n
  Eigen::MatrixXd Kw;      ///< n x m (m = state_size())
  Eigen::MatrixXd Wx, Ww;  ///< m x 2n, m x m
  Eigen::VectorXd u_star;  ///< u(x*, w0), n
  Eigen::VectorXd r_star;  ///< w'(x*, w0), m
};
LinearisedLaw Linearise(TrackingLaw& law, const Eigen::VectorXd& q_star);

/// Linearise(law, q_star).K.
Eigen::MatrixXd LinearisedGain(TrackingLaw& law, const Eigen::VectorXd& q_star);

/// The arm with every joint's Coulomb friction removed: the model the linearisation sees.
model::SerialChain WithoutCoulombFriction(model::SerialChain arm);

/// The largest gain a scenario may give a tracking law (finite arithmetic, far beyond any arm's
/// actuators).
inline constexpr double kMaxTrackingGain = 1e8;

/// True, with *why = "key: reason", when `v` has n entries each finite and in (0, max].
bool ValidGains(const Eigen::VectorXd& v, Eigen::Index n, double max, const char* key,
                std::string* why);

}  // namespace armctl::control
