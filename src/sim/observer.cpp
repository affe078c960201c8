#include "armctl/sim/observer.hpp"

namespace armctl::sim {

LuenbergerObserver::LuenbergerObserver(const linear::ArmLinearization& lin,
                                       const Eigen::Matrix<double, 4, 2>& L)
    : A_(lin.sys.A), B_(lin.sys.B), L_(L), x0_(lin.x0), u0_(lin.u0) {}

model::Vector4d LuenbergerObserver::Derivative(const model::Vector4d& xhat,
                                               const Eigen::Vector2d& u, const Eigen::Vector2d& y,
                                               const model::Vector4d& /*x_true*/) const {
  return A_ * (xhat - x0_) + B_ * (u - u0_) + L_ * (y - xhat.head<2>());
}

}  // namespace armctl::sim
