#pragma once

// Identification in the loop (the scenario's [identification] table, scenario.hpp): what armctl
// identify would find on a test of the true arm, and what it is worth to the controllers.
//
//   1. An excitation trajectory is designed on [plant] (ident::DesignExcitation).
//   2. The true arm's plant (MuJoCo, or the Euler-Lagrange model) follows it under a digital
//      computed-torque controller built on [plant]:
//        u_k = tau_ff(t_k) + M_plant(q_ref) (wn^2 (q_ref - q_k) + 2 wn (qd_ref - qd_k)),
//      q_k and qd_k read by the sensor model (quantised, noisy; velocities measured or
//      differenced), u_k held over the period. Each sample's row is what a test records: the
//      encoder angles and the torque the drive applies over the period that starts there.
//   3. The rows are identified (ident::Identify), the estimate compared with the true arm's
//      base parameters, each error in units of its standard deviation.
//   4. Every [[simulation]] runs on the true arm twice: with the designs made on [plant] and
//      with the designs made on the identified arm (and a third time with designs on the true
//      arm itself, the best the identification can give).
//
// On a [robot] (RunRobotIdentificationStudy) the steps are 1 to 3 on the arm of the robot's file:
// the excitation designed for its numerical base parameters, the test on its MuJoCo model or its
// nonlinear chain under the same computed-torque law (the chain's M and inverse dynamics), the
// angles quantised, and the chain's base parameters identified against the file's. Step 4 needs
// an arm realising the identified base set, which a base set alone does not give.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/ident/excitation.hpp"
#include "armctl/ident/identification.hpp"
#include "armctl/ident/motion_data.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/simulate.hpp"

namespace armctl::study {

/// One [[simulation]] on the true arm with designs made on three arms.
struct IdentifiedRunComparison {
  std::string simulation;
  SimulationRun nominal;     ///< designs on [plant]
  SimulationRun identified;  ///< designs on the identified arm
  SimulationRun truth;       ///< designs on the true arm
};

struct IdentificationStudy {
  const scenario::IdentificationSpec* spec = nullptr;
  model::ArmParameters true_arm;
  ident::Excitation excitation;
  ident::MotionData data;  ///< the recorded test: encoder angles and applied torques
  /// Tracking: the largest |q_ref - q| over the test (rad, per joint).
  Eigen::Vector2d tracking_error = Eigen::Vector2d::Zero();
  ident::Identification identification;
  model::BaseParameters truth = model::BaseParameters::Zero();  ///< the true arm's
  /// (estimate - truth) / std per parameter (infinite where std is 0).
  model::BaseParameters error_in_std = model::BaseParameters::Zero();
  /// Why the closed-loop comparison was not run (the data determine no physical arm), or
  /// nullopt.
  std::optional<std::string> skipped;
  std::vector<IdentifiedRunComparison> runs;
  /// The scenarios the runs were designed on (their specs point into these): [plant], the
  /// identified arm, the true arm.
  std::shared_ptr<const scenario::Scenario> on_nominal, on_identified, on_truth;
};

/// Records the test of step 2 on `arm` (the true arm), the controller built on `plant`: the
/// motion data identify would read. @throws std::runtime_error when the plant fails.
ident::MotionData RecordTest(const scenario::IdentificationSpec& spec,
                             const model::ArmParameters& plant, const model::ArmParameters& arm,
                             const ident::Excitation& excitation, Eigen::Vector2d* tracking_error);

/// Steps 1 to 4 for the scenario's [identification] table (precondition: it has one), the
/// simulations on `threads` threads (0: all cores).
/// @throws std::runtime_error when the true arm's plant fails during the test;
///         std::invalid_argument when no excitation fits the limits.
IdentificationStudy RunIdentificationStudy(const scenario::Scenario& scenario,
                                           unsigned threads = 0);

/// Steps 1 to 3 on a [robot] (see the header).
struct RobotIdentificationStudy {
  const scenario::IdentificationSpec* spec = nullptr;
  ident::ChainBaseParameters base;  ///< the chain's base parameters (names, combinations)
  ident::Excitation excitation;
  ident::MotionData data;  ///< the recorded test: encoder angles and applied torques
  /// Tracking: the largest |q_ref - q| over the test, q as the encoders read it (rad, per
  /// joint).
  Eigen::VectorXd tracking_error;
  ident::Identification identification;
  Eigen::VectorXd truth;  ///< the file's base parameters
  /// (estimate - truth) / std per parameter (infinite where std is 0).
  Eigen::VectorXd error_in_std;
  long saturated = 0;  ///< samples of the test at which a motor was at its effort
};

/// Steps 1 to 3 for a [robot] scenario's [identification] table (precondition: it has both).
/// @throws std::runtime_error when the plant fails during the test; std::invalid_argument when
///         no excitation fits the limits.
RobotIdentificationStudy RunRobotIdentificationStudy(const scenario::Scenario& scenario);

/// The scenario with [plant] replaced by `arm` and every simulation run on `true_arm`.
scenario::Scenario DesignedOn(const scenario::Scenario& scenario, const model::ArmParameters& arm,
                              const model::ArmParameters& true_arm);

}  // namespace armctl::study
