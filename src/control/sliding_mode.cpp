#include "armctl/control/sliding_mode.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace armctl::control {

TrackingLawStatus CheckSlidingModeGains(const SlidingModeGains& gains, Eigen::Index n,
                                        std::string* why) {
  const bool ok = ValidGains(gains.lambda, n, kMaxTrackingGain, "lambda", why) &&
                  ValidGains(gains.eta, n, kMaxTrackingGain, "eta", why) &&
                  ValidGains(gains.boundary_layer, n, kMaxTrackingGain, "boundary_layer", why);
  if (!ok) return TrackingLawStatus::kInvalidGains;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (gains.boundary_layer(i) < kMinBoundaryLayer) {
      *why = fmt::format("boundary_layer: entry {} must be at least {:g} rad/s (got {})", i + 1,
                         kMinBoundaryLayer, gains.boundary_layer(i));
      return TrackingLawStatus::kInvalidGains;
    }
  }
  return TrackingLawStatus::kSuccess;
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
  s_ = SlidingSurface(gains_.lambda, d, x);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double sat = std::clamp(s_(i) / gains_.boundary_layer(i), -1.0, 1.0);
    a_(i) = d.qdd(i) - gains_.lambda(i) * (qd_(i) - d.qd(i)) - gains_.eta(i) * sat;
  }
  model_.InverseDynamics(q_, qd_, a_, u);
}

std::unique_ptr<TrackingLaw> SlidingModeLaw::Clone() const {
  return std::make_unique<SlidingModeLaw>(*this);
}

}  // namespace armctl::control
