#pragma once

// Performance figures of one closed-loop run, computed on the output grid. Every definition
// is stated here because the thesis never defines "settling time" (docs/thesis-notes.md, item 8).
//
// With the error e(t) = x(t) - target (target: the controller's operating point; for a
// natural response, the final sample, as MATLAB's lsiminfo uses by default):
// - position settling time, the settling time an engineer means: the time after which every
//   joint's |q_i(t) - q_i*| stays within its band, 2 % of the joint's initial error |e_i(0)| or
//   an absolute position_band_floor (1e-3 rad) where that is larger (a start at or near the
//   target), interpolated as below; none when a joint is still outside at the end. Velocities
//   and torques are separate axes.
// - settling time (lsiminfo's definition, what the thesis's figures show): the time after which
//   |e(t)| stays within 2% of its peak max |e|, linearly interpolated between the last sample
//   outside the band and the next; none when the last sample is still outside; 0 when e is
//   identically 0. Of ||x - target|| (norm_settling_time) it mixes rad and rad/s.
// - overshoot (positions only): how far q_i goes past the target on the side opposite to
//   where it started, in % of the initial error |e_i(0)|; none when |e_i(0)| is below
//   position_band_floor (a start on the target, or a reference's rounding off it: a percentage
//   of nothing).
// - IAE = integral |e_i| dt, ISE = integral e_i^2 dt (trapezoidal rule).
// - control energy = integral |u|^2 dt, N^2 m^2 s; peak |u_i|; peak |qdot_i|.
// - time at the velocity limit per joint: the time held by the saturated integrator, summed
//   between the located switches (exact, not sampled).
// - with an observer, the estimation error's settling time: of ||x - xhat||, 2% of its peak.
// - with a validity box (a TS model's), the first time the state leaves it.
// - tracking (issue 38), of the position error q_i - q_d,i against the run's reference (the
//   target's angles without one): its RMS, sqrt(integral e^2 dt / duration), and its peak; the
//   share of the run's duration at a torque limit (some |u_i| >= limit_i (1 - 1e-9) at the start
//   of an output interval); the total variation of each u_i per second, sum |u_i(t_k+1) -
//   u_i(t_k)| / duration, on the output grid (chattering: a digital controller's steps counted
//   when the grid is at least as fine as its period).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "armctl/sim/simulator.hpp"

namespace armctl::sim {

struct StateMetrics {
  std::optional<double> settling_time;      ///< s
  std::optional<double> overshoot_percent;  ///< %, positions only
  double iae = 0.0;
  double ise = 0.0;
  double peak_abs_error = 0.0;
};

/// Sized by the run (ComputeMetrics): n joints, 2n states (q then qdot); the 2-link arm's
/// sizes when default-constructed.
struct RunMetrics {
  std::vector<StateMetrics> states = std::vector<StateMetrics>(4);    ///< one per state
  std::optional<double> position_settling_time;                       ///< s, every joint
  Eigen::VectorXd position_band = Eigen::VectorXd::Zero(2);           ///< rad, per joint
  Eigen::VectorXd final_position_error = Eigen::VectorXd::Zero(2);    ///< q(t_end) - q*, rad
  std::optional<double> norm_settling_time;                           ///< of ||x - target||
  double control_energy = 0.0;                                        ///< N^2 m^2 s
  Eigen::VectorXd peak_torque = Eigen::VectorXd::Zero(2);             ///< N m
  Eigen::VectorXd peak_velocity = Eigen::VectorXd::Zero(2);           ///< rad/s
  Eigen::VectorXd time_at_velocity_limit = Eigen::VectorXd::Zero(2);  ///< s
  std::optional<double> estimation_settling_time;                     ///< s, with an observer
  double final_error_norm = 0.0;                                      ///< ||x(t_end) - target||
  /// With a validity box: the first output time at which some |x_i| exceeds box_i (a TS-fuzzy
  /// loop outside the box its model is exact in, where the design guarantees nothing).
  std::optional<double> left_box_time;
  Eigen::VectorXd rms_tracking_error = Eigen::VectorXd::Zero(2);   ///< rad, per joint
  Eigen::VectorXd peak_tracking_error = Eigen::VectorXd::Zero(2);  ///< rad, per joint
  double saturation_fraction = 0.0;                                ///< of the duration, [0, 1]
  Eigen::VectorXd torque_variation = Eigen::VectorXd::Zero(2);     ///< N m/s, per joint
};

struct MetricsOptions {
  double settling_band = 0.02;                  ///< fraction of the peak error
  double position_band = 0.02;                  ///< fraction of each joint's initial error
  double position_band_floor = 1e-3;            ///< rad: the band of a start near the target
  std::optional<model::Vector4d> validity_box;  ///< |x_i| <= box_i where a model holds
  /// N m per joint: the run's torque limit (saturation_fraction); nullopt: none.
  std::optional<Eigen::VectorXd> torque_limit;
};

/// Settling time of a sampled error signal (lsiminfo's definition, see above).
std::optional<double> SettlingTime(const Eigen::Ref<const Eigen::VectorXd>& t,
                                   const Eigen::Ref<const Eigen::VectorXd>& error, double band);

/// The time after which |error| stays within `limit` (> 0), interpolated between the last
/// sample outside and the next; t(0) when no sample is outside, none when the last one is.
std::optional<double> TimeWithin(const Eigen::Ref<const Eigen::VectorXd>& t,
                                 const Eigen::Ref<const Eigen::VectorXd>& error, double limit);

/// The integral of ||x - target|| over the run, by the trapezoidal rule on its output grid
/// (rad s; the sweep ranks the runs that do not settle by it).
double NormIntegral(const SimulationResult& result, const Eigen::VectorXd& target);

/// Metrics of a finished run of n joints (precondition: result.ok(), at least 2 samples, x of
/// 2n columns and u of n, `target` and a validity box of 2n entries). `target` of nullopt means
/// the final sample.
RunMetrics ComputeMetrics(const SimulationResult& result,
                          const std::optional<Eigen::VectorXd>& target,
                          const MetricsOptions& options = {});

}  // namespace armctl::sim
