#pragma once

// Sampled-data control: the controller (and observer) of a closed loop as a digital controller
// runs them. At every sample instant t_k = k T the encoders are read (quantised, noisy), the
// controller computes u_k, and u_k is applied from t_k + delay and held (zero-order hold) until
// the next torque arrives. Between these instants the plant is integrated exactly as in a
// continuous run, the integrator restarted at every instant.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::sim {

/// How the controller's velocities are obtained.
enum class VelocitySource {
  kMeasured,    ///< a velocity sensor (with the sensor's noise)
  kDifference,  ///< backward difference of the sampled (quantised, noisy) angles
};

/// "measured" or "difference".
const char* ToString(VelocitySource source);

/// The sensors a digital controller reads at each sample.
struct SensorModel {
  double q_resolution = 0.0;  ///< rad: each angle rounded to the nearest count; 0: exact
  /// Gaussian noise per state (rad, rad/s): 4 entries on the 2-link arm, 2n on a robot's chain
  /// (all zero, of any size: none).
  Eigen::VectorXd noise_std = Eigen::VectorXd::Zero(4);
  std::uint64_t seed = 1;  ///< the noise of a run depends on this alone
  VelocitySource velocity = VelocitySource::kMeasured;
};

/// A sampled-data loop's timing and sensors.
struct Sampling {
  double sample_time = 1e-3;  ///< s, T > 0
  double delay = 0.0;         ///< s, 0 <= delay <= T: u_k applies from t_k + delay
  SensorModel sensor;
  /// u_k applies when the controller's solve of sample k ends: the delay is then each sample's
  /// measured wall-clock solve time (Controller::last_solve_seconds; `delay` stays 0), and a
  /// solve longer than T applies at the next sample (counted late).
  bool delay_is_solve_time = false;
};

/// The measurement a digital controller takes of the true state x at sample k: q quantised to
/// the resolution, noise added, velocities measured or differenced from the previous sample's
/// angles (zero at the first sample, which has no predecessor).
class Sensor {
 public:
  Sensor(const SensorModel& model, double sample_time);

  model::Vector4d Measure(const model::Vector4d& x);

 private:
  SensorModel model_;
  double sample_time_;
  bool noisy_;  // some deviation is > 0
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::optional<Eigen::Vector2d> previous_q_;
};

/// Sensor for a state of any size (2n: q then qd, a robot's chain): the same readings as Sensor
/// for n = 2, draw for draw.
class StateSensor {
 public:
  /// Precondition: model.noise_std has 2n entries or is all zero.
  StateSensor(const SensorModel& model, double sample_time, Eigen::Index joints);

  /// y (2n) read from the true state x (2n).
  void Measure(const Eigen::VectorXd& x, Eigen::VectorXd& y);

 private:
  SensorModel model_;
  double sample_time_;
  Eigen::Index n_;
  bool noisy_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::optional<Eigen::VectorXd> previous_q_;
};

/// The sample and torque-arrival instants of a run, and what the controller computed at them.
/// The simulator asks for the next instant, integrates the plant up to it with `applied()`
/// held, and calls Fire there.
class SampleClock {
 public:
  explicit SampleClock(const Sampling& sampling);

  /// The next instant (sample or torque arrival), s.
  double next() const;
  /// True when the instant `next()` is a sample (a measurement is due), false for a torque
  /// arrival alone.
  bool next_is_sample() const;
  /// Advances past `next()`: at a torque arrival the pending torque becomes the applied one
  /// (first, when it coincides with a sample); at a sample `u` (what the controller computed
  /// from that sample) is applied now or, with a delay, pending. With delay_is_solve_time the
  /// delay is `solve_seconds` (0 when not given), at most T.
  void Fire(const std::optional<Eigen::Vector2d>& u,
            std::optional<double> solve_seconds = std::nullopt);
  /// Samples whose solve took longer than T (delay_is_solve_time): applied at the next sample.
  long late_samples() const { return late_; }

  /// The torque the plant sees now (zero until the first one arrives).
  const Eigen::Vector2d& applied() const { return applied_; }

 private:
  Sampling sampling_;
  long next_sample_ = 0;
  long late_ = 0;
  std::optional<double> arrival_;
  Eigen::Vector2d pending_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d applied_ = Eigen::Vector2d::Zero();
};

}  // namespace armctl::sim
