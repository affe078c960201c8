#pragma once

// The strategy kinds in the scenario layer: each kind's keys, its reader and its writer, in
// src/strategies/<kind>/scenario.cpp. scenario.cpp's [[controller]] and [[observer]] readers
// read the keys every design has (name, type, sample_time, form, at), find the kind by its
// `type` among the alternatives of ControllerSpec::kind or ObserverSpec::kind, refuse the keys
// of other kinds, and call the kind's Read; scenario_toml.cpp calls its ToToml. A kind added
// to a variant without these functions does not compile (docs/adding-a-strategy.md).

#include <string>
#include <string_view>
#include <vector>

#include "armctl/scenario/scenario.hpp"
#include "scenario/table_reader.hpp"

namespace armctl::scenario::kinds {

using internal::TableReader;

/// Which table a spec is read from.
enum class Role { kController, kObserver };

/// The overload tag of a kind's functions: Read(reader, Tag<LqrSpec>{}, ...).
template <typename Kind>
struct Tag {};

/// What the generic reader needs to know of a kind in a role.
struct KindRules {
  std::string_view type;  ///< the scenario's `type` string
  /// The kind's own keys besides name, type, sample_time and form; "at" when it is designed at
  /// a configuration (the generic reader reads it). Another kind's key is refused for it.
  std::vector<std::string_view> keys;
  bool predictor_only = false;  ///< observers: a discrete design is a predictor
  /// Designed on any serial arm (a [robot] of n joints), not only on the 2-link [plant].
  bool any_arm = false;
  /// Designed on a [robot]'s chain only (the model-based tracking kinds).
  bool robot_only = false;
};

/// The context a kind's reader gets: its role, and whether it is a direct discrete design
/// (the table has sample_time).
struct ReadContext {
  Role role;
  bool discrete;
  int joints = 2;  ///< the arm's n: x = [q; qdot] has 2n states, u and y = q have n
  const model::SerialChain* robot = nullptr;  ///< the [robot]'s chain, or none
  const ActuatorSpec* actuators = nullptr;    ///< the [actuators] table, or none

  int states() const { return 2 * joints; }
  int inputs() const { return joints; }
  int outputs() const { return joints; }
};

/// A weight's check at load time: symmetric, and positive definite (`strictly`) or
/// semidefinite; the failure names `key` (lqr/scenario.cpp).
void RequireSymmetricDefinite(TableReader& reader, std::string_view key, const Eigen::MatrixXd& M,
                              bool strictly);

// ---- lqr (lqr/scenario.cpp) --------------------------------------------------------------------
KindRules Rules(Tag<LqrSpec>, Role role);
LqrSpec Read(TableReader& reader, Tag<LqrSpec>, const ReadContext& context);
std::string ToToml(const LqrSpec& spec);

// ---- place (place/scenario.cpp) ----------------------------------------------------------------
KindRules Rules(Tag<PlaceSpec>, Role role);
PlaceSpec Read(TableReader& reader, Tag<PlaceSpec>, const ReadContext& context);
std::string ToToml(const PlaceSpec& spec);

// ---- ts-pdc and the "ts" observer (ts_pdc/scenario.cpp) ----------------------------------------
KindRules Rules(Tag<TsPdcSpec>, Role role);
TsPdcSpec Read(TableReader& reader, Tag<TsPdcSpec>, const ReadContext& context);
std::string ToToml(const TsPdcSpec& spec);
KindRules Rules(Tag<TsObserverSpec>, Role role);
TsObserverSpec Read(TableReader& reader, Tag<TsObserverSpec>, const ReadContext& context);
std::string ToToml(const TsObserverSpec& spec);

// ---- pd-gravity (pd_gravity/scenario.cpp) ------------------------------------------------------
KindRules Rules(Tag<PdGravitySpec>, Role role);
PdGravitySpec Read(TableReader& reader, Tag<PdGravitySpec>, const ReadContext& context);
std::string ToToml(const PdGravitySpec& spec);

// ---- shared by the model-based tracking kinds (tracking/scenario.cpp) ------------------------

/// A per-joint key (TableReader::NumberOrList), required.
Eigen::VectorXd RequirePerJoint(TableReader& reader, std::string_view key, Eigen::Index n,
                                std::string_view type);
/// Refuses a tracking kind's table as a discrete design (they are continuous laws, run digitally
/// by a simulation's sample_time).
void RequireContinuousLaw(TableReader& reader, const ReadContext& context, std::string_view type);
/// A failed gain check (control::Check...Gains' "key: reason") as the reader's refusal of that key.
[[noreturn]] void FailGains(TableReader& reader, const std::string& why);
/// "key = [v1, v2]  # unit\n".
std::string PerJointToml(std::string_view key, const Eigen::VectorXd& v, std::string_view unit);

// ---- computed-torque (computed_torque/scenario.cpp) --------------------------------------------
KindRules Rules(Tag<ComputedTorqueSpec>, Role role);
ComputedTorqueSpec Read(TableReader& reader, Tag<ComputedTorqueSpec>, const ReadContext& context);
std::string ToToml(const ComputedTorqueSpec& spec);

// ---- sliding-mode (sliding_mode/scenario.cpp) --------------------------------------------------
KindRules Rules(Tag<SlidingModeSpec>, Role role);
SlidingModeSpec Read(TableReader& reader, Tag<SlidingModeSpec>, const ReadContext& context);
std::string ToToml(const SlidingModeSpec& spec);

// ---- adaptive (adaptive/scenario.cpp) ----------------------------------------------------------
KindRules Rules(Tag<AdaptiveSpec>, Role role);
AdaptiveSpec Read(TableReader& reader, Tag<AdaptiveSpec>, const ReadContext& context);
std::string ToToml(const AdaptiveSpec& spec);

// ---- passivity (passivity/scenario.cpp) --------------------------------------------------------
KindRules Rules(Tag<PassivitySpec>, Role role);
PassivitySpec Read(TableReader& reader, Tag<PassivitySpec>, const ReadContext& context);
std::string ToToml(const PassivitySpec& spec);

// ---- mpc (mpc/scenario.cpp) --------------------------------------------------------------------
KindRules Rules(Tag<MpcSpec>, Role role);
MpcSpec Read(TableReader& reader, Tag<MpcSpec>, const ReadContext& context);
std::string ToToml(const MpcSpec& spec);
/// The keys of either MPC kind, the messages naming `type`.
MpcSpec ReadMpcKeys(TableReader& reader, const ReadContext& context, std::string_view type);

// ---- nmpc (nmpc/scenario.cpp): the mpc's keys ------------------------------------------------
KindRules Rules(Tag<NmpcSpec>, Role role);
NmpcSpec Read(TableReader& reader, Tag<NmpcSpec>, const ReadContext& context);
std::string ToToml(const NmpcSpec& spec);

}  // namespace armctl::scenario::kinds
