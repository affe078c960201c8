#pragma once

// Slotine and Li's passivity-based laws ("On the adaptive control of robot manipulators", 1987;
// Spong, Hutchinson and Vidyasagar 2006, section 8.5). With e = q - q_d, the reference velocity
// qr' = qd_d - Lambda e and the surface s = qd - qr' = e' + Lambda e:
//   passivity: u = M(q) qr'' + C(q, qd) qr' + D qr' + G(q) + F(qd) - Kd s,
//   adaptive:  u = Y(q, qd, qr', qr'') theta^ + F(qd) - Kd s,   theta^' = -Gamma Y' s,
// where Y theta = M qr'' + C qr' + D qr' + G is linear in the base parameters theta
// (ident/chain_base_parameters.hpp) and F is the model's Coulomb friction, compensated as known.
// C is the Coriolis matrix of Christoffel symbols (dM/dt - 2 C skew-symmetric). On the exact
// model the loop is M s' + (C + D + Kd) s = 0 (passivity), and the storage function
//   V = 1/2 s' M(q) s + e' Lambda Kd e
// has dV/dt = -s' D s - e'' Kd e' - e' Lambda Kd Lambda e <= 0: s and e converge to zero. The
// adaptive law adds 1/2 theta~' Gamma^-1 theta~ to V: the tracking error converges from any
// initial estimate, the estimates stay bounded (and converge to theta only under a persistently
// exciting motion).

#include <Eigen/Core>
#include <memory>
#include <string>

#include "armctl/control/tracking_law.hpp"
#include "armctl/ident/chain_base_parameters.hpp"

namespace armctl::control {

struct PassivityGains {
  Eigen::VectorXd lambda;  ///< 1/s, > 0
  Eigen::VectorXd Kd;      ///< N m s/rad, > 0
};

struct AdaptiveGains {
  Eigen::VectorXd lambda;  ///< 1/s, > 0
  Eigen::VectorXd Kd;      ///< N m s/rad, > 0
  Eigen::VectorXd gamma;   ///< > 0, one per base parameter: Gamma = diag(gamma)
  Eigen::VectorXd theta0;  ///< the initial estimate, one per base parameter
};

/// kSuccess when lambda and Kd have n entries, each finite and in (0, kMaxTrackingGain].
TrackingLawStatus CheckPassivityGains(const PassivityGains& gains, Eigen::Index n,
                                      std::string* why);
/// As CheckPassivityGains, and gamma (in (0, kMax]) and theta0 (finite, |.| <= kMax) of
/// `parameters` entries.
TrackingLawStatus CheckAdaptiveGains(const AdaptiveGains& gains, Eigen::Index n,
                                     Eigen::Index parameters, std::string* why);

/// The reference velocity and acceleration and the surface: qr' = qd_d - Lambda e,
/// qr'' = qdd_d - Lambda e', s = e' + Lambda e.
struct SlotineLiReference {
  Eigen::VectorXd v, a, s;
};
SlotineLiReference ReferenceMotion(const Eigen::VectorXd& lambda, const DesiredMotion& d,
                                   const Eigen::VectorXd& x);

/// V = 1/2 s' M(q) s + e' Lambda Kd e on the model `dynamics` (the storage function above).
double PassivityStorage(model::ChainDynamics& dynamics, const PassivityGains& gains,
                        const DesiredMotion& d, const Eigen::VectorXd& x);

/// Y(q, qd, v, a) of the full dynamic parameters (model::ChainDynamicParameters): Y theta =
/// M(q) a + C(q, qd) v + D v + G(q), C of Christoffel symbols. From the chain's regressor by
/// polarisation: Y(q, 0, a) + (Y(q, qd + v, 0) - Y(q, qd - v, 0)) / 4, with the damping columns
/// diag(v) (the polarisation gives half of them). n x (10 n + n).
void SlotineLiRegressor(model::ChainDynamics& dynamics, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& qd, const Eigen::VectorXd& v,
                        const Eigen::VectorXd& a, Eigen::MatrixXd& Y);

class PassivityLaw final : public TrackingLaw {
 public:
  /// The law on the model `arm` (precondition: CheckPassivityGains succeeded).
  PassivityLaw(const model::SerialChain& arm, PassivityGains gains);

  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  std::unique_ptr<TrackingLaw> Clone() const override;

 private:
  ModelTorques model_;
  PassivityGains gains_;
  Eigen::VectorXd q_, qd_, tau_, coulomb_;
};

class AdaptiveLaw final : public TrackingLaw {
 public:
  /// The law on the model `arm`'s structure (its base parameters `base`; the arm's own values
  /// are what it estimates, used only for its Coulomb friction). Precondition:
  /// CheckAdaptiveGains succeeded with base.rank parameters.
  AdaptiveLaw(const model::SerialChain& arm, ident::ChainBaseParameters base, AdaptiveGains gains);

  /// w = theta^, the estimates of the base parameters: "theta1", "theta2", ...
  Eigen::Index state_size() const override { return base_.rank; }
  Eigen::VectorXd InitialState() const override { return gains_.theta0; }
  std::string state_name() const override { return "theta"; }
  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  void Rate(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
            Eigen::VectorXd& wdot) override;
  std::unique_ptr<TrackingLaw> Clone() const override;

  /// Y_b(q, qd, qr', qr''), the base regressor at the state x for d: n x base.rank.
  const Eigen::MatrixXd& Regressor(const DesiredMotion& d, const Eigen::VectorXd& x);

 private:
  // Y_b and s at (d, x), computed once for a Torque and the Rate that follows it.
  void Prepare(const DesiredMotion& d, const Eigen::VectorXd& x);

  ModelTorques model_;
  ident::ChainBaseParameters base_;
  AdaptiveGains gains_;
  Eigen::VectorXd q_, qd_, coulomb_;
  Eigen::MatrixXd Y_, Yb_;
  SlotineLiReference reference_;
  DesiredMotion prepared_d_;  // the (d, x) Yb_ and reference_ are of
  Eigen::VectorXd prepared_x_;
};

}  // namespace armctl::control
