#pragma once

// State observers of the closed-loop simulations. An observer has its own state xhat (4
// numbers here) and is integrated with the plant.

#include <Eigen/Core>

#include "armctl/linear/linearization.hpp"

namespace armctl::sim {

class Observer {
 public:
  virtual ~Observer() = default;
  /// d(xhat)/dt from the input u, the measurement y = [q1, q2] and (for observers whose
  /// premises come from the plant, as in the thesis's fuzzy simulation) the true state x.
  virtual model::Vector4d Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                                     const Eigen::Vector2d& y,
                                     const model::Vector4d& x_true) const = 0;
};

/// The Luenberger observer on the linear model about (x0, u0):
///   xhat' = A (xhat - x0) + B (u - u0) + L (y - C xhat)     (section 3.4; x0 = 0 there)
class LuenbergerObserver final : public Observer {
 public:
  LuenbergerObserver(const linear::ArmLinearization& lin, const Eigen::Matrix<double, 4, 2>& L);
  model::Vector4d Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                             const Eigen::Vector2d& y,
                             const model::Vector4d& x_true) const override;

 private:
  Eigen::Matrix4d A_;
  Eigen::Matrix<double, 4, 2> B_;
  Eigen::Matrix<double, 4, 2> L_;
  model::Vector4d x0_;
  Eigen::Vector2d u0_;
};

}  // namespace armctl::sim
