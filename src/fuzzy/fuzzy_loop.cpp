#include "armctl/fuzzy/fuzzy_loop.hpp"

#include <array>
#include <cassert>

#include "armctl/linear/discretization.hpp"

namespace armctl::fuzzy {

PdcController::PdcController(std::shared_ptr<const TsModel> model,
                             std::vector<Eigen::Matrix<double, 2, 4>> F)
    : model_(std::move(model)), F_(std::move(F)) {
  // Built from a design on the same model (a contract, not input); Control's weights fit 128.
  assert(static_cast<int>(F_.size()) == model_->rules() && F_.size() <= 128);
}

Eigen::Vector2d PdcController::Control(const model::Vector4d& x) const {
  std::array<double, 128> h{};
  model_->Weights(x, h.data());
  Eigen::Vector2d u = model::GravityVector(model_->parameters(), x.head<2>());
  for (size_t i = 0; i < F_.size(); ++i) {
    if (h[i] != 0.0) u.noalias() -= h[i] * (F_[i] * x);
  }
  return u;
}

TsObserver::TsObserver(std::shared_ptr<const TsModel> model,
                       std::vector<Eigen::Matrix<double, 4, 2>> K, PremiseSource source)
    : model_(std::move(model)), K_(std::move(K)), source_(source) {
  assert(static_cast<int>(K_.size()) == model_->rules() && K_.size() <= 128);
}

model::Vector4d TsObserver::Derivative(const model::Vector4d& xhat, const Eigen::Vector2d& u,
                                       const Eigen::Vector2d& y,
                                       const model::Vector4d& x_true) const {
  std::array<double, 128> h{};
  model_->Weights(source_ == PremiseSource::kPlant ? x_true : xhat, h.data());
  const Eigen::Vector2d u_model = u - model::GravityVector(model_->parameters(), y);
  const Eigen::Vector2d innovation = y - xhat.head<2>();
  model::Vector4d d = model::Vector4d::Zero();
  const auto& v = model_->vertices();
  for (size_t i = 0; i < K_.size(); ++i) {
    if (h[i] == 0.0) continue;
    d.noalias() += h[i] * (v[i].A * xhat + v[i].B * u_model + K_[i] * innovation);
  }
  return d;
}

DiscreteTsObserver::DiscreteTsObserver(std::shared_ptr<const TsModel> model, double sample_time,
                                       std::vector<Eigen::Matrix<double, 4, 2>> K,
                                       PremiseSource source)
    : sim::DiscreteObserver(sample_time),
      model_(std::move(model)),
      K_(std::move(K)),
      source_(source) {
  assert(static_cast<int>(K_.size()) == model_->rules() && K_.size() <= 128);
  discrete_.reserve(K_.size());
  for (const Vertex& v : model_->vertices()) {
    const linear::DiscreteModel d = linear::ZeroOrderHold(v.A, v.B, sample_time);
    discrete_.push_back({d.Ad, d.Bd});
  }
}

model::Vector4d DiscreteTsObserver::Start(const model::Vector4d& xhat0,
                                          const model::Vector4d& /*reading*/) const {
  return xhat0;
}

model::Vector4d DiscreteTsObserver::Update(const model::Vector4d& xhat_prev,
                                           const Eigen::Vector2d& u_prev,
                                           const model::Vector4d& reading_prev,
                                           const model::Vector4d& /*reading*/) const {
  std::array<double, 128> h{};
  model_->Weights(source_ == PremiseSource::kPlant ? reading_prev : xhat_prev, h.data());
  const Eigen::Vector2d y = reading_prev.head<2>();
  const Eigen::Vector2d u_model = u_prev - model::GravityVector(model_->parameters(), y);
  const Eigen::Vector2d innovation = y - xhat_prev.head<2>();
  model::Vector4d next = model::Vector4d::Zero();
  for (size_t i = 0; i < K_.size(); ++i) {
    if (h[i] == 0.0) continue;
    next.noalias() +=
        h[i] * (discrete_[i].A * xhat_prev + discrete_[i].B * u_model + K_[i] * innovation);
  }
  return next;
}

}  // namespace armctl::fuzzy
