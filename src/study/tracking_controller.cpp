#include "armctl/study/tracking_controller.hpp"

namespace armctl::study {

TrackingController::TrackingController(std::unique_ptr<control::TrackingLaw> law,
                                       std::optional<control::JointReference> reference,
                                       const Eigen::VectorXd& target)
    : law_(std::move(law)),
      reference_(std::move(reference)),
      rest_(control::DesiredMotion::RestAt(target)) {}

control::DesiredMotion TrackingController::DesiredAt(double t) const {
  return reference_ ? control::DesiredAt(*reference_, t) : rest_;
}

const control::DesiredMotion& TrackingController::At(double t) {
  if (!reference_) return rest_;
  if (!at_ || at_t_ != t) {
    at_ = control::DesiredAt(*reference_, t);
    at_t_ = t;
  }
  return *at_;
}

void TrackingController::Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                                Eigen::VectorXd& u) {
  law_->Torque(At(t), x, w, u);
}

void TrackingController::Rate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                              Eigen::VectorXd& wdot) {
  law_->Rate(At(t), x, w, wdot);
}

}  // namespace armctl::study
