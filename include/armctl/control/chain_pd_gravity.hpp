#pragma once

// PD control with gravity compensation on any serial arm (Takegaki and Arimoto, 1981):
//   u = G(q) - Kp (q - q_d) - Kd (qd - qd_d),
// Kp and Kd diagonal and positive. Regulating (q_d = q*, qd_d = 0), the energy
// V = 1/2 qd' M qd + 1/2 e' Kp e has V' = -qd' (Kd + D) qd <= 0 on the exact model, and by
// LaSalle the arm converges to q* from every start, hanging down included: the law needs no
// linearisation and no model but G. It follows a moving reference only approximately (no
// feedforward of M qdd_d or C qd): docs/tracking.md. The 2-link [plant]'s form, with its
// region certificate, is control/pd_gravity.hpp.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "armctl/control/tracking_law.hpp"
#include "armctl/model/chain_dynamics.hpp"

namespace armctl::control {

struct ChainPdGains {
  Eigen::VectorXd kp;  ///< N m/rad (N/m), n entries, > 0
  Eigen::VectorXd kd;  ///< N m s/rad (N s/m), n entries, > 0
};

/// The gains that make each joint, on its own inertia M_ii(q*) and with its own viscous
/// damping d_i, a second-order loop of natural frequency `bandwidth` (rad/s) and damping ratio
/// `damping`: Kp_i = w^2 M_ii, Kd_i = 2 zeta w M_ii - d_i (as PdGainsFromBandwidth on the
/// 2-link arm; a Kd_i <= 0 is refused by CheckChainPdGains).
ChainPdGains ChainPdGainsFromBandwidth(model::ChainDynamics& dynamics,
                                       const Eigen::VectorXd& target, double bandwidth,
                                       double damping);

/// kSuccess, or kInvalidGains with `why` naming the key and joint: n finite gains in
/// (0, kMaxTrackingGain] each.
TrackingLawStatus CheckChainPdGains(const ChainPdGains& gains, Eigen::Index n, std::string* why);

class ChainPdGravityLaw final : public TrackingLaw {
 public:
  ChainPdGravityLaw(const model::SerialChain& arm, ChainPdGains gains);
  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  std::unique_ptr<TrackingLaw> Clone() const override;
  const ChainPdGains& gains() const { return gains_; }

 private:
  model::ChainDynamics dynamics_;
  ChainPdGains gains_;
  Eigen::VectorXd q_, zero_;
};

}  // namespace armctl::control
