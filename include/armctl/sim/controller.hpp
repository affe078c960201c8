#pragma once

// Controllers of the closed-loop simulations: u = Control(x), where x is the state the
// controller is given (the true state, or an observer's estimate).

#include <Eigen/Core>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::sim {

class Controller {
 public:
  virtual ~Controller() = default;
  /// Joint torques for the state x, N m. Must be cheap and allocation-free.
  virtual Eigen::Vector2d Control(const model::Vector4d& x) const = 0;
};

/// Linear state feedback about an operating point, u = u0 - K (x - x0), optionally with
/// gravity compensation: u = G(q) - K (x - x0) (section 2.3; then u0 is not added).
class StateFeedbackController final : public Controller {
 public:
  /// K is 2 x 4. With a `gravity` model, the feedforward is G(q) at the current q.
  StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K, const model::Vector4d& x0,
                          const Eigen::Vector2d& u0);
  StateFeedbackController(const Eigen::Matrix<double, 2, 4>& K, const model::Vector4d& x0,
                          const model::ArmParameters& gravity);
  Eigen::Vector2d Control(const model::Vector4d& x) const override;

 private:
  Eigen::Matrix<double, 2, 4> K_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
  bool compensate_gravity_ = false;
  model::ArmParameters p_;
};

}  // namespace armctl::sim
