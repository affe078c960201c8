#include "armctl/control/computed_torque.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/linalg/decompositions.hpp"

namespace armctl::control {

ComputedTorqueGains ComputedTorqueGainsFrom(const Eigen::VectorXd& natural_frequency,
                                            const Eigen::VectorXd& damping_ratio) {
  ComputedTorqueGains g;
  g.Kp = natural_frequency.cwiseAbs2();
  g.Kd = 2.0 * damping_ratio.cwiseProduct(natural_frequency);
  return g;
}

TrackingLawStatus CheckComputedTorqueGains(const ComputedTorqueGains& gains, Eigen::Index n,
                                           std::string* why) {
  if (!ValidGains(gains.Kp, n, kMaxTrackingGain, "Kp", why) ||
      !ValidGains(gains.Kd, n, kMaxTrackingGain, "Kd", why)) {
    return TrackingLawStatus::kInvalidGains;
  }
  if (gains.Ki.size() == 0) return TrackingLawStatus::kSuccess;
  if (gains.Ki.size() != n) {
    *why = fmt::format("Ki: needs {} entries, one per joint (got {})", n, gains.Ki.size());
    return TrackingLawStatus::kInvalidGains;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const double ki = gains.Ki(i);
    if (!(std::isfinite(ki) && ki >= 0.0 && ki <= kMaxTrackingGain)) {
      *why = fmt::format("Ki: entry {} must be in [0, {:g}] (got {})", i + 1, kMaxTrackingGain, ki);
      return TrackingLawStatus::kInvalidGains;
    }
    // Routh-Hurwitz of s^3 + Kd s^2 + Kp s + Ki.
    if (!(gains.Kd(i) * gains.Kp(i) > ki)) {
      *why = fmt::format(
          "Ki: joint {}'s error polynomial s^3 + Kd s^2 + Kp s + Ki is unstable (Kd Kp = {:g} "
          "must exceed Ki = {:g})",
          i + 1, gains.Kd(i) * gains.Kp(i), ki);
      return TrackingLawStatus::kInvalidGains;
    }
  }
  return TrackingLawStatus::kSuccess;
}

Eigen::VectorXcd ComputedTorqueErrorPoles(const ComputedTorqueGains& gains) {
  const Eigen::Index n = gains.Kp.size();
  const bool pid = gains.Ki.size() == n && n > 0;
  const Eigen::Index order = pid ? 3 : 2;
  Eigen::VectorXcd poles(order * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // The companion matrix of the joint's error polynomial.
    Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(order, order);
    companion.topRightCorner(order - 1, order - 1).setIdentity();
    if (pid) {
      companion.row(2) << -gains.Ki(i), -gains.Kp(i), -gains.Kd(i);
    } else {
      companion.row(1) << -gains.Kp(i), -gains.Kd(i);
    }
    poles.segment(order * i, order) = companion.eigenvalues();
  }
  return poles;
}

ComputedTorqueLaw::ComputedTorqueLaw(const model::SerialChain& arm, ComputedTorqueGains gains)
    : model_(arm), gains_(std::move(gains)) {
  const Eigen::Index n = model_.dof();
  q_.resize(n), qd_.resize(n), a_.resize(n);
}

void ComputedTorqueLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                               const Eigen::VectorXd& w, Eigen::VectorXd& u) {
  const Eigen::Index n = model_.dof();
  q_ = x.head(n);
  qd_ = x.tail(n);
  // a = qdd_d - Kd e' - Kp e - Ki z.
  a_ = d.qdd - gains_.Kd.cwiseProduct(qd_ - d.qd) - gains_.Kp.cwiseProduct(q_ - d.q);
  if (state_size() > 0) a_ -= gains_.Ki.cwiseProduct(w);
  model_.InverseDynamics(q_, qd_, a_, u);
}

void ComputedTorqueLaw::Rate(const DesiredMotion& d, const Eigen::VectorXd& x,
                             const Eigen::VectorXd& /*w*/, Eigen::VectorXd& wdot) {
  if (state_size() == 0) {
    wdot.resize(0);
    return;
  }
  wdot = x.head(model_.dof()) - d.q;
}

std::unique_ptr<TrackingLaw> ComputedTorqueLaw::Clone() const {
  return std::make_unique<ComputedTorqueLaw>(*this);
}

}  // namespace armctl::control
