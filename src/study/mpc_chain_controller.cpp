#include "armctl/study/mpc_chain_controller.hpp"

#include "armctl/demand.hpp"
#include "strategies/study.hpp"

namespace armctl::study {

MpcChainController::MpcChainController(const control::MpcResult& design,
                                       const model::SerialChain& arm, double sample_time,
                                       std::optional<control::JointReference> reference)
    : sample_time_(sample_time), reference_(std::move(reference)) {
  if (!reference_) {
    linear_ = std::make_unique<control::MpcController>(design);
    return;
  }
  const model::SerialChain model = control::WithoutCoulombFriction(arm);
  along_ =
      std::make_unique<control::NmpcResult>(control::AlongTheReference(design, model, sample_time));
  shooting_ = std::make_unique<control::NmpcController>(*along_);
  model_ = std::make_unique<control::ModelTorques>(model);
  horizon_ = control::HorizonReference::Hold(design.x0, design.u0, design.horizon);
}

MpcChainController::MpcChainController(const control::NmpcResult& design,
                                       std::optional<control::JointReference> reference)
    : sample_time_(design.sample_time),
      reference_(std::move(reference)),
      shooting_(std::make_unique<control::NmpcController>(design)) {
  const auto* arm = std::get_if<model::SerialChain>(&design.arm);
  ARMCTL_DEMAND(arm != nullptr, "MpcChainController: an NMPC designed on a chain");
  if (!reference_) return;
  model_ = std::make_unique<control::ModelTorques>(*arm);
  horizon_ = control::HorizonReference::Hold(design.x_target, design.u_target, design.horizon);
}

void MpcChainController::Sample(double t) {
  const Eigen::Index n = model_->dof();
  for (size_t j = 0; j < horizon_.x.size(); ++j) {
    const control::DesiredMotion d =
        control::DesiredAt(*reference_, t + static_cast<double>(j) * sample_time_);
    horizon_.x[j].head(n) = d.q;
    horizon_.x[j].tail(n) = d.qd;
    if (j < horizon_.u.size()) model_->InverseDynamics(d.q, d.qd, d.qdd, horizon_.u[j]);
  }
}

void MpcChainController::Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& /*w*/,
                                Eigen::VectorXd& u) {
  if (linear_) {
    linear_->Step(x, u);
    return;
  }
  if (reference_) {
    Sample(t);
    shooting_->Follow(horizon_);
  }
  u = shooting_->Step(x);
}

std::optional<double> MpcChainController::last_solve_seconds() const {
  return (linear_ ? linear_->solver_report() : shooting_->solver_report()).last_solve_seconds;
}

std::optional<sim::SolverReport> MpcChainController::solver_report() const {
  return kinds::SolverReportOf(linear_ ? linear_->solver_report() : shooting_->solver_report());
}

}  // namespace armctl::study
