#include "armctl/sim/sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "armctl/demand.hpp"

namespace armctl::sim {

const char* ToString(VelocitySource source) {
  switch (source) {
    case VelocitySource::kMeasured:
      return "measured";
    case VelocitySource::kDifference:
      return "difference";
  }
  return "?";
}

Sensor::Sensor(const SensorModel& model, double sample_time)
    : model_(model),
      sample_time_(sample_time),
      noisy_(model.noise_std.size() > 0 && model.noise_std.cwiseAbs().maxCoeff() > 0.0),
      rng_(model.seed) {
  if (noisy_ && model.noise_std.size() != 4) {
    throw std::invalid_argument(
        fmt::format("sensor.noise_std: the 2-link arm's sensor has 4 entries (got {})",
                    model.noise_std.size()));
  }
}

model::Vector4d Sensor::Measure(const model::Vector4d& x) {
  // Four draws per sample whatever the deviations, so that the stream depends on the seed
  // alone; a noiseless sensor draws none (its readings cannot depend on them).
  model::Vector4d y = x;
  if (noisy_) {
    model::Vector4d noise;
    for (int i = 0; i < 4; ++i) noise(i) = normal_(rng_);
    y += model_.noise_std.cwiseProduct(noise);
  }
  // The encoder reads the (noisy) angle to the nearest count.
  if (model_.q_resolution > 0.0) {
    for (int i = 0; i < 2; ++i) y(i) = std::round(y(i) / model_.q_resolution) * model_.q_resolution;
  }
  if (model_.velocity == VelocitySource::kDifference) {
    const Eigen::Vector2d q = y.head<2>();
    y.tail<2>() =
        previous_q_ ? Eigen::Vector2d((q - *previous_q_) / sample_time_) : Eigen::Vector2d::Zero();
    previous_q_ = q;
  }
  return y;
}

StateSensor::StateSensor(const SensorModel& model, double sample_time, Eigen::Index joints)
    : model_(model),
      sample_time_(sample_time),
      n_(joints),
      noisy_(model.noise_std.size() > 0 && model.noise_std.cwiseAbs().maxCoeff() > 0.0),
      rng_(model.seed) {
  ARMCTL_DEMAND(!noisy_ || model.noise_std.size() == 2 * joints,
                "StateSensor: noise_std of 2n entries (ChainSimulationOptions::Validate)");
}

void StateSensor::Measure(const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  // As Sensor::Measure: 2n draws per sample when noisy, none otherwise.
  y = x;
  if (noisy_) {
    for (Eigen::Index i = 0; i < 2 * n_; ++i) y(i) += model_.noise_std(i) * normal_(rng_);
  }
  if (model_.q_resolution > 0.0) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      y(i) = std::round(y(i) / model_.q_resolution) * model_.q_resolution;
    }
  }
  if (model_.velocity == VelocitySource::kDifference) {
    if (previous_q_) {
      y.tail(n_) = (y.head(n_) - *previous_q_) / sample_time_;
    } else {
      y.tail(n_).setZero();
    }
    previous_q_ = y.head(n_);
  }
}

namespace {

// Instants closer than this fraction of T are one instant (a delay of T lands on the next
// sample whatever the rounding of k T + T).
constexpr double kSameInstant = 1e-9;

}  // namespace

SampleClock::SampleClock(const Sampling& sampling) : sampling_(sampling) {}

double SampleClock::next() const {
  const double sample = static_cast<double>(next_sample_) * sampling_.sample_time;
  if (arrival_ && *arrival_ < sample - kSameInstant * sampling_.sample_time) return *arrival_;
  return sample;
}

bool SampleClock::next_is_sample() const {
  const double sample = static_cast<double>(next_sample_) * sampling_.sample_time;
  return !(arrival_ && *arrival_ < sample - kSameInstant * sampling_.sample_time);
}

void SampleClock::Fire(const std::optional<Eigen::Vector2d>& u,
                       std::optional<double> solve_seconds) {
  const bool sample = next_is_sample();
  const double t = next();
  // A torque that arrives now (before the sample of the same instant is taken).
  if (arrival_ && *arrival_ <= t + kSameInstant * sampling_.sample_time) {
    applied_ = pending_;
    arrival_.reset();
  }
  if (!sample) return;
  const Eigen::Vector2d computed = u.value_or(Eigen::Vector2d::Zero());
  double delay = sampling_.delay;
  if (sampling_.delay_is_solve_time) {
    const double solve = solve_seconds.value_or(0.0);
    if (solve > sampling_.sample_time) ++late_;
    delay = std::clamp(solve, 0.0, sampling_.sample_time);
  }
  if (delay <= 0.0) {
    applied_ = computed;
  } else {
    pending_ = computed;
    arrival_ = t + delay;
  }
  ++next_sample_;
}

}  // namespace armctl::sim
