#include "armctl/control/reference.hpp"

#include <algorithm>
#include <numbers>

#include "armctl/overloaded.hpp"

namespace armctl::control {

namespace {

DesiredMotion QuinticAt(const QuinticReference& r, double t) {
  const double T = r.duration;
  const double s = std::clamp(t / T, 0.0, 1.0);
  const bool moving = t > 0.0 && t < T;
  // p(s) = 10 s^3 - 15 s^4 + 6 s^5 and its derivatives in t.
  const double p = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
  const double dp = moving ? s * s * (30.0 + s * (-60.0 + 30.0 * s)) / T : 0.0;
  const double ddp = moving ? s * (60.0 + s * (-180.0 + 120.0 * s)) / (T * T) : 0.0;
  const Eigen::VectorXd step = r.to - r.from;
  return {r.from + p * step, dp * step, ddp * step};
}

DesiredMotion SinusoidAt(const SinusoidReference& r, double t) {
  const Eigen::VectorXd w = 2.0 * std::numbers::pi * r.frequency;
  const Eigen::VectorXd phase = w * t;
  const Eigen::VectorXd sin = phase.array().sin().matrix(), cos = phase.array().cos().matrix();
  return {r.offset + r.amplitude.cwiseProduct(sin), r.amplitude.cwiseProduct(w).cwiseProduct(cos),
          -r.amplitude.cwiseProduct(w.cwiseAbs2()).cwiseProduct(sin)};
}

}  // namespace

DesiredMotion DesiredAt(const JointReference& reference, double t) {
  return std::visit(Overloaded{[t](const QuinticReference& r) { return QuinticAt(r, t); },
                               [t](const SinusoidReference& r) { return SinusoidAt(r, t); }},
                    reference);
}

const char* ToString(const JointReference& reference) {
  return std::visit(Overloaded{[](const QuinticReference&) { return "quintic"; },
                               [](const SinusoidReference&) { return "sinusoid"; }},
                    reference);
}

AffineTrackingLaw::AffineTrackingLaw(Eigen::MatrixXd K, Eigen::VectorXd u0)
    : K_(std::move(K)), u0_(std::move(u0)), dx_(2 * u0_.size()) {}

void AffineTrackingLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                               const Eigen::VectorXd& /*w*/, Eigen::VectorXd& u) {
  const Eigen::Index n = u0_.size();
  dx_.head(n) = x.head(n) - d.q;
  dx_.tail(n) = x.tail(n) - d.qd;
  u = u0_;
  u.noalias() -= K_ * dx_;
}

std::unique_ptr<TrackingLaw> AffineTrackingLaw::Clone() const {
  return std::make_unique<AffineTrackingLaw>(*this);
}

}  // namespace armctl::control
