#pragma once

// Plants of the closed-loop simulations. A plant takes joint torques u = [tau1, tau2] (N m),
// has the true state x = [q1, q2, q1dot, q2dot] and measures y = [q1, q2].
//
// Two interfaces, for the two ways the simulator drives a plant: an ODE plant gives
// xdot = f(x, u) and the simulator integrates it (with the controller and observer, in
// continuous time); a stepped plant advances itself by a fixed physics step with the input held
// (a multibody engine such as MuJoCo).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"

namespace armctl::sim {

using model::Vector4d;

/// A plant given by its state derivative.
class OdePlant {
 public:
  virtual ~OdePlant() = default;
  /// Short name for reports: "linear", "nonlinear".
  virtual std::string_view name() const = 0;
  /// The state derivative. Must be cheap and allocation-free.
  virtual Vector4d Derivative(const Vector4d& x, const Eigen::Vector2d& u) const = 0;
};

/// A plant that advances itself by a fixed physics step with the input held.
class SteppedPlant {
 public:
  virtual ~SteppedPlant() = default;
  /// Short name for reports: "mujoco".
  virtual std::string_view name() const = 0;
  /// The fixed physics step, s.
  virtual double step_size() const = 0;
  /// Sets the state (also the start of a run).
  virtual void Reset(const Vector4d& x0) = 0;
  /// Advances one step with u held; false (with *error) when the engine fails.
  virtual bool Step(const Eigen::Vector2d& u, Vector4d* x, std::string* error) = 0;
  /// The velocity limit per joint for the steps that follow (nullopt: none). A joint at +-limit
  /// whose free acceleration pushes outward is held there (zero acceleration), as the ODE plants'
  /// saturated integrator holds it; a velocity crossing the limit within a step ends the step
  /// at the limit.
  virtual void SetVelocityLimit(std::optional<Eigen::Vector2d> limit) = 0;
};

/// The plant of a closed loop: one of the two kinds (a stepped plant has state, so it is
/// mutable).
using PlantRef = std::variant<const OdePlant*, SteppedPlant*>;

/// The linear model about an operating point: xdot = A (x - x0) + B (u - u0) (+ f(x0, u0)),
/// in absolute coordinates, so controllers and reports are the same as for the other plants.
class LinearPlant final : public OdePlant {
 public:
  explicit LinearPlant(const linear::ArmLinearization& lin);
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
class NonlinearPlant final : public OdePlant {
 public:
  explicit NonlinearPlant(const model::ArmParameters& p) : p_(p) {}
  std::string_view name() const override { return "nonlinear"; }
  Vector4d Derivative(const Vector4d& x, const Eigen::Vector2d& u) const override {
    return model::ForwardDynamics(p_, x, u);
  }

 private:
  model::ArmParameters p_;
};

}  // namespace armctl::sim
