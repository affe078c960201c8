#include "armctl/control/pd_gravity.hpp"

#include <fmt/format.h>

#include <cmath>

#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::control {

namespace {

bool Positive(const Eigen::Vector2d& v) { return v.allFinite() && (v.array() > 0.0).all(); }

}  // namespace

const char* ToString(PdGravityStatus status) {
  switch (status) {
    case PdGravityStatus::kSuccess:
      return "success";
    case PdGravityStatus::kInvalidGains:
      return "invalid gains";
  }
  return "?";
}

PdGains PdGainsFromBandwidth(const model::ArmParameters& arm, const Eigen::Vector2d& target,
                             double bandwidth, double damping) {
  const Eigen::Vector2d inertia = model::MassMatrix(arm, target).diagonal();
  const Eigen::Vector2d friction = model::DampingMatrix(arm).diagonal();
  return {bandwidth * bandwidth * inertia, 2.0 * damping * bandwidth * inertia - friction};
}

PdGravityResult DesignPdGravity(const linear::ArmLinearization& lin, const PdGains& gains) {
  PdGravityResult r;
  r.gains = gains;
  r.target = lin.x0.head<2>();
  if (!Positive(gains.kp) || !Positive(gains.kd) || !lin.x0.allFinite()) {
    r.message = fmt::format(
        "kp = [{:.6g}, {:.6g}], kd = [{:.6g}, {:.6g}]: every gain must be finite and > 0 (from a "
        "bandwidth, kd <= 0 means a joint's friction alone damps it more than asked: raise the "
        "bandwidth or give kp and kd)",
        gains.kp(0), gains.kp(1), gains.kd(0), gains.kd(1));
    return r;
  }
  r.K.leftCols<2>() = gains.kp.asDiagonal();
  r.K.rightCols<2>() = gains.kd.asDiagonal();
  // At rest at q*, A = [0 I; -M^-1 dG/dq, -M^-1 D] and B = [0; M^-1], so dG/dq = -M A_21.
  const Eigen::MatrixXd& A = lin.sys.A;
  const Eigen::Matrix2d M = Eigen::Matrix2d(lin.sys.B.bottomRows<2>()).inverse();
  const Eigen::Matrix2d dG = -M * A.bottomLeftCorner<2, 2>();
  r.linearised_K = r.K;
  r.linearised_K.leftCols(2) -= dG;
  const Eigen::MatrixXd closed = A - lin.sys.B * r.linearised_K;
  r.closed_loop_poles = Eigen::EigenSolver<Eigen::MatrixXd>(closed, false).eigenvalues();
  r.status = PdGravityStatus::kSuccess;
  return r;
}

}  // namespace armctl::control
