#pragma once

// The arm as an independent multibody model in MuJoCo (in place of the thesis's Simscape
// copy, chapter 5). Only src/mujoco/ includes MuJoCo's headers.

#include <memory>
#include <optional>
#include <string>

#include "armctl/model/arm_parameters.hpp"
#include "armctl/sim/plant.hpp"

namespace armctl::mujoco {

/// MJCF of the arm: two hinge joints in the x-z plane (axis -y, so q > 0 tilts a link towards
/// -x as in the thesis), each link's mass, centre of mass and inertia about its centre of
/// mass, joint damping, gravity along -z, two unlimited torque motors, MuJoCo's RK4 with the
/// given time step, contacts off, and capsules of the link lengths for looking at it.
std::string ArmMjcf(const model::ArmParameters& p, double timestep);

/// A compiled MuJoCo model of the arm, loaded from memory (MuJoCo's virtual file system, no
/// temporary file). Shared by every run that uses it: no reload per run.
class MujocoModel {
 public:
  /// @throws std::runtime_error with MuJoCo's message when the model does not compile.
  MujocoModel(const model::ArmParameters& p, double timestep);
  ~MujocoModel();
  MujocoModel(const MujocoModel&) = delete;
  MujocoModel& operator=(const MujocoModel&) = delete;
  double timestep() const { return timestep_; }
  const void* raw() const { return model_; }  ///< the mjModel*

 private:
  void* model_ = nullptr;
  double timestep_;
};

/// The stepped plant: control held over each physics step; engine errors and warnings (bad
/// qacc, an unstable simulation) end the run with a failed status and MuJoCo's message. Its
/// error handler never lets MuJoCo exit the process. The velocity limit holds a saturated
/// joint by a generalised force (qfrc_applied) that zeroes its acceleration at the start of
/// each step, and clamps a velocity that crosses the limit within the step.
class MujocoPlant final : public sim::SteppedPlant {
 public:
  explicit MujocoPlant(std::shared_ptr<const MujocoModel> model);
  ~MujocoPlant() override;
  std::string_view name() const override { return "mujoco"; }
  double step_size() const override { return model_->timestep(); }
  void Reset(const sim::Vector4d& x0) override;
  bool Step(const Eigen::Vector2d& u, sim::Vector4d* x, std::string* error) override;
  void SetVelocityLimit(std::optional<Eigen::Vector2d> limit) override { velocity_limit_ = limit; }

 private:
  std::shared_ptr<const MujocoModel> model_;
  void* data_ = nullptr;  // mjData*
  std::optional<Eigen::Vector2d> velocity_limit_;
};

/// "2.2.2" etc.
std::string MujocoVersion();

}  // namespace armctl::mujoco
