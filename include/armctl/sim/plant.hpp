#pragma once

// Plants of the closed-loop simulations. A plant takes joint torques u = [tau1, tau2] (N m),
// has the true state x = [q1, q2, q1dot, q2dot] and measures y = [q1, q2].
//
// Two kinds fit the one interface: an ODE plant gives xdot = f(x, u) and the simulator
// integrates it (with the controller and observer, continuous time); a stepped plant advances
// itself by a fixed physics step with the input held (a multibody engine such as MuJoCo).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::sim {

using model::Vector4d;

class Plant {
 public:
  enum class Kind { kOde, kStepped };

  virtual ~Plant() = default;
  virtual Kind kind() const = 0;
  /// Short name for reports: "linear", "nonlinear", "mujoco".
  virtual std::string_view name() const = 0;

  /// kOde: the state derivative. Must be cheap and allocation-free.
  virtual Vector4d Derivative(const Vector4d& x, const Eigen::Vector2d& u) const;

  /// kStepped: the fixed physics step, s.
  virtual double step_size() const;
  /// kStepped: sets the state (also the start of a run).
  virtual void Reset(const Vector4d& x0);
  /// kStepped: advances one step with u held; false (with *error) when the engine fails.
  virtual bool Step(const Eigen::Vector2d& u, Vector4d* x, std::string* error);
  /// kStepped: the velocity limit for the steps that follow (nullopt: none). A joint at +-limit
  /// whose free acceleration pushes outward is held there (zero acceleration), as the ODE
  /// plants' saturated integrator holds it; a velocity crossing the limit within a step ends
  /// the step at the limit.
  virtual void SetVelocityLimit(std::optional<double> limit);
};

/// The linear model about an operating point: xdot = A (x - x0) + B (u - u0) (+ f(x0, u0)),
/// in absolute coordinates, so controllers and reports are the same as for the other plants.
class LinearPlant final : public Plant {
 public:
  explicit LinearPlant(const linear::ArmLinearization& lin);
  Kind kind() const override { return Kind::kOde; }
  std::string_view name() const override { return "linear"; }
  Vector4d Derivative(const Vector4d& x, const Eigen::Vector2d& u) const override;

 private:
  Eigen::Matrix4d A_;
  Eigen::Matrix<double, 4, 2> B_;
  Vector4d x0_;
  Eigen::Vector2d u0_;
  Vector4d residual_;
};

/// The Euler-Lagrange model (2.12), gravity and damping included.
class NonlinearPlant final : public Plant {
 public:
  explicit NonlinearPlant(const model::ArmParameters& p) : p_(p) {}
  Kind kind() const override { return Kind::kOde; }
  std::string_view name() const override { return "nonlinear"; }
  Vector4d Derivative(const Vector4d& x, const Eigen::Vector2d& u) const override {
    return model::ForwardDynamics(p_, x, u);
  }

 private:
  model::ArmParameters p_;
};

}  // namespace armctl::sim
