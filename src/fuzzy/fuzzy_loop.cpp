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

namespace {

// sum h_i (A_i xhat + B_i (u - G(y)) + K_i v), the memberships of the premise state, y the
// previous reading's angles.
model::Vector4d BlendedUpdate(const TsModel& model, PremiseSource source,
                              const std::vector<SampledRule>& rules,
                              const model::Vector4d& xhat_prev, const Eigen::Vector2d& u_prev,
                              const model::Vector4d& reading_prev, const Eigen::Vector2d& v) {
  std::array<double, 128> h{};
  model.Weights(source == PremiseSource::kPlant ? reading_prev : xhat_prev, h.data());
  const Eigen::Vector2d u_model =
      u_prev - model::GravityVector(model.parameters(), reading_prev.head<2>());
  model::Vector4d next = model::Vector4d::Zero();
  for (size_t i = 0; i < rules.size(); ++i) {
    if (h[i] == 0.0) continue;
    next.noalias() += h[i] * (rules[i].A * xhat_prev + rules[i].B * u_model + rules[i].K * v);
  }
  return next;
}

}  // namespace

DiscreteTsObserver::DiscreteTsObserver(std::shared_ptr<const TsModel> model, double sample_time,
                                       std::vector<Eigen::Matrix<double, 4, 2>> K,
                                       PremiseSource source)
    : sim::DiscreteObserver(sample_time), model_(std::move(model)), source_(source) {
  assert(static_cast<int>(K.size()) == model_->rules() && K.size() <= 128);
  rules_.reserve(K.size());
  for (size_t i = 0; i < K.size(); ++i) {
    const Vertex& v = model_->vertices()[i];
    const linear::DiscreteModel d = linear::ZeroOrderHold(v.A, v.B, sample_time);
    rules_.push_back({d.Ad, d.Bd, K[i]});
  }
}

model::Vector4d DiscreteTsObserver::Update(const model::Vector4d& xhat_prev,
                                           const Eigen::Vector2d& u_prev,
                                           const model::Vector4d& reading_prev,
                                           const model::Vector4d& /*reading*/) const {
  const Eigen::Vector2d innovation = reading_prev.head<2>() - xhat_prev.head<2>();
  return BlendedUpdate(*model_, source_, rules_, xhat_prev, u_prev, reading_prev, innovation);
}

ZohTsObserver::ZohTsObserver(std::shared_ptr<const TsModel> model,
                             std::vector<Eigen::Matrix<double, 4, 2>> K, PremiseSource source,
                             double sample_time)
    : sim::DiscreteObserver(sample_time), model_(std::move(model)), source_(source) {
  assert(static_cast<int>(K.size()) == model_->rules() && K.size() <= 128);
  Eigen::Matrix<double, 2, 4> C = Eigen::Matrix<double, 2, 4>::Zero();
  C.leftCols<2>().setIdentity();
  rules_.reserve(K.size());
  for (size_t i = 0; i < K.size(); ++i) {
    const Vertex& v = model_->vertices()[i];
    Eigen::Matrix4d inputs;
    inputs << v.B, K[i];
    const linear::DiscreteModel d = linear::ZeroOrderHold(v.A - K[i] * C, inputs, sample_time);
    rules_.push_back({d.Ad, d.Bd.leftCols<2>(), d.Bd.rightCols<2>()});
  }
}

model::Vector4d ZohTsObserver::Update(const model::Vector4d& xhat_prev,
                                      const Eigen::Vector2d& u_prev,
                                      const model::Vector4d& reading_prev,
                                      const model::Vector4d& /*reading*/) const {
  return BlendedUpdate(*model_, source_, rules_, xhat_prev, u_prev, reading_prev,
                       reading_prev.head<2>());
}

}  // namespace armctl::fuzzy
