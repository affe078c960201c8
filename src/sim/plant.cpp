#include "armctl/sim/plant.hpp"

#include <stdexcept>

namespace armctl::sim {

Vector4d Plant::Derivative(const Vector4d&, const Eigen::Vector2d&) const {
  throw std::logic_error("Derivative() called on a stepped plant");
}
double Plant::step_size() const { throw std::logic_error("step_size() called on an ODE plant"); }
void Plant::Reset(const Vector4d&) { throw std::logic_error("Reset() called on an ODE plant"); }
bool Plant::Step(const Eigen::Vector2d&, Vector4d*, std::string*) {
  throw std::logic_error("Step() called on an ODE plant");
}
void Plant::SetVelocityLimit(std::optional<double>) {
  throw std::logic_error("SetVelocityLimit() on an ODE plant");
}

LinearPlant::LinearPlant(const linear::ArmLinearization& lin)
    : A_(lin.sys.A), B_(lin.sys.B), x0_(lin.x0), u0_(lin.u0), residual_(lin.residual) {}

Vector4d LinearPlant::Derivative(const Vector4d& x, const Eigen::Vector2d& u) const {
  return A_ * (x - x0_) + B_ * (u - u0_) + residual_;
}

}  // namespace armctl::sim
