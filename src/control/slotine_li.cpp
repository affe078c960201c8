#include "armctl/control/slotine_li.hpp"

#include <fmt/format.h>

#include <cmath>

namespace armctl::control {

TrackingLawStatus CheckPassivityGains(const PassivityGains& gains, Eigen::Index n,
                                      std::string* why) {
  const bool ok = ValidGains(gains.lambda, n, kMaxTrackingGain, "lambda", why) &&
                  ValidGains(gains.Kd, n, kMaxTrackingGain, "Kd", why);
  return ok ? TrackingLawStatus::kSuccess : TrackingLawStatus::kInvalidGains;
}

TrackingLawStatus CheckAdaptiveGains(const AdaptiveGains& gains, Eigen::Index n,
                                     Eigen::Index parameters, std::string* why) {
  if (CheckPassivityGains({gains.lambda, gains.Kd}, n, why) != TrackingLawStatus::kSuccess ||
      !ValidGains(gains.gamma, parameters, kMaxTrackingGain, "gamma", why)) {
    if (gains.gamma.size() != parameters && why->starts_with("gamma")) {
      *why = fmt::format("gamma: needs {} entries, one per base parameter (got {})", parameters,
                         gains.gamma.size());
    }
    return TrackingLawStatus::kInvalidGains;
  }
  if (gains.theta0.size() != parameters) {
    *why = fmt::format("theta0: needs {} entries, one per base parameter (got {})", parameters,
                       gains.theta0.size());
    return TrackingLawStatus::kInvalidGains;
  }
  for (Eigen::Index i = 0; i < parameters; ++i) {
    if (!(std::isfinite(gains.theta0(i)) && std::abs(gains.theta0(i)) <= kMaxTrackingGain)) {
      *why = fmt::format("theta0: entry {} must be finite, |theta0| <= {:g} (got {})", i + 1,
                         kMaxTrackingGain, gains.theta0(i));
      return TrackingLawStatus::kInvalidGains;
    }
  }
  return TrackingLawStatus::kSuccess;
}

SlotineLiReference ReferenceMotion(const Eigen::VectorXd& lambda, const DesiredMotion& d,
                                   const Eigen::VectorXd& x) {
  const Eigen::Index n = lambda.size();
  const Eigen::VectorXd e = x.head(n) - d.q, de = x.tail(n) - d.qd;
  SlotineLiReference r;
  r.v = d.qd - lambda.cwiseProduct(e);
  r.a = d.qdd - lambda.cwiseProduct(de);
  r.s = de + lambda.cwiseProduct(e);
  return r;
}

double PassivityStorage(model::ChainDynamics& dynamics, const PassivityGains& gains,
                        const DesiredMotion& d, const Eigen::VectorXd& x) {
  const Eigen::Index n = dynamics.dof();
  const SlotineLiReference r = ReferenceMotion(gains.lambda, d, x);
  Eigen::MatrixXd M;
  dynamics.MassMatrix(x.head(n), M);
  const Eigen::VectorXd e = x.head(n) - d.q;
  return 0.5 * r.s.dot(M * r.s) + e.dot(gains.lambda.cwiseProduct(gains.Kd).cwiseProduct(e));
}

void SlotineLiRegressor(model::ChainDynamics& dynamics, const Eigen::VectorXd& q,
                        const Eigen::VectorXd& qd, const Eigen::VectorXd& v,
                        const Eigen::VectorXd& a, Eigen::MatrixXd& Y) {
  const Eigen::Index n = dynamics.dof();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd plus, minus;
  dynamics.InverseDynamicsRegressor(q, zero, a, Y);
  dynamics.InverseDynamicsRegressor(q, qd + v, zero, plus);
  dynamics.InverseDynamicsRegressor(q, qd - v, zero, minus);
  Y += 0.25 * (plus - minus);
  // The damping columns (the last n): the polarisation gave diag(v) / 2.
  Y.rightCols(n).diagonal() += 0.5 * v;
}

PassivityLaw::PassivityLaw(const model::SerialChain& arm, PassivityGains gains)
    : model_(arm), gains_(std::move(gains)) {
  const Eigen::Index n = model_.dof();
  q_.resize(n), qd_.resize(n), tau_.resize(n), coulomb_.resize(n);
}

void PassivityLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                          const Eigen::VectorXd& /*w*/, Eigen::VectorXd& u) {
  const Eigen::Index n = model_.dof();
  q_ = x.head(n);
  qd_ = x.tail(n);
  const SlotineLiReference r = ReferenceMotion(gains_.lambda, d, x);
  // u = M qr'' + C qr' + D qr' + G + F(qd) - Kd s.
  model_.ReferenceTorque(q_, qd_, r.v, r.a, u);
  model_.CoulombTorque(qd_, coulomb_);
  u += coulomb_ - gains_.Kd.cwiseProduct(r.s);
}

std::unique_ptr<TrackingLaw> PassivityLaw::Clone() const {
  return std::make_unique<PassivityLaw>(*this);
}

AdaptiveLaw::AdaptiveLaw(const model::SerialChain& arm, ident::ChainBaseParameters base,
                         AdaptiveGains gains)
    : model_(arm), base_(std::move(base)), gains_(std::move(gains)) {
  const Eigen::Index n = model_.dof();
  q_.resize(n), qd_.resize(n), coulomb_.resize(n);
}

void AdaptiveLaw::Prepare(const DesiredMotion& d, const Eigen::VectorXd& x) {
  if (prepared_x_.size() == x.size() && prepared_x_ == x && prepared_d_.q == d.q &&
      prepared_d_.qd == d.qd && prepared_d_.qdd == d.qdd) {
    return;
  }
  const Eigen::Index n = model_.dof();
  q_ = x.head(n);
  qd_ = x.tail(n);
  reference_ = ReferenceMotion(gains_.lambda, d, x);
  SlotineLiRegressor(model_.dynamics(), q_, qd_, reference_.v, reference_.a, Y_);
  Yb_ = base_.Columns(Y_);
  prepared_d_ = d;
  prepared_x_ = x;
}

const Eigen::MatrixXd& AdaptiveLaw::Regressor(const DesiredMotion& d, const Eigen::VectorXd& x) {
  Prepare(d, x);
  return Yb_;
}

void AdaptiveLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                         Eigen::VectorXd& u) {
  Prepare(d, x);
  // u = Y theta^ + F(qd) - Kd s.
  model_.CoulombTorque(qd_, coulomb_);
  u.noalias() = Yb_ * w;
  u += coulomb_ - gains_.Kd.cwiseProduct(reference_.s);
}

void AdaptiveLaw::Rate(const DesiredMotion& d, const Eigen::VectorXd& x,
                       const Eigen::VectorXd& /*w*/, Eigen::VectorXd& wdot) {
  Prepare(d, x);
  // theta^' = -Gamma Y' s.
  wdot.noalias() = -(Yb_.transpose() * reference_.s);
  wdot = wdot.cwiseProduct(gains_.gamma);
}

std::unique_ptr<TrackingLaw> AdaptiveLaw::Clone() const {
  return std::make_unique<AdaptiveLaw>(*this);
}

}  // namespace armctl::control
