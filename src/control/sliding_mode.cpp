#include "armctl/control/sliding_mode.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/chain_dynamics.hpp"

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

namespace {

// One sampled (state, arm): A = |M^-1 (M^ - M)| and beta = |M^-1 (h^ - h)| at it.
struct ErrorSample {
  Eigen::MatrixXd A;
  Eigen::VectorXd beta;
};

bool ValidRegion(const SwitchingRegion& r, Eigen::Index n, std::string* why) {
  const auto ok = [n](const Eigen::VectorXd& v) { return v.size() == n && v.allFinite(); };
  if (!ok(r.q_min) || !ok(r.q_max) || !(r.q_min.array() <= r.q_max.array()).all()) {
    *why = "the region's angles: n finite intervals";
    return false;
  }
  if (!ok(r.speed) || !ok(r.acceleration) || (r.speed.array() < 0.0).any() ||
      (r.acceleration.array() < 0.0).any()) {
    *why = "the region's speed and acceleration: n finite entries >= 0";
    return false;
  }
  return true;
}

// The states, uniform in the region (the same for every call: a fixed seed).
std::vector<Eigen::VectorXd> RegionStates(const SwitchingRegion& r) {
  const Eigen::Index n = r.q_min.size();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::VectorXd> states(kSwitchingStates, Eigen::VectorXd(2 * n));
  for (Eigen::VectorXd& x : states) {
    for (Eigen::Index i = 0; i < n; ++i) {
      x(i) = r.q_min(i) + (r.q_max(i) - r.q_min(i)) * unit(rng);
      x(n + i) = r.speed(i) * (2.0 * unit(rng) - 1.0);
    }
  }
  return states;
}

// Every (state, arm)'s error terms.
std::vector<ErrorSample> ErrorSamples(const model::SerialChain& model,
                                      const std::vector<model::SerialChain>& arms,
                                      const std::vector<Eigen::VectorXd>& states) {
  const Eigen::Index n = model.dof();
  model::ChainDynamics law(model);
  std::vector<model::ChainDynamics> plants;
  plants.reserve(arms.size());
  for (const model::SerialChain& arm : arms) plants.emplace_back(arm);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd M_hat(n, n), M(n, n);
  Eigen::VectorXd h_hat(n), h(n);
  std::vector<ErrorSample> out;
  out.reserve(states.size() * plants.size());
  for (const Eigen::VectorXd& x : states) {
    const Eigen::VectorXd q = x.head(n), qd = x.tail(n);
    law.MassMatrix(q, M_hat);
    law.InverseDynamics(q, qd, zero, h_hat);
    for (model::ChainDynamics& plant : plants) {
      plant.MassMatrix(q, M);
      plant.InverseDynamics(q, qd, zero, h);
      const Eigen::LLT<Eigen::MatrixXd> llt(M);
      if (llt.info() != Eigen::Success) {  // not positive definite: no finite error to bound
        const double nan = std::numeric_limits<double>::quiet_NaN();
        out.push_back({Eigen::MatrixXd::Constant(n, n, nan), Eigen::VectorXd::Constant(n, nan)});
        continue;
      }
      out.push_back({llt.solve(M_hat - M).cwiseAbs(), llt.solve(h_hat - h).cwiseAbs()});
    }
  }
  return out;
}

}  // namespace

SwitchingGainDesign DeriveSwitchingGain(const model::SerialChain& model,
                                        const std::vector<model::SerialChain>& arms,
                                        const SwitchingRegion& region) {
  const Eigen::Index n = model.dof();
  SwitchingGainDesign d;
  if (!ValidRegion(region, n, &d.message)) return d;
  const std::vector<ErrorSample> samples = ErrorSamples(model, arms, RegionStates(region));
  d.arms = static_cast<int>(arms.size());
  d.states = kSwitchingStates;
  d.status = TrackingLawStatus::kNoSwitchingGain;
  for (const ErrorSample& e : samples) {
    if (!e.A.allFinite() || !e.beta.allFinite()) {
      d.message =
          "the model error is not finite at a sampled state (an arm's mass matrix is not positive "
          "definite there)";
      return d;
    }
    // The Perron root of margin A: below 1 at every sample for a gain to exist.
    d.inertia_error =
        std::max(d.inertia_error, (kSwitchingMargin * e.A).eigenvalues().cwiseAbs().maxCoeff());
  }
  if (!(d.inertia_error < 1.0)) {
    d.message = fmt::format(
        "the inertia error |M^-1 (M_model - M)| has a spectral radius of {:.3g} with the margin "
        "{:g}: no switching gain dominates it",
        d.inertia_error, kSwitchingMargin);
    return d;
  }
  // The least fixed point, by iteration from 0: the map is monotone, so the iterates increase
  // to it where it exists and grow without bound where it does not.
  Eigen::VectorXd eta = Eigen::VectorXd::Zero(n), bound(n);
  bool converged = false, beyond = false;
  for (int iteration = 0; iteration < kSwitchingIterations && !converged && !beyond; ++iteration) {
    bound.setZero();
    const Eigen::VectorXd a = region.acceleration + eta;
    for (const ErrorSample& e : samples) bound = bound.cwiseMax(e.beta + e.A * a);
    const Eigen::VectorXd next = kSwitchingMargin * bound;
    converged = (next - eta).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + next.cwiseAbs().maxCoeff());
    eta = next;
    beyond = !(eta.cwiseAbs().maxCoeff() <= kMaxTrackingGain);
  }
  if (beyond) {
    d.message = fmt::format(
        "the bound on the model error grows with the gain itself (the inertia error {:.3g} with "
        "the margin {:g}): no switching gain up to {:g} dominates it",
        d.inertia_error, kSwitchingMargin, kMaxTrackingGain);
    return d;
  }
  if (!converged) {
    d.message = fmt::format(
        "the gain did not settle in {} iterations (the inertia error {:.3g} with the margin {:g} "
        "is close to 1): a narrower [uncertainty] or region",
        kSwitchingIterations, d.inertia_error, kSwitchingMargin);
    return d;
  }
  d.eta = eta;
  d.bound = bound;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!(eta(i) > 1e-9)) {
      d.message = fmt::format(
          "joint {}'s switching gain from the model error is {:.3g} rad/s^2: the error adds "
          "nothing to its s' (give eta)",
          i + 1, eta(i));
      return d;
    }
  }
  d.status = TrackingLawStatus::kSuccess;
  return d;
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
