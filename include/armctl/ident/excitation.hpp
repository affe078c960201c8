#pragma once

// An excitation trajectory for identifying an arm of n joints (armctl excite): a finite Fourier
// series per joint (Swevers et al. 1997),
//
//   q_j(t) = c_j + sum_k a_jk / (k wf) sin(k wf t) - b_jk / (k wf) cos(k wf t),  k = 1..N,
//
// periodic with wf = 2 pi / duration, so that a test can repeat it and average. Each joint's
// coefficients satisfy qd_j(0) = sum_k a_jk = 0 and qdd_j(0) = wf sum_k k b_jk = 0: the arm
// starts from rest at q(0) (and returns there at the end of each period).
//
// How it is optimised. The coefficients' shape is searched for the smallest condition number of
// the base regressor Y(q, qd, qdd) (the thesis arm's of model/base_parameters.hpp, a chain's of
// ident/chain_base_parameters.hpp) stacked over a grid of the period,
// with its columns scaled to unit norm (the number armctl identify reports, units do not
// count). The limits are met by construction, not by penalties: each joint's motion is centred
// in its joint range and scaled to the largest amplitude that keeps it inside the range and
// under its velocity limit; then all joints' motions are scaled down together, by bisection,
// until the nominal arm's inverse dynamics stays under the torque limits. The search is
// Nelder-Mead from several starts (a fixed seed: the result is reproducible), and the final
// trajectory is checked at every output sample.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "armctl/ident/identification.hpp"
#include "armctl/model/arm_parameters.hpp"

namespace armctl::ident {

/// What the trajectory must stay within, per joint (n entries each; the defaults are the
/// thesis arm's two).
struct ExcitationLimits {
  Eigen::VectorXd q_min = Eigen::Vector2d{-1.0, -1.0};  ///< rad (q2 relative to link 1)
  Eigen::VectorXd q_max = Eigen::Vector2d{1.0, 1.0};    ///< rad
  Eigen::VectorXd qd_max = Eigen::Vector2d{3.0, 3.0};   ///< rad/s, |qd_j|
  /// N m, |tau_j| of the nominal arm's inverse dynamics
  Eigen::VectorXd u_max = Eigen::Vector2d{100.0, 30.0};
  int joints() const { return static_cast<int>(q_min.size()); }
  /// Empty when valid, else one line naming the bad field.
  std::string Validate() const;
};

/// The arm a trajectory is designed for: the regressor of its base parameters, whose condition
/// number is minimised, and the nominal arm's inverse dynamics, whose torques are held within
/// the limits. Both may keep scratch of their own (one thread at a time).
struct ExcitationModel {
  RegressorModel regressor;
  std::function<void(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                     const Eigen::VectorXd& qdd, Eigen::VectorXd& tau)>
      inverse_dynamics;
  int joints() const { return regressor.joints; }
};

/// The thesis arm's: its seven base parameters and closed-form inverse dynamics.
ExcitationModel TwoLinkExcitationModel(const model::ArmParameters& nominal);

struct ExcitationOptions {
  double duration = 10.0;     ///< s, one period of the series
  int harmonics = 5;          ///< N, per joint (>= 2: two are spent on starting at rest)
  double sample_time = 1e-3;  ///< s, between the rows of the written reference
  int starts = 4;             ///< Nelder-Mead starts
  int evaluations = 3000;     ///< per start, at most
  std::uint64_t seed = 1;     ///< of the starts
  /// Called after each start with the starts done and the best condition number so far
  /// (infinite while none fits the limits): a caller's progress line. May be empty.
  std::function<void(int done, int starts, double best)> progress;
  /// Empty when valid, else one line naming the bad field.
  std::string Validate() const;
};

/// The most rows a written reference has (about 170 MB of CSV, and as much again in memory).
inline constexpr long kMaxExcitationRows = 1'000'000;

/// One joint-space Fourier trajectory (see the header).
struct FourierTrajectory {
  double wf = 0.0;       ///< rad/s, base frequency
  Eigen::VectorXd c;     ///< rad, offsets (n)
  Eigen::MatrixXd a, b;  ///< rad/s, n x N coefficients

  struct Point {
    Eigen::VectorXd q, qd, qdd;
  };
  Point At(double t) const;
  int joints() const { return static_cast<int>(c.size()); }
};

struct Excitation {
  FourierTrajectory trajectory;
  double duration = 0.0;          ///< s
  double sample_time = 0.0;       ///< s
  double condition_number = 0.0;  ///< of the scaled regressor over the output samples
  /// Over the output samples, per joint: the range used, the largest |qd| and |tau| (nominal).
  Eigen::VectorXd q_low, q_high, qd_peak, u_peak;
  int evaluations = 0;  ///< of the objective, over all starts
};

/// The best-conditioned trajectory found within `limits` for the arm `model`.
/// @throws std::invalid_argument naming the bad field of `limits` or `options` (limits not of
///         the model's joints among them), or when the nominal arm cannot even hold still at
///         the centre of the joint ranges under the torque limits.
Excitation DesignExcitation(const ExcitationModel& model, const ExcitationLimits& limits,
                            const ExcitationOptions& options = {});
/// The thesis arm's (TwoLinkExcitationModel).
Excitation DesignExcitation(const model::ArmParameters& nominal, const ExcitationLimits& limits,
                            const ExcitationOptions& options = {});

/// The reference to follow, as CSV: header t,q1..qn,dq1..dqn,ddq1..ddqn,u1..un (s, rad, rad/s,
/// rad/s^2, N m: the feedforward torque of the model's nominal arm), one row per sample over
/// one period, the last row at t = duration (back at the start).
std::string ExcitationCsv(const Excitation& excitation, const ExcitationModel& model);
/// The thesis arm's.
std::string ExcitationCsv(const Excitation& excitation, const model::ArmParameters& nominal);

/// The header line of ExcitationCsv for n joints (without the newline).
std::string ExcitationCsvHeader(int joints);

/// The thesis arm's header line.
inline constexpr std::string_view kExcitationCsvHeader = "t,q1,q2,dq1,dq2,ddq1,ddq2,u1,u2";

}  // namespace armctl::ident
