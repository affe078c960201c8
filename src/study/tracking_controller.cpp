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

void TrackingController::Torque(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                                Eigen::VectorXd& u) {
  if (reference_) {
    law_->Torque(control::DesiredAt(*reference_, t), x, w, u);
  } else {
    law_->Torque(rest_, x, w, u);
  }
}

void TrackingController::Rate(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                              Eigen::VectorXd& wdot) {
  if (reference_) {
    law_->Rate(control::DesiredAt(*reference_, t), x, w, wdot);
  } else {
    law_->Rate(rest_, x, w, wdot);
  }
}

}  // namespace armctl::study
