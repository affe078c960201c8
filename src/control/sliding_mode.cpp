#include "armctl/control/sliding_mode.hpp"

#include <algorithm>

namespace armctl::control {

TrackingLawStatus CheckSlidingModeGains(const SlidingModeGains& gains, Eigen::Index n,
                                        std::string* why) {
  const bool ok = ValidGains(gains.lambda, n, kMaxSlidingModeGain, "lambda", why) &&
                  ValidGains(gains.eta, n, kMaxSlidingModeGain, "eta", why) &&
                  ValidGains(gains.boundary_layer, n, kMaxSlidingModeGain, "boundary_layer", why);
  return ok ? TrackingLawStatus::kSuccess : TrackingLawStatus::kInvalidGains;
}

Eigen::VectorXd SlidingSurface(const Eigen::VectorXd& lambda, const DesiredMotion& d,
                               const Eigen::VectorXd& x) {
  const Eigen::Index n = lambda.size();
  return (x.tail(n) - d.qd) + lambda.cwiseProduct(x.head(n) - d.q);
}

SlidingModeLaw::SlidingModeLaw(const model::SerialChain& arm, SlidingModeGains gains)
    : model_(arm), gains_(std::move(gains)) {
  const Eigen::Index n = model_.dof();
  q_.resize(n), qd_.resize(n), a_.resize(n);
}

void SlidingModeLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& /*w*/, Eigen::VectorXd& u) {
  const Eigen::Index n = model_.dof();
  q_ = x.head(n);
  qd_ = x.tail(n);
  // a = qdd_d - Lambda e' - eta sat(s / phi), s = e' + Lambda e.
  for (Eigen::Index i = 0; i < n; ++i) {
    const double de = qd_(i) - d.qd(i);
    const double s = de + gains_.lambda(i) * (q_(i) - d.q(i));
    const double sat = std::clamp(s / gains_.boundary_layer(i), -1.0, 1.0);
    a_(i) = d.qdd(i) - gains_.lambda(i) * de - gains_.eta(i) * sat;
  }
  model_.InverseDynamics(q_, qd_, a_, u);
}

std::unique_ptr<TrackingLaw> SlidingModeLaw::Clone() const {
  return std::make_unique<SlidingModeLaw>(*this);
}

}  // namespace armctl::control
