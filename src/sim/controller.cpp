#include "armctl/sim/controller.hpp"

namespace armctl::sim {

StateFeedbackController::StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K,
                                                 const model::Vector4d& x0,
                                                 const Eigen::Vector2d& u0)
    : K_(K), x0_(x0), u0_(u0) {}

StateFeedbackController::StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K,
                                                 const model::Vector4d& x0,
                                                 const model::ArmParameters& gravity)
    : K_(K), x0_(x0), u0_(Eigen::Vector2d::Zero()), compensate_gravity_(true), p_(gravity) {}

Eigen::Vector2d StateFeedbackController::Control(const model::Vector4d& x) const {
  const Eigen::Vector2d feedback = -K_ * (x - x0_);
  if (compensate_gravity_) return model::GravityVector(p_, x.head<2>()) + feedback;
  return u0_ + feedback;
}

}  // namespace armctl::sim
