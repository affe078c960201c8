#include "armctl/sim/plant.hpp"

namespace armctl::sim {

LinearPlant::LinearPlant(const linear::ArmLinearization& lin)
    : A_(lin.sys.A), B_(lin.sys.B), x0_(lin.x0), u0_(lin.u0), residual_(lin.residual) {}

Vector4d LinearPlant::Derivative(const Vector4d& x, const Eigen::Vector2d& u) const {
  return A_ * (x - x0_) + B_ * (u - u0_) + residual_;
}

}  // namespace armctl::sim
