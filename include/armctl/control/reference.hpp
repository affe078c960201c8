#pragma once

// The desired joint motions a simulation can follow (issue 38): a rest-to-rest quintic move, a
// sinusoid, and a spline through sampled angles, each with its exact velocity and acceleration.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <variant>

#include "armctl/control/tracking_law.hpp"

namespace armctl::control {

/// Rest to rest from `from` to `to` in `duration` s: q_d = from + (to - from) p(t / duration),
/// p(s) = 10 s^3 - 15 s^4 + 6 s^5 (zero velocity and acceleration at both ends), held at `to`
/// afterwards (and at `from` before t = 0).
struct QuinticReference {
  Eigen::VectorXd from, to;  ///< rad, n entries
  double duration = 1.0;     ///< s, > 0
};

/// q_d = offset + amplitude sin(2 pi frequency t), per joint; frequency in Hz.
struct SinusoidReference {
  Eigen::VectorXd offset, amplitude, frequency;  ///< rad, rad, Hz; n entries
};

/// A piecewise polynomial through samples (t_k, q_k), k = 0..m-1, fitted by FitSplineReference:
/// on [t_k, t_k+1] each joint's q_d is a polynomial of degree at most 5 in tau = t - t_k, so that
/// its velocity and acceleration are its exact derivatives. Held at rest at the first sample
/// before t_0 and at the last after t_m-1.
struct SplineReference {
  std::string source;            ///< where the samples came from (a file), for messages
  Eigen::VectorXd knots;         ///< s, the sample times t_k, strictly increasing, m >= 2
  Eigen::MatrixXd coefficients;  ///< 6 (m - 1) x n: segment k's row 6 k + p multiplies tau^p
  Eigen::Index joints() const { return coefficients.cols(); }
};

/// The most samples a spline reference has.
inline constexpr Eigen::Index kMaxReferenceSamples = 1000000;

/// The spline through the samples t (m), q (m x n):
/// - positions only: the cubic spline with not-a-knot ends (C2: continuous acceleration, its
///   third derivative also continuous at t_1 and t_m-2, as scipy's CubicSpline by default); on 3
///   samples the parabola through them, on 2 the line;
/// - with velocities qd (m x n): the cubic Hermite through positions and velocities (C1);
/// - with velocities and accelerations qdd: the quintic Hermite through all three (C2).
/// Precondition: t strictly increasing, 2 <= m <= kMaxReferenceSamples, the matrices' shapes
/// agree, every value finite; qdd only with qd. Coefficients that are not finite (times too close,
/// or their spacings too far apart, for doubles) are the caller's to refuse.
SplineReference FitSplineReference(std::string source, const Eigen::VectorXd& t,
                                   const Eigen::MatrixXd& q,
                                   const std::optional<Eigen::MatrixXd>& qd = std::nullopt,
                                   const std::optional<Eigen::MatrixXd>& qdd = std::nullopt);

/// Where a spline reference goes: per joint the least and largest angle and the largest |q_d''|,
/// sampled at every knot and at kRangePoints points inside each segment (NaN where the spline is
/// not finite at one of them).
struct ReferenceRange {
  Eigen::VectorXd q_min, q_max, peak_acceleration;
};
inline constexpr int kRangePoints = 8;
ReferenceRange RangeOf(const SplineReference& r);

using JointReference = std::variant<QuinticReference, SinusoidReference, SplineReference>;

/// The desired motion at time t (s): q_d, its exact first and second derivatives.
DesiredMotion DesiredAt(const JointReference& reference, double t);

/// "quintic", "sinusoid", "csv".
const char* ToString(const JointReference& reference);

/// u = u0 - K (x - x_d), x_d = [q_d; qd_d]: linear state feedback designed for regulation about
/// (x0, u0), fed the reference through its error coordinates (x_d = x0 when regulating: then it
/// is the affine law itself). u0 is the torque that holds the operating point, not the desired
/// motion's: away from x0 the law relies on its gain alone.
class AffineTrackingLaw final : public TrackingLaw {
 public:
  /// K n x 2n, u0 n (the operating point x0 is the caller's regulation target: the desired
  /// motion (x0's angles, 0, 0)).
  AffineTrackingLaw(Eigen::MatrixXd K, Eigen::VectorXd u0);
  void Torque(const DesiredMotion& d, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
              Eigen::VectorXd& u) override;
  std::unique_ptr<TrackingLaw> Clone() const override;

 private:
  Eigen::MatrixXd K_;
  Eigen::VectorXd u0_, dx_;
};

}  // namespace armctl::control
