#pragma once

// Every designed controller as dependency-free C99 for the arm's controller board (armctl
// export). A unit is what runs at each sample of a digital controller: a controller alone
// (state feedback on the measured state), or a controller with the observer a simulation pairs
// it with (feedback on the estimate). Each unit becomes NAME.h and NAME.c: only <math.h> and
// <stddef.h>, no allocation, no globals but const tables; double, or float with NAME_USE_FLOAT.
//
// What the C computes at sample k, from the reading y_k:
//   1. the estimate xhat_k (with an observer): the first sample starts from the initial
//      estimate; then the observer's update from xhat_{k-1}, u_{k-1}, y_{k-1} and y_k, in its
//      discrete form at the sample time (study::DigitalObserver: a direct discrete design as it
//      is, a continuous one by the zero-order hold its digital controller gives it);
//   2. u_k = u0 - K (x - x0) (linear kinds, on any arm: 2n states, n torques) or
//      u_k = G(q) - sum h_i(z(x)) F_i x (PDC, the 2-link arm's), x the
//      estimate or the reading, the memberships as fuzzy::TsModel::Weights computes them;
//   3. u_k clamped to the torque limit, when there is one, then to u_{k-1} +- rate_limit T (from
//      0 at the first sample), when there is a rate limit.
// This is what the sampled-data simulator does with the library's own blocks (sim/sampling.hpp:
// an ideal converter, the torque applied until the next sample), so the two agree to rounding.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "armctl/study/design.hpp"

namespace armctl::codegen {

/// What to export (the command line of armctl export).
struct ExportRequest {
  /// Unit names (as PlanExport names them, or a pair as "controller+observer"); empty: all.
  std::vector<std::string> only;
  /// s: the period of the units whose designs are continuous. nullopt: the first simulation
  /// that samples the unit, else kDefaultSampleTime.
  std::optional<double> sample_time;
  /// N m per joint (2 entries, or n on a [robot]): overrides the torque limit of the
  /// simulations that run a unit.
  std::optional<Eigen::VectorXd> torque_limit;
};

/// The period of a continuous design that no simulation samples: 1 kHz.
inline constexpr double kDefaultSampleTime = 1e-3;

/// One unit to export.
struct ExportUnit {
  std::string name;  ///< a C identifier: the files' stem and every symbol's prefix
  std::string controller;
  std::optional<std::string> observer;
  double sample_time = kDefaultSampleTime;  ///< s
  std::string sample_time_from;             ///< where the period comes from, for the header
  int joints = 2;                           ///< n: the torques per sample, half the states
  std::optional<Eigen::VectorXd> torque_limit;
  std::string torque_limit_from;
  /// N m/s per joint: the torque changes by at most rate_limit_i * sample_time per sample (from
  /// the simulations that run the unit, [actuators]'s unless they say otherwise).
  std::optional<Eigen::VectorXd> rate_limit;
  std::string rate_limit_from;
  /// The readings NAME_step takes: 2n (the state [q1..qn, dq1..dqn]) without an observer and
  /// for a fuzzy observer whose premises come from the plant (its measured velocities); n
  /// (y = C x = [q1..qn]) with any other observer.
  int readings = 4;
};

/// The C identifier of a scenario name: '.' and '-' become '_'; a leading digit gets "c_".
std::string CIdentifier(const std::string& name);

/// Every unit of the scenario, or those `request.only` names: each controller alone, in file
/// order, then each distinct (controller, observer) pair of the simulations, named
/// "controller_observer" (C identifiers).
/// @throws std::invalid_argument naming the option for an unknown name, two units with one C
///         name, a --sample-time or torque limit out of range, a discrete design asked at
///         another period, or a pair whose discrete designs disagree on the period.
std::vector<ExportUnit> PlanExport(const scenario::Scenario& scenario,
                                   const ExportRequest& request);

/// Where a unit came from, for its header comment.
struct Provenance {
  std::string tool;  ///< "armctl 0.1.0 (commit ...)"
  std::string scenario_source;
};

struct CFiles {
  std::string header;  ///< NAME.h
  std::string source;  ///< NAME.c
};

/// The C of a unit. The designs must have succeeded (a contract: callers check).
CFiles ExportC(const ExportUnit& unit, const scenario::Scenario& scenario,
               const study::ControllerDesign& controller, const study::ObserverDesign* observer,
               const Provenance& provenance);

/// The float variant's stated bound: for the same readings, every torque of the float build
/// is within kFloatTorqueAbs + kFloatTorqueRel |u| N m of the double build's (u the double's
/// torque), while the state stays where the design was made. Checked by the tests on every
/// unit of the shipped scenarios (it is a tested bound, not a worst case over all inputs).
inline constexpr double kFloatTorqueRel = 1e-4;
inline constexpr double kFloatTorqueAbs = 5e-3;

}  // namespace armctl::codegen
