#pragma once

// The linearised loop as a digital controller runs it (sim/sampling.hpp): the plant
// x' = A x + B u sampled every T, u_k = -K x_k (or -K xhat_k with a Luenberger observer
// xhat' = A xhat + B u + L (y_k - C xhat) run on the held measurement y_k = C x_k), each torque
// applied `delay` after its sample and held. Over one period the loop is an exact linear map
// (matrix exponentials, no approximation), stable when its spectral radius is below 1.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armctl/linear/discretization.hpp"

namespace armctl::linear {

/// The linear loop: A (n x n), B (n x m), K (m x n); with an observer, C (p x n) and L (n x p).
struct SampledLoop {
  Eigen::MatrixXd A, B, K;
  std::optional<Eigen::MatrixXd> C, L;  ///< both or neither
  /// With C and L: the observer is a direct discrete design in this form, run at the samples
  /// on its own ZOH model at the period (linear/discretization.hpp), with u_{k-1} as computed;
  /// nullopt: the continuous observer above, integrated on the held y_k.
  std::optional<DiscreteObserverForm> discrete_observer;
};

/// The map s_{k+1} = M s_k of one period, s_k = [x_k; xhat_k (with an observer); u_{k-1}].
/// Requires T > 0 and 0 <= delay <= T.
Eigen::MatrixXd SampledLoopMap(const SampledLoop& loop, double T, double delay);

/// The spectral radius of SampledLoopMap.
double SampledSpectralRadius(const SampledLoop& loop, double T, double delay);

struct MaxSampleTime {
  /// The largest T* with the loop stable for every T in (0, T*]; nullopt when the loop is
  /// already unstable at the smallest period scanned, `upper` when stable over the whole scan.
  std::optional<double> max_stable_sample_time;
  bool stable_over_scan = false;                ///< no crossing found up to `upper`
  std::vector<std::pair<double, double>> scan;  ///< (T, spectral radius), T increasing
  std::string method;
};

/// T* of `loop`: a logarithmic scan of T over [lower, upper] (`points` periods; with a fixed
/// `delay` in s, only periods T >= delay), then bisection on the first crossing of radius 1 to
/// a relative `tolerance`. Stability between two stable scan points is assumed (`method` says
/// so). Requires 0 < lower < upper, points >= 2.
MaxSampleTime FindMaxStableSampleTime(const SampledLoop& loop, double lower = 1e-5,
                                      double upper = 1.0, int points = 60,
                                      std::optional<double> delay = std::nullopt,
                                      double tolerance = 1e-6);

}  // namespace armctl::linear
