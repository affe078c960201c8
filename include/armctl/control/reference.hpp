#pragma once

// The desired joint motions a simulation can follow (issue 38): a rest-to-rest quintic move and
// a sinusoid, each with its exact velocity and acceleration.

#include <Eigen/Core>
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

using JointReference = std::variant<QuinticReference, SinusoidReference>;

/// The desired motion at time t (s): q_d, its exact first and second derivatives.
DesiredMotion DesiredAt(const JointReference& reference, double t);

/// "quintic", "sinusoid".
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
