#pragma once

// An exported unit (NAME.h, NAME.c) compiled by a real C compiler into a shared object and
// loaded into the test, and the sim::Controller that runs it in the library's sampled loop.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "armctl/codegen/c_export.hpp"
#include "armctl/platform/shared_library.hpp"
#include "armctl/sim/controller.hpp"

namespace armctl::testing {

/// The flags every build of exported C must pass.
inline const std::vector<std::string> kStrictC99 = {"-std=c99", "-Wall", "-Wextra", "-Werror",
                                                    "-pedantic"};

/// Writes `files` as dir/NAME.h and dir/NAME.c.
void WriteUnit(const std::filesystem::path& dir, const std::string& name,
               const codegen::CFiles& files);

/// Runs `compiler` with `args` in `dir`; throws std::runtime_error with its stderr on failure.
void RunCompiler(const std::string& compiler, const std::vector<std::string>& args,
                 const std::filesystem::path& dir);

/// dir/NAME.c compiled by `compiler` (kStrictC99, -O2) with a small wrapper into a shared
/// object, loaded. `use_float`: with NAME_USE_FLOAT (the wrapper converts to and from double).
class CompiledUnit {
 public:
  CompiledUnit(const std::filesystem::path& dir, const std::string& name,
               const std::string& compiler, bool use_float);

  int readings() const { return readings_; }  ///< NAME_NY
  int states() const { return states_; }      ///< NAME_NX
  int torques() const { return torques_; }    ///< NAME_NU
  /// NAME_init.
  void Init();
  /// NAME_init_estimate, from states() entries.
  void InitEstimate(const Eigen::VectorXd& xhat0);
  /// NAME_step on the first readings() entries of `reading`: torques() torques.
  Eigen::VectorXd Step(const Eigen::VectorXd& reading);
  /// NAME_set_desired (a tracking law's unit; nothing for another), torques() entries each.
  void SetDesired(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd);
  /// The law's own state w (NAME_NW entries), or none.
  Eigen::VectorXd LawState() const;

 private:
  std::unique_ptr<platform::SharedLibrary> library_;
  std::vector<double> state_;  // the NAME_state, as opaque aligned storage
  int readings_ = 4, states_ = 4, torques_ = 2;
  void (*init_)(void*) = nullptr;
  void (*init_estimate_)(void*, const double*) = nullptr;
  void (*step_)(void*, const double*, double*) = nullptr;
  void (*set_desired_)(void*, const double*, const double*, const double*) = nullptr;
  int (*law_state_)(const void*, double*) = nullptr;
};

/// The unit as the sampled loop's controller, in place of the library's controller and
/// observer (the loop then has no observer: the reading goes to Control). It records every
/// reading and torque.
class CompiledController final : public sim::Controller {
 public:
  explicit CompiledController(CompiledUnit* unit) : unit_(unit) {}
  Eigen::Vector2d Control(const Eigen::Vector4d& reading) const override;

  const std::vector<Eigen::Vector4d>& readings() const { return readings_; }
  const std::vector<Eigen::Vector2d>& torques() const { return torques_; }

 private:
  CompiledUnit* unit_;
  mutable std::vector<Eigen::Vector4d> readings_;
  mutable std::vector<Eigen::Vector2d> torques_;
};

}  // namespace armctl::testing
