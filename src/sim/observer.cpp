#include "armctl/sim/observer.hpp"

#include "armctl/linear/discretization.hpp"

namespace armctl::sim {

LuenbergerObserver::LuenbergerObserver(const linear::ArmLinearization& lin,
                                       const Eigen::Matrix<double, 4, 2>& L)
    : A_(lin.sys.A), B_(lin.sys.B), L_(L), x0_(lin.x0), u0_(lin.u0) {}

model::Vector4d LuenbergerObserver::Derivative(const model::Vector4d& xhat,
                                               const Eigen::Vector2d& u, const Eigen::Vector2d& y,
                                               const model::Vector4d& /*x_true*/) const {
  return A_ * (xhat - x0_) + B_ * (u - u0_) + L_ * (y - xhat.head<2>());
}

DiscreteLuenbergerObserver::DiscreteLuenbergerObserver(const linear::ArmLinearization& lin,
                                                       double sample_time,
                                                       const Eigen::Matrix<double, 4, 2>& L,
                                                       linear::DiscreteObserverForm form)
    : DiscreteObserver(sample_time),
      L_(L),
      x0_(lin.x0),
      u0_(lin.u0),
      current_(form == linear::DiscreteObserverForm::kCurrent) {
  const linear::DiscreteModel d = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, sample_time);
  Ad_ = d.Ad;
  Bd_ = d.Bd;
}

model::Vector4d DiscreteLuenbergerObserver::Start(const model::Vector4d& xhat0,
                                                  const model::Vector4d& reading) const {
  if (!current_) return xhat0;
  return xhat0 + L_ * (reading.head<2>() - xhat0.head<2>());
}

model::Vector4d DiscreteLuenbergerObserver::Update(const model::Vector4d& xhat_prev,
                                                   const Eigen::Vector2d& u_prev,
                                                   const model::Vector4d& reading_prev,
                                                   const model::Vector4d& reading) const {
  const model::Vector4d predicted = x0_ + Ad_ * (xhat_prev - x0_) + Bd_ * (u_prev - u0_);
  if (current_) return predicted + L_ * (reading.head<2>() - predicted.head<2>());
  return predicted + L_ * (reading_prev.head<2>() - xhat_prev.head<2>());
}

ZohLuenbergerObserver::ZohLuenbergerObserver(const linear::ArmLinearization& lin,
                                             const Eigen::Matrix<double, 4, 2>& L,
                                             double sample_time)
    : DiscreteObserver(sample_time), x0_(lin.x0), u0_(lin.u0), y0_(lin.sys.C * lin.x0) {
  const Eigen::Matrix4d A_obs = lin.sys.A - L * lin.sys.C;
  Eigen::Matrix<double, 4, 4> inputs;
  inputs << lin.sys.B, L;
  const linear::DiscreteModel d = linear::ZeroOrderHold(A_obs, inputs, sample_time);
  Phi_ = d.Ad;
  Gu_ = d.Bd.leftCols<2>();
  Gy_ = d.Bd.rightCols<2>();
}

model::Vector4d ZohLuenbergerObserver::Update(const model::Vector4d& xhat_prev,
                                              const Eigen::Vector2d& u_prev,
                                              const model::Vector4d& reading_prev,
                                              const model::Vector4d& /*reading*/) const {
  return x0_ + Phi_ * (xhat_prev - x0_) + Gu_ * (u_prev - u0_) +
         Gy_ * (reading_prev.head<2>() - y0_);
}

}  // namespace armctl::sim
