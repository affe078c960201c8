#include "armctl/control/chain_pd_gravity.hpp"

namespace armctl::control {

ChainPdGains ChainPdGainsFromBandwidth(model::ChainDynamics& dynamics,
                                       const Eigen::VectorXd& target, double bandwidth,
                                       double damping) {
  Eigen::MatrixXd M;
  dynamics.MassMatrix(target, M);
  const Eigen::Index n = dynamics.dof();
  Eigen::VectorXd friction(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    friction(i) = dynamics.chain().joints[static_cast<size_t>(i)].damping;
  }
  const Eigen::VectorXd inertia = M.diagonal();
  return {bandwidth * bandwidth * inertia, 2.0 * damping * bandwidth * inertia - friction};
}

TrackingLawStatus CheckChainPdGains(const ChainPdGains& gains, Eigen::Index n, std::string* why) {
  const bool ok = ValidGains(gains.kp, n, kMaxTrackingGain, "kp", why) &&
                  ValidGains(gains.kd, n, kMaxTrackingGain, "kd", why);
  return ok ? TrackingLawStatus::kSuccess : TrackingLawStatus::kInvalidGains;
}

ChainPdGravityLaw::ChainPdGravityLaw(const model::SerialChain& arm, ChainPdGains gains)
    : dynamics_(arm), gains_(std::move(gains)) {
  q_.resize(dynamics_.dof());
  zero_ = Eigen::VectorXd::Zero(dynamics_.dof());
}

void ChainPdGravityLaw::Torque(const DesiredMotion& d, const Eigen::VectorXd& x,
                               const Eigen::VectorXd& /*w*/, Eigen::VectorXd& u) {
  const Eigen::Index n = dynamics_.dof();
  q_ = x.head(n);
  // G(q): inverse dynamics at rest (no damping, no friction at qd = 0).
  dynamics_.InverseDynamics(q_, zero_, zero_, u);
  u -= gains_.kp.cwiseProduct(q_ - d.q) + gains_.kd.cwiseProduct(x.tail(n) - d.qd);
}

std::unique_ptr<TrackingLaw> ChainPdGravityLaw::Clone() const {
  return std::make_unique<ChainPdGravityLaw>(*this);
}

}  // namespace armctl::control
