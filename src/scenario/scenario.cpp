#include "armctl/scenario/scenario.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <type_traits>
#include <utility>
#include <variant>

#include "armctl/demand.hpp"
#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/io/csv.hpp"
#include "armctl/linalg/decompositions.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/base_parameters.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "scenario/reference_file.hpp"
#include "scenario/robot_file.hpp"
#include "strategies/scenario.hpp"
#include "table_reader.hpp"

namespace armctl::scenario {

namespace {

using internal::ReadWord;
using internal::TableReader;

constexpr std::string_view kThesisSourceName = "scenarios/thesis.toml (embedded)";

// An encoder's angle step: 0 is no quantisation; below 1e-12 rad the angle divided by it
// approaches the doubles' integer range (2^53), above pi it is no longer an angle sensor.
constexpr double kMinAngleResolution = 1e-12;
constexpr double kMaxAngleResolution = std::numbers::pi;

// A seed in a scenario file: a TOML integer (int64), so that the scenario written back loads.
constexpr std::int64_t kMaxScenarioSeed = std::numeric_limits<std::int64_t>::max();

// Each value in its own range can still make an arm nobody can compute with: masses of 1e300
// overflow M, masses and inertias of 1e-300 make it singular. The mass matrix must be finite
// and well conditioned over every configuration (it depends on q only through cos q2, and its
// extremes are at cos q2 = +-1) and gravity finite.
void RequireAdmissibleArm(const TableReader& reader, const model::ArmParameters& p) {
  constexpr double kMaxCondition = 1e12;
  for (const double q2 : {0.0, 3.141592653589793}) {
    const Eigen::Vector2d q(0.0, q2);
    const Eigen::Matrix2d M = model::MassMatrix(p, q);
    const Eigen::Vector2d G = model::GravityVector(p, Eigen::Vector2d(1.0, 1.0));
    const Eigen::Vector2d lambda =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(M, Eigen::EigenvaluesOnly).eigenvalues();
    const bool finite = M.allFinite() && G.allFinite() && lambda.allFinite();
    const bool invertible = model::MassMatrixInverse(p, q).allFinite();
    if (!finite || !invertible || !(lambda(0) > 0.0) || !(lambda(1) <= kMaxCondition * lambda(0))) {
      reader.Fail("",
                  fmt::format("these masses, lengths and inertias give a mass matrix that is "
                              "{} (eigenvalues {:.3g} and {:.3g} kg m^2 at q2 = {}): "
                              "check the units",
                              !finite       ? "not finite"
                              : !invertible ? "singular in double precision (its inverse overflows)"
                                            : "singular or too ill conditioned (cond > 1e12)",
                              lambda(0), lambda(1), q2));
    }
  }
}

// Names become file names and figure names: identifiers only, never paths:
// [A-Za-z0-9][A-Za-z0-9_.-]{0,63}.
bool IsIdentifier(std::string_view name) {
  const auto alnum = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
  };
  if (name.empty() || name.size() > 64 || !alnum(name[0])) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return alnum(c) || c == '_' || c == '.' || c == '-'; });
}

void RequireIdentifier(const TableReader& reader, std::string_view key, const std::string& name) {
  if (!IsIdentifier(name)) {
    std::string shown;
    for (char c : name.substr(0, 40))
      shown += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    reader.Fail(key, fmt::format("\"{}\" is not a name: use 1 to 64 letters, digits, '_', '.' or "
                                 "'-', starting with a letter or digit",
                                 shown));
  }
}

// The [plant] table: every ArmParameters field, each optional, each range-checked.
// A payload beyond this is not a payload of this arm (link 2 weighs 3.88 kg).
constexpr double kMaxPayload = 1e4;

// The arm given by its base parameters (model/base_parameters.hpp: J1, J12, J2, mg1, mg2 with
// d1, d2), realised as a full arm with those dynamics; the keys they fix may not be given too.
void ReadBaseParameters(TableReader& reader, const std::vector<std::string_view>& given,
                        model::ArmParameters* p) {
  const auto& infos = model::BaseParameterInfos();
  model::BaseParameters pi = model::BaseOf(*p);
  std::vector<std::string_view> present, missing;
  for (int i = 0; i < 5; ++i) {  // J1 .. mg2; d1, d2 are [plant]'s own keys
    const std::string_view name = infos[static_cast<size_t>(i)].name;
    if (auto value = reader.Number(name)) {
      pi(i) = *value;
      present.push_back(name);
    } else {
      missing.push_back(name);
    }
  }
  if (present.empty()) return;
  if (!missing.empty()) {
    reader.Fail(present.front(), fmt::format("base parameters come as a set: give {} too",
                                             fmt::join(missing, ", ")));
  }
  for (const std::string_view fixed : {"m1", "m2", "l1", "lc1", "lc2", "I1", "I2"}) {
    if (std::find(given.begin(), given.end(), fixed) != given.end()) {
      reader.Fail(fixed,
                  "cannot be given with the base parameters J1, J12, J2, mg1, mg2, which "
                  "fix the arm's dynamics (give l2, g, d1, d2 only)");
    }
  }
  pi(5) = p->d1;
  pi(6) = p->d2;
  std::string why, key;
  const auto realized = model::Realize(pi, *p, &why, &key);
  if (!realized) reader.Fail(key, why);
  *p = *realized;
}

// An arm: [plant] (from Table 2.2's values), or a simulation's own arm (from [plant]'s).
model::ArmParameters ReadPlant(const toml::table& table, const std::string& prefix,
                               const std::string& file, const model::ArmParameters& base) {
  TableReader reader(table, prefix, file);
  model::ArmParameters p = base;
  std::vector<std::string_view> given;
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    if (auto value = reader.Number(field.name)) {
      if (auto reason = model::CheckParameterValue(field, *value)) reader.Fail(field.name, *reason);
      p.*field.member = *value;
      given.push_back(field.name);
    }
  }
  ReadBaseParameters(reader, given, &p);
  // A point mass at the tip of link 2, folded into link 2's parameters (model::WithPayload).
  if (auto payload = reader.Number("payload")) {
    if (!(*payload >= 0.0 && *payload <= kMaxPayload)) {
      reader.Fail("payload",
                  fmt::format("must be in [0, {:g}] kg (got {})", kMaxPayload, *payload));
    }
    p = model::WithPayload(p, *payload);
  }
  reader.RejectUnknownKeys();
  RequireAdmissibleArm(reader, p);
  return p;
}

// A direct discrete design's period: sample_time in (0, 1] s.
std::optional<double> ReadDesignSampleTime(TableReader& reader) {
  const auto T = reader.Number("sample_time");
  if (T && !(*T > 0.0 && *T <= 1.0)) {
    reader.Fail("sample_time", fmt::format("must be in (0, 1] s (got {})", *T));
  }
  return T;
}

// A discrete observer's form: "predictor" or "current"; only with sample_time, and a
// predictor for the kinds that are one ("ts").
linear::DiscreteObserverForm ReadObserverForm(TableReader& reader, bool discrete,
                                              bool predictor_only) {
  const auto fallback = predictor_only ? linear::DiscreteObserverForm::kPredictor
                                       : linear::DiscreteObserverForm::kCurrent;
  if (reader.Get("form") == nullptr) return fallback;
  if (!discrete) reader.Fail("form", "only for a discrete design (sample_time)");
  const auto form = ReadWord<linear::DiscreteObserverForm>(
      reader, "form",
      {{"predictor", linear::DiscreteObserverForm::kPredictor},
       {"current", linear::DiscreteObserverForm::kCurrent}},
      fallback);
  if (predictor_only && form != linear::DiscreteObserverForm::kPredictor) {
    reader.Fail("form", "a discrete \"ts\" observer is a predictor");
  }
  return form;
}

// The kinds a spec variant holds, found by their `type` (strategies/scenario.hpp).
template <typename Variant, size_t... I>
std::vector<kinds::KindRules> RulesOf(kinds::Role role, std::index_sequence<I...>) {
  return {kinds::Rules(kinds::Tag<std::variant_alternative_t<I, Variant>>{}, role)...};
}

template <typename Variant>
std::vector<kinds::KindRules> RulesOf(kinds::Role role) {
  return RulesOf<Variant>(role, std::make_index_sequence<std::variant_size_v<Variant>>{});
}

// The kind named `type`, read by its own reader: the alternative I of Variant or a later one.
template <typename Variant, size_t I = 0>
Variant ReadKind(TableReader& reader, std::string_view type, const kinds::ReadContext& context) {
  if constexpr (I < std::variant_size_v<Variant>) {
    using Kind = std::variant_alternative_t<I, Variant>;
    if (kinds::Rules(kinds::Tag<Kind>{}, context.role).type == type) {
      return kinds::Read(reader, kinds::Tag<Kind>{}, context);
    }
    return ReadKind<Variant, I + 1>(reader, type, context);
  } else {
    ARMCTL_DEMAND(false, fmt::format("ReadKind: no kind \"{}\"", type));
  }
}

// "\"lqr\", \"place\" or \"ts\"".
std::string TypeList(const std::vector<kinds::KindRules>& rules) {
  std::string out;
  for (size_t i = 0; i < rules.size(); ++i) {
    out += fmt::format("{}\"{}\"",
                       i == 0                  ? ""
                       : i + 1 == rules.size() ? " or "
                                               : ", ",
                       rules[i].type);
  }
  return out;
}

bool HasKey(const kinds::KindRules& rules, std::string_view key) {
  return std::find(rules.keys.begin(), rules.keys.end(), key) != rules.keys.end();
}

// Refuses the keys of the other kinds: "not used by type \"place\"" for another kind's key of
// this role, "not used by observers" for a key only the other role's kinds have.
void ForbidOtherKindsKeys(TableReader& reader, const kinds::KindRules& own,
                          const std::vector<kinds::KindRules>& same_role,
                          const std::vector<kinds::KindRules>& other_role, kinds::Role role) {
  std::set<std::string_view> done(own.keys.begin(), own.keys.end());
  for (const auto& kind : same_role) {
    for (const std::string_view key : kind.keys) {
      if (done.insert(key).second) reader.Forbid(key, fmt::format("type \"{}\"", own.type));
    }
  }
  for (const auto& kind : other_role) {
    for (const std::string_view key : kind.keys) {
      if (done.insert(key).second) {
        reader.Forbid(key, role == kinds::Role::kController ? "controllers" : "observers");
      }
    }
  }
}

// One [[controller]] or [[observer]] table: the keys every design has (name, type,
// sample_time, form for observers, at where the kind is designed at a configuration), then the
// kind's own keys, read by the kind (src/strategies/<kind>/scenario.cpp).
// A [robot]'s design configuration: where its mass matrix can be factorised (the arm was
// checked at five configurations when read; `at` may still be a singular one).
// The first joint (1-based) of q outside its travel, with the reason; nullopt when none is.
std::optional<std::string> OutsideTravel(const RobotSpec& robot, const Eigen::VectorXd& q) {
  for (int i = 0; i < robot.dof(); ++i) {
    const model::JointLimits& l = robot.chain.joints[static_cast<size_t>(i)].limits;
    if ((l.lower && q(i) < *l.lower) || (l.upper && q(i) > *l.upper)) {
      return fmt::format("joint {} ({}) at {} is outside its travel [{}, {}]", i + 1,
                         model::PrintableText(robot.chain.joints[static_cast<size_t>(i)].name, 64),
                         q(i), l.lower.value_or(-INFINITY), l.upper.value_or(INFINITY));
    }
  }
  return std::nullopt;
}

// rad (m): the farthest a design's configuration `at` may lie, as a reference's angles.
constexpr double kMaxDesignAngle = 1e3;

void RequireRegularConfiguration(TableReader& reader, const RobotSpec& robot,
                                 const Eigen::VectorXd& at) {
  if (const auto why = OutsideTravel(robot, at)) reader.Fail("at", *why);
  model::ChainDynamics dynamics(robot.chain);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(robot.dof());
  Eigen::VectorXd g, qdd;
  try {
    dynamics.InverseDynamics(at, zero, zero, g);
    dynamics.ForwardDynamics(at, zero, g, qdd);
  } catch (const std::domain_error& e) {
    reader.Fail("at", fmt::format("the arm cannot be linearised there: {}", e.what()));
  }
  if (!g.allFinite()) reader.Fail("at", "the holding torque G(at) is not finite");
}

template <typename Spec>
Spec ReadDesignSpec(TableReader& reader, const Scenario& scenario) {
  const int joints = scenario.joints();
  const bool robot = scenario.robot.has_value();
  constexpr bool controller = std::is_same_v<Spec, ControllerSpec>;
  constexpr kinds::Role role = controller ? kinds::Role::kController : kinds::Role::kObserver;
  using Kind = decltype(Spec::kind);
  using OtherKind = decltype(std::conditional_t<controller, ObserverSpec, ControllerSpec>::kind);
  const std::vector<kinds::KindRules> rules = RulesOf<Kind>(role);
  Spec spec;
  const auto name = reader.String("name");
  if (!name || name->empty()) reader.Fail("name", "a non-empty name is required");
  RequireIdentifier(reader, "name", *name);
  spec.name = *name;
  const auto type = reader.String("type");
  if (!type) reader.Fail("type", fmt::format("required: {}", TypeList(rules)));
  const auto own = std::find_if(rules.begin(), rules.end(),
                                [&](const kinds::KindRules& r) { return r.type == *type; });
  if (own == rules.end()) {
    reader.Fail("type", fmt::format("unknown type \"{}\" (expected {})", *type, TypeList(rules)));
  }
  if (robot && !controller && reader.Get("sample_time") != nullptr) {
    reader.Fail("sample_time",
                "an observer on a [robot] is a continuous design for now (in a digital loop "
                "it runs on the held readings)");
  }
  if (robot && !own->any_arm) {
    reader.Fail("type", fmt::format("\"{}\" is designed on the 2-link [plant] only (its model "
                                    "is the 2-link arm's); on a [robot] use lqr, place, mpc, nmpc, "
                                    "computed-torque, sliding-mode, passivity or adaptive",
                                    *type));
  }
  if (!robot && own->robot_only) {
    reader.Fail("type", fmt::format("\"{}\" is designed on a [robot]'s chain: write the 2-link "
                                    "arm as [robot] urdf = \"arms/thesis_arm.urdf\"",
                                    *type));
  }
  spec.sample_time = ReadDesignSampleTime(reader);
  const kinds::ReadContext context{role, spec.sample_time.has_value(), joints,
                                   robot ? &scenario.robot->chain : nullptr,
                                   scenario.actuators ? &*scenario.actuators : nullptr};
  if constexpr (controller) {
    reader.Forbid("form", "controllers");
  } else {
    spec.form = ReadObserverForm(reader, context.discrete, own->predictor_only);
  }
  ForbidOtherKindsKeys(
      reader, *own, rules,
      RulesOf<OtherKind>(controller ? kinds::Role::kObserver : kinds::Role::kController), role);
  spec.at = Eigen::VectorXd::Zero(joints);
  if (HasKey(*own, "at")) {
    if (auto at = reader.NumberList("at", static_cast<size_t>(joints))) {
      spec.at = Eigen::Map<const Eigen::VectorXd>(at->data(), joints);
      // A configuration beyond any joint's reach: its errors (and their squares) would not stay
      // finite in a run's metrics.
      for (Eigen::Index i = 0; i < joints; ++i) {
        if (!(std::abs(spec.at(i)) <= kMaxDesignAngle)) {
          reader.Fail("at", fmt::format("entry {} must be within +-{:g} rad (got {})", i + 1,
                                        kMaxDesignAngle, spec.at(i)));
        }
      }
    }
    if (robot) RequireRegularConfiguration(reader, *scenario.robot, spec.at);
  }
  spec.kind = ReadKind<Kind>(reader, *type, context);
  reader.RejectUnknownKeys();
  return spec;
}

// An array of tables ([[controller]], [[observer]]); names must be unique within it.
template <typename Spec>
std::vector<Spec> ReadSpecs(TableReader& root, std::string_view key, const Scenario& scenario) {
  std::vector<Spec> specs;
  const toml::node* node = root.Get(key);
  if (node == nullptr) return specs;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_homogeneous<toml::table>()) {
    root.Fail(key, fmt::format("expected [[{}]] tables", key));
  }
  std::set<std::string> names;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::table& table = *array->get(i)->as_table();
    TableReader reader(table, fmt::format("{}[{}]", key, i + 1), root.file());
    Spec spec = ReadDesignSpec<Spec>(reader, scenario);
    spec.line = static_cast<int>(table.source().begin.line);
    if (!names.insert(spec.name).second) {
      reader.Fail("name", fmt::format("duplicate {} name \"{}\"", key, spec.name));
    }
    specs.push_back(std::move(spec));
  }
  return specs;
}

PlantKind ReadPlantKind(TableReader& reader, bool mujoco_allowed) {
  std::vector<std::pair<std::string_view, PlantKind>> words = {
      {"linear", PlantKind::kLinear}, {"nonlinear", PlantKind::kNonlinear}};
  if (mujoco_allowed) words.emplace_back("mujoco", PlantKind::kMujoco);
  return ReadWord<PlantKind>(reader, "plant", words, PlantKind::kNonlinear);
}

// A sub-table that must be a table; refuses e.g. `plant = 3` or `[[plant]]`.
const toml::table& RequireTable(TableReader& reader, std::string_view key, const toml::node& node) {
  const toml::table* t = node.as_table();
  if (t == nullptr) {
    reader.Fail(key, fmt::format("expected a table, got {}", internal::TypeName(node)));
  }
  return *t;
}

void ReadSensor(TableReader& reader, sim::SensorModel* out, int states = 4);

// A sensor's noise beyond this (rad, rad/s) reads nothing of the arm.
constexpr double kMaxSensorNoise = 100.0;

// A simulation's digital controller: sample_time, delay and the [simulation.sensor] table
// (none of them without sample_time).
std::optional<sim::Sampling> ReadSampling(TableReader& reader) {
  const auto sample_time = reader.Number("sample_time");
  if (!sample_time) {
    for (const char* key : {"delay", "sensor"}) {
      if (reader.Get(key) != nullptr) reader.Fail(key, "only used with sample_time");
    }
    return std::nullopt;
  }
  sim::Sampling sampling;
  sampling.sample_time = *sample_time;
  const toml::node* delay = reader.Get("delay");
  if (delay != nullptr && delay->is_string()) {
    if (*reader.String("delay") != "solve") {
      reader.Fail("delay", "a number of seconds, or \"solve\" (each sample's measured solve time)");
    }
    sampling.delay_is_solve_time = true;
  } else if (auto v = reader.Number("delay")) {
    sampling.delay = *v;
  }
  ReadSensor(reader, &sampling.sensor);
  return sampling;
}

// The [*.sensor] table of a digital controller: the keys given replace those of *m; noise_std
// has one entry per state (4 on the 2-link arm, 2n on a robot).
void ReadSensor(TableReader& reader, sim::SensorModel* out, int states) {
  if (const toml::node* node = reader.Get("sensor")) {
    TableReader sensor(RequireTable(reader, "sensor", *node), reader.Dotted("sensor"),
                       reader.file());
    sim::SensorModel& m = *out;
    if (auto v = sensor.Number("q_resolution")) {
      if (!(*v == 0.0 || (*v >= kMinAngleResolution && *v <= kMaxAngleResolution))) {
        sensor.Fail("q_resolution",
                    fmt::format("must be 0 (no quantisation) or in [{:g}, {:g}] rad (got {:g})",
                                kMinAngleResolution, kMaxAngleResolution, *v));
      }
      m.q_resolution = *v;
    }
    if (auto v = sensor.NumberList("noise_std", static_cast<size_t>(states))) {
      for (size_t i = 0; i < v->size(); ++i) {
        if (!((*v)[i] >= 0.0 && (*v)[i] <= kMaxSensorNoise)) {
          sensor.Fail("noise_std", fmt::format("entry {} must be in [0, {:g}] (got {:g})", i + 1,
                                               kMaxSensorNoise, (*v)[i]));
        }
      }
      m.noise_std = Eigen::Map<const Eigen::VectorXd>(v->data(), states);
    }
    if (auto v = sensor.Integer("seed", 0, kMaxScenarioSeed)) {
      m.seed = static_cast<std::uint64_t>(*v);
    }
    m.velocity = ReadWord<sim::VelocitySource>(sensor, "velocity",
                                               {{"measured", sim::VelocitySource::kMeasured},
                                                {"difference", sim::VelocitySource::kDifference}},
                                               m.velocity);
    if (m.velocity == sim::VelocitySource::kDifference && m.noise_std.size() == states &&
        m.noise_std.tail(states / 2).norm() > 0.0) {
      sensor.Fail(sensor.Get("noise_std") != nullptr ? "noise_std" : "velocity",
                  fmt::format("velocities differenced from the angles have no noise of their "
                              "own: the last {} entries of noise_std must be 0",
                              states == 4 ? std::string("two") : std::to_string(states / 2)));
    }
    sensor.RejectUnknownKeys();
  }
}

// A direct discrete design runs at its own period only.
void RequireDesignPeriods(const TableReader& reader, const Scenario& scenario,
                          const SimulationSpec& spec) {
  const std::optional<sim::Sampling>& sampling = spec.options.sampling;
  const auto check = [&](const char* what, const std::string& name, std::optional<double> T) {
    if (!T || (sampling && std::abs(sampling->sample_time - *T) <= 1e-12 * *T)) return;
    reader.Fail("sample_time",
                fmt::format("{} \"{}\" is a discrete design at {} s: the simulation must sample at "
                            "that period ({})",
                            what, name, *T,
                            sampling ? fmt::format("got {}", sampling->sample_time)
                                     : std::string("it has no sample_time")));
  };
  if (spec.controller) {
    check("controller", *spec.controller, scenario.FindController(*spec.controller)->sample_time);
  }
  if (spec.observer) {
    check("observer", *spec.observer, scenario.FindObserver(*spec.observer)->sample_time);
  }
}

// An MPC plans within [actuators]'s torque limits (on a [robot], the file's efforts): a run of it
// under other limits would clip the plan it made for those.
void RequirePlannedLimits(const TableReader& reader, const Scenario& scenario,
                          const SimulationSpec& spec) {
  if (!spec.controller) return;
  const ControllerSpec& c = *scenario.FindController(*spec.controller);
  const MpcSpec* mpc = PlanningSpec(c);
  if (mpc == nullptr) return;
  const std::optional<Eigen::VectorXd> run = TorqueLimitOf(spec);
  if (SameLimit(run, mpc->torque_limit)) return;
  const char* source = PlannedLimitSource(scenario);
  reader.Fail("torque_limit",
              fmt::format("controller \"{}\" ({}) plans within {} ({}): its runs must have that "
                          "limit (got {}); change {} instead",
                          c.name, c.type(), source, TorqueLimitText(mpc->torque_limit),
                          TorqueLimitText(run), source));
}

// A per-joint limit: a number (both joints) or [joint 1, joint 2]; where `none_allowed` (a
// [[simulation]] or [sweep]), "none" too: no limit, whatever [actuators] gives.
struct JointLimit {
  bool given = false;
  std::optional<Eigen::Vector2d> value;
};

JointLimit ReadJointLimit(TableReader& reader, std::string_view key, bool none_allowed) {
  const toml::node* node = reader.Get(key);
  if (node == nullptr) return {};
  if (node->is_string()) {
    if (!none_allowed || node->as_string()->get() != "none") {
      reader.Fail(key, none_allowed ? "expected a number, [joint 1, joint 2] or \"none\""
                                    : "expected a number or [joint 1, joint 2]");
    }
    return {true, std::nullopt};
  }
  if (node->is_array()) {
    const auto v = reader.NumberList(key, 2);
    return {true, Eigen::Vector2d((*v)[0], (*v)[1])};
  }
  return {true, Eigen::Vector2d::Constant(*reader.Number(key))};
}

// The [actuators] table: torque_limit (required), velocity_limit and rate_limit, each > 0.
ActuatorSpec ReadActuators(TableReader& reader) {
  ActuatorSpec spec;
  const auto positive = [&reader](std::string_view key) {
    std::optional<Eigen::Vector2d> v = ReadJointLimit(reader, key, false).value;
    if (v && !((*v)(0) > 0.0 && (*v)(1) > 0.0)) {
      reader.Fail(key, fmt::format("both must be > 0 (got [{}, {}])", (*v)(0), (*v)(1)));
    }
    return v;
  };
  const auto torque = positive("torque_limit");
  if (!torque) reader.Fail("torque_limit", "required: the motors' torque per joint, N m");
  spec.torque_limit = *torque;
  spec.velocity_limit = positive("velocity_limit");
  spec.rate_limit = positive("rate_limit");
  reader.RejectUnknownKeys();
  return spec;
}

// A run's limits: its own (a number, a pair or "none"), else [actuators]'s. A rate limit
// belongs to a digital controller: a continuous run given one by [actuators] must say "none".
void ApplyLimits(TableReader& reader, const std::optional<ActuatorSpec>& actuators,
                 sim::SimulationOptions* o, bool can_sample) {
  const auto limit = [&](std::string_view key, const std::optional<Eigen::Vector2d>& inherited) {
    const JointLimit own = ReadJointLimit(reader, key, true);
    return own.given ? own.value : inherited;
  };
  const bool rate_given = reader.Get("rate_limit") != nullptr;
  o->torque_limit =
      limit("torque_limit", actuators ? std::optional(actuators->torque_limit) : std::nullopt);
  o->velocity_limit = limit("velocity_limit", actuators ? actuators->velocity_limit : std::nullopt);
  o->rate_limit = limit("rate_limit", actuators ? actuators->rate_limit : std::nullopt);
  if (o->rate_limit && !o->sampling && !rate_given) {
    reader.Fail("rate_limit",
                can_sample ? "[actuators] gives a rate_limit, which only a digital controller "
                             "has: give this run a sample_time, or rate_limit = \"none\""
                           : "[actuators] gives a rate_limit, which only a digital controller "
                             "has, and these runs are continuous: rate_limit = \"none\"");
  }
}

// An axis key of a [comparison] ranking.
void RequireComparisonAxis(TableReader& reader, std::string_view key, const std::string& axis) {
  if (std::find(kComparisonAxes.begin(), kComparisonAxes.end(), axis) == kComparisonAxes.end()) {
    reader.Fail(key, fmt::format("unknown axis '{}' (one of: {})",
                                 model::OneLineMessage(axis.substr(0, 64)),
                                 fmt::join(kComparisonAxes, ", ")));
  }
}

// An axis the scenario's studies compute: robustness needs [uncertainty]; a robot has no
// certified region.
void RequireComputedAxis(TableReader& reader, std::string_view key, const std::string& axis,
                         const Scenario& scenario) {
  if ((axis == "success_rate" || axis == "p95_settling") && !scenario.uncertainty) {
    reader.Fail(key, fmt::format("'{}' needs an [uncertainty] table: the robustness study it "
                                 "comes from",
                                 axis));
  }
  if (axis == "certified_volume" && scenario.robot) {
    reader.Fail(key,
                "'certified_volume': a [robot] has no certified region yet (its regions "
                "are sampled: measured_fraction)");
  }
  if ((axis == "tracking_rms" || axis == "tracking_peak" || axis == "disturbed_tracking") &&
      !scenario.robot) {
    reader.Fail(key, fmt::format("'{}' comes from runs that follow a reference, which only a "
                                 "[robot]'s runs do yet",
                                 axis));
  }
}

std::vector<std::string> ReadPriority(TableReader& reader) {
  std::vector<std::string> out;
  const toml::node* node = reader.Get("priority");
  if (node == nullptr) return out;
  const toml::array* list = node->as_array();
  if (list == nullptr || list->empty()) reader.Fail("priority", "expected a list of axis keys");
  for (const toml::node& item : *list) {
    if (!item.is_string()) reader.Fail("priority", "expected a list of axis keys (strings)");
    const std::string axis = item.as_string()->get();
    RequireComparisonAxis(reader, "priority", axis);
    if (std::find(out.begin(), out.end(), axis) != out.end()) {
      reader.Fail("priority", fmt::format("'{}' is listed twice", axis));
    }
    out.push_back(axis);
  }
  return out;
}

std::vector<std::pair<std::string, double>> ReadWeights(TableReader& reader) {
  std::vector<std::pair<std::string, double>> out;
  const toml::node* node = reader.Get("weights");
  if (node == nullptr) return out;
  const toml::table* table = node->as_table();
  if (table == nullptr || table->empty()) {
    reader.Fail("weights", "expected a table of axis keys and weights, e.g. { settling_time = 1 }");
  }
  bool any_positive = false;
  for (const auto& [key, value] : *table) {
    const std::string axis(key.str());
    RequireComparisonAxis(reader, "weights", axis);
    const std::optional<double> w = internal::ExactNumber(value);
    if (!w || !std::isfinite(*w) || *w < 0.0 || *w > kMaxComparisonWeight) {
      reader.Fail("weights", fmt::format("the weight of '{}' must be a number in [0, {:g}] "
                                         "(weights are relative: only their ratios count)",
                                         axis, kMaxComparisonWeight));
    }
    any_positive = any_positive || *w > 0.0;
    out.emplace_back(axis, *w);
  }
  if (!any_positive) reader.Fail("weights", "every weight is 0: give one > 0");
  // In the report's order of the axes, whatever the file's.
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto rank = [](const std::string& k) {
      return std::find(kComparisonAxes.begin(), kComparisonAxes.end(), k) - kComparisonAxes.begin();
    };
    return rank(a.first) < rank(b.first);
  });
  return out;
}

// The [comparison] table's peak_torque: a number (every joint) or one per joint, each > 0.
std::optional<Eigen::VectorXd> ReadPeakTorque(TableReader& reader, const Scenario& scenario) {
  const toml::node* node = reader.Get("peak_torque");
  if (node == nullptr) return std::nullopt;
  const Eigen::VectorXd limit =
      *reader.NumberOrList("peak_torque", scenario.joints(), "N m per joint");
  if (!(limit.array() > 0.0).all()) reader.Fail("peak_torque", "every entry must be > 0 (N m)");
  return limit;
}

// The [comparison] table; the constraints on robustness need the [uncertainty] it is run on.
ComparisonSpec ReadComparison(TableReader& reader, const Scenario& scenario) {
  ComparisonSpec spec;
  spec.peak_torque = ReadPeakTorque(reader, scenario);
  spec.sample_time = reader.Number("sample_time");
  if (spec.sample_time && !(*spec.sample_time > 0.0 && *spec.sample_time <= 10.0)) {
    reader.Fail("sample_time", "must be in (0, 10] s (the controller board's period)");
  }
  const auto percent = [&reader](std::string_view key) {
    const std::optional<double> v = reader.Number(key);
    if (v && !(*v >= 0.0 && *v <= 100.0)) {
      reader.Fail(key, fmt::format("a percentage in [0, 100] (got {})", *v));
    }
    return v;
  };
  spec.min_success_rate = percent("min_success_rate");
  if (spec.min_success_rate && !scenario.uncertainty) {
    reader.Fail("min_success_rate",
                "needs an [uncertainty] table: the robustness study it is checked on");
  }
  spec.min_region_fraction = percent("min_region_fraction");
  spec.priority = ReadPriority(reader);
  spec.weights = ReadWeights(reader);
  for (const std::string& axis : spec.priority)
    RequireComputedAxis(reader, "priority", axis, scenario);
  for (const auto& [axis, w] : spec.weights) RequireComputedAxis(reader, "weights", axis, scenario);
  if (!spec.priority.empty() && !spec.weights.empty()) {
    reader.Fail("weights", "give priority or weights, not both");
  }
  if (const auto tolerance = reader.Number("tolerance")) {
    if (!(*tolerance >= 0.0 && *tolerance < 1.0)) {
      reader.Fail("tolerance", "a relative tolerance in [0, 1) (0.1: within 10 % of the best)");
    }
    if (!spec.weights.empty()) reader.Fail("tolerance", "belongs to priority, not to weights");
    spec.tolerance = *tolerance;
  }
  reader.RejectUnknownKeys();
  return spec;
}

// The [robot] table: urdf = FILE or mjcf = FILE, relative to the scenario's folder, and
// gravity = [gx, gy, gz] where the file's (URDF: none, so [0, 0, -9.81]) is not the one wanted.
RobotSpec ReadRobot(TableReader& reader) {
  RobotSpec spec;
  const bool urdf = reader.Get("urdf") != nullptr, mjcf = reader.Get("mjcf") != nullptr;
  if (urdf == mjcf) {
    reader.Fail(urdf ? "mjcf" : "urdf",
                urdf ? "give urdf or mjcf, not both"
                     : "required: urdf = \"arm.urdf\" or mjcf = \"arm.xml\", relative to the "
                       "scenario's folder");
  }
  spec.format = urdf ? "urdf" : "mjcf";
  const std::string file = *reader.String(spec.format);
  if (file.empty()) reader.Fail(spec.format, "must name a file");
  if (std::any_of(file.begin(), file.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
    reader.Fail(spec.format, "a file name has no control characters");
  }
  spec.path = std::filesystem::path(reader.file()).parent_path() / file;
  if (!urdf && spec.path.extension() == ".urdf") {
    reader.Fail("mjcf",
                "names a .urdf file: give it as urdf = (MuJoCo's own reading of a URDF "
                "drops its motors' efforts)");
  }
  try {
    spec.chain = internal::ReadRobotFile(spec.format, spec.path);
  } catch (const std::exception& e) {
    reader.Fail(spec.format, e.what());
  }
  if (auto g = reader.NumberList("gravity", 3)) {
    const Eigen::Vector3d gravity((*g)[0], (*g)[1], (*g)[2]);
    if (!(gravity.norm() <= 1e3)) reader.Fail("gravity", "at most 1e3 m/s^2");
    spec.chain.gravity = gravity;
  }
  reader.RejectUnknownKeys();
  return spec;
}

// The torque limit of a [robot]'s run: a number (every joint), n entries, or "none"; an entry
// may be "none" too (that joint unlimited: +inf). By default the file's efforts, a joint without
// one unlimited (an MJCF motor without a range).
std::optional<Eigen::VectorXd> ReadRobotTorqueLimit(TableReader& reader, const RobotSpec& robot) {
  const int n = robot.dof();
  const toml::node* node = reader.Get("torque_limit");
  if (node == nullptr) return robot.efforts();
  const std::string expected =
      fmt::format("expected a number, {} entries (each a number or \"none\") or \"none\"", n);
  if (node->is_string()) {
    if (node->as_string()->get() != "none") reader.Fail("torque_limit", expected);
    return std::nullopt;
  }
  if (node->is_number()) {
    const Eigen::VectorXd limit = *reader.NumberOrList("torque_limit", n, "N m (N) per joint");
    if (!(limit(0) > 0.0)) reader.Fail("torque_limit", "must be > 0");
    return limit;
  }
  const toml::array* list = node->as_array();
  if (list == nullptr || list->size() != static_cast<size_t>(n)) {
    reader.Fail("torque_limit", expected);
  }
  Eigen::VectorXd limit(n);
  for (int i = 0; i < n; ++i) {
    const toml::node& entry = *list->get(static_cast<size_t>(i));
    const std::optional<double> v = internal::ExactNumber(entry);
    const bool none = entry.is_string() && entry.as_string()->get() == "none";
    if (!none && !(v && std::isfinite(*v) && *v > 0.0)) {
      reader.Fail("torque_limit",
                  fmt::format("entry {} must be a finite number > 0 or \"none\"", i + 1));
    }
    limit(i) = none ? std::numeric_limits<double>::infinity() : *v;
  }
  if (limit.array().isInf().all()) return std::nullopt;
  return limit;
}

// The largest reference amplitude (rad) and frequency (Hz) a run may ask for, and the longest
// quintic move (s): beyond any arm's travel and bandwidth, finite.
constexpr double kMaxReferenceAmplitude = 2.0 * std::numbers::pi;
constexpr double kMaxReferenceFrequency = 1e3;
constexpr double kMinReferenceDuration = 1e-3;
// rad/s^2: the largest desired acceleration (a quintic's 10 / sqrt(3) |to - from| / T^2, a
// sinusoid's amplitude (2 pi f)^2), beyond any arm's.
constexpr double kMaxReferenceAcceleration = 1e6;
constexpr double kMaxReferenceDuration = 1e6;
// rad (m): where a desired angle may lie on a joint without travel limits.
constexpr double kMaxReferenceAngle = 1e3;

// Why a desired angle vector cannot be asked of the arm: outside a joint's travel or beyond
// kMaxReferenceAngle.
std::optional<std::string> OutsideReference(const RobotSpec& robot, const Eigen::VectorXd& q) {
  if (auto why = OutsideTravel(robot, q)) return why;
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    if (!(std::abs(q(i)) <= kMaxReferenceAngle)) {
      return fmt::format("joint {}'s desired angle {} is beyond +-{:g}", i + 1, q(i),
                         kMaxReferenceAngle);
    }
  }
  return std::nullopt;
}

// Every sample of a csv reference, and its spline between them, within the travel; its
// accelerations bounded. The file's line where a sample is at fault.
void RequireReachable(TableReader& reader, const RobotSpec& robot,
                      const control::SplineReference& r) {
  const Eigen::Index m = r.knots.size();
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::VectorXd q = k + 1 < m ? Eigen::VectorXd(r.coefficients.row(6 * k).transpose())
                                        : control::DesiredAt(r, r.knots(m - 1)).q;
    if (const auto why = OutsideReference(robot, q)) {
      reader.Fail("file", fmt::format("{}:{}: {}", r.source, k + 2, *why));
    }
  }
  const control::ReferenceRange range = control::RangeOf(r);
  if (!range.q_min.allFinite() || !range.q_max.allFinite() ||
      !range.peak_acceleration.allFinite()) {
    reader.Fail("file", fmt::format("{}: the spline through the samples is not finite in doubles",
                                    r.source));
  }
  for (const Eigen::VectorXd* q : {&range.q_min, &range.q_max}) {
    if (const auto why = OutsideReference(robot, *q)) {
      reader.Fail("file", fmt::format("{}: between its samples the spline goes too far: {}",
                                      r.source, *why));
    }
  }
  for (Eigen::Index i = 0; i < r.joints(); ++i) {
    if (!(range.peak_acceleration(i) <= kMaxReferenceAcceleration)) {
      reader.Fail("file", fmt::format("{}: joint {}'s spline reaches an acceleration of {:.3g} "
                                      "rad/s^2, beyond {:g}: samples closer to a smooth motion",
                                      r.source, i + 1, range.peak_acceleration(i),
                                      kMaxReferenceAcceleration));
    }
  }
}

// reference = { type = "csv", file = "..." }: the spline through the file's samples (relative to
// the scenario's folder; scenario/reference_file.hpp), reachable by the arm.
control::JointReference ReadCsvReference(TableReader& reader, const RobotSpec& robot) {
  const auto file = reader.String("file");
  if (!file || file->empty()) reader.Fail("file", "required for a \"csv\" reference: a CSV file");
  if (std::any_of(file->begin(), file->end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
    reader.Fail("file", "a file name has no control characters");
  }
  control::SplineReference r;
  try {
    r = internal::ReadReferenceFile(std::filesystem::path(reader.file()).parent_path() / *file,
                                    robot.dof());
  } catch (const io::CsvError& e) {
    reader.Fail("file", e.what());
  }
  RequireReachable(reader, robot, r);
  reader.RejectUnknownKeys();
  return r;
}

// A [[simulation]]'s reference = { type = "quintic", to, duration }, { type = "sinusoid",
// amplitude, frequency, offset } or { type = "csv", file }: from (or about) x0's angles, every
// desired angle within the joints' travel.
control::JointReference ReadReference(TableReader& parent, const toml::node& node,
                                      const RobotSpec& robot, const Eigen::VectorXd& q0) {
  TableReader reader(RequireTable(parent, "reference", node), parent.Dotted("reference"),
                     parent.file());
  const Eigen::Index n = robot.dof();
  const auto type = reader.String("type");
  if (!type) reader.Fail("type", "required: \"quintic\", \"sinusoid\" or \"csv\"");
  const auto required = [&](const char* key) {
    auto v = reader.NumberOrList(key, n, "rad per joint");
    if (!v) reader.Fail(key, fmt::format("required for a \"{}\" reference", *type));
    return *v;
  };
  const auto within_travel = [&](const char* key, const Eigen::VectorXd& q) {
    if (const auto why = OutsideReference(robot, q)) reader.Fail(key, *why);
  };
  if (*type == "quintic") {
    control::QuinticReference r;
    r.from = q0;
    r.to = required("to");
    within_travel("to", r.to);
    const auto T = reader.Number("duration");
    if (!T) reader.Fail("duration", "required for a \"quintic\" reference (s)");
    if (!(*T >= kMinReferenceDuration && *T <= kMaxReferenceDuration)) {
      reader.Fail("duration", fmt::format("must be in [{:g}, {:g}] s (got {})",
                                          kMinReferenceDuration, kMaxReferenceDuration, *T));
    }
    r.duration = *T;
    const double peak = 10.0 / std::sqrt(3.0) * (r.to - r.from).cwiseAbs().maxCoeff() / (*T * *T);
    if (!(peak <= kMaxReferenceAcceleration)) {
      reader.Fail("duration", fmt::format("the move's peak acceleration {:.3g} rad/s^2 is beyond "
                                          "{:g}: a longer duration",
                                          peak, kMaxReferenceAcceleration));
    }
    reader.RejectUnknownKeys();
    return r;
  }
  if (*type == "sinusoid") {
    control::SinusoidReference r;
    r.amplitude = required("amplitude");
    r.frequency = required("frequency");
    r.offset = reader.NumberOrList("offset", n, "rad per joint").value_or(q0);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!(std::abs(r.amplitude(i)) <= kMaxReferenceAmplitude)) {
        reader.Fail("amplitude", fmt::format("entry {} must be within +-{:.6g} rad (got {})", i + 1,
                                             kMaxReferenceAmplitude, r.amplitude(i)));
      }
      if (!(r.frequency(i) >= 0.0 && r.frequency(i) <= kMaxReferenceFrequency)) {
        reader.Fail("frequency", fmt::format("entry {} must be in [0, {:g}] Hz (got {})", i + 1,
                                             kMaxReferenceFrequency, r.frequency(i)));
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = 2.0 * std::numbers::pi * r.frequency(i);
      if (!(std::abs(r.amplitude(i)) * w * w <= kMaxReferenceAcceleration)) {
        reader.Fail("frequency", fmt::format("joint {}'s peak acceleration amplitude (2 pi f)^2 = "
                                             "{:.3g} rad/s^2 is beyond {:g}",
                                             i + 1, std::abs(r.amplitude(i)) * w * w,
                                             kMaxReferenceAcceleration));
      }
    }
    within_travel("offset", r.offset);
    within_travel("amplitude", r.offset + r.amplitude.cwiseAbs());
    within_travel("amplitude", r.offset - r.amplitude.cwiseAbs());
    reader.RejectUnknownKeys();
    return r;
  }
  if (*type == "csv") return ReadCsvReference(reader, robot);
  reader.Fail("type", fmt::format("unknown reference type \"{}\" (expected \"quintic\", "
                                  "\"sinusoid\" or \"csv\")",
                                  *type));
}

// disturbance = { joint, start, duration, torque }: joint by number (1-based) or name; without
// duration a step to the run's end.
sim::JointDisturbance ReadDisturbance(TableReader& parent, const toml::node& node,
                                      const std::string& key, const RobotSpec& robot,
                                      double t_end) {
  TableReader reader(RequireTable(parent, key, node), parent.Dotted(key), parent.file());
  sim::JointDisturbance d;
  const toml::node* joint = reader.Get("joint");
  if (joint == nullptr) reader.Fail("joint", "required: the joint's number (1-based) or name");
  if (joint->is_string()) {
    const std::string name = joint->as_string()->get();
    const auto& joints = robot.chain.joints;
    const auto it = std::find_if(joints.begin(), joints.end(),
                                 [&](const model::ChainJoint& j) { return j.name == name; });
    if (it == joints.end()) {
      reader.Fail("joint", fmt::format("the arm has no moving joint named '{}' (its joints: "
                                       "the arm file's revolute and prismatic ones)",
                                       model::OneLineMessage(name.substr(0, 64))));
    }
    d.joint = static_cast<int>(it - joints.begin());
  } else {
    d.joint = static_cast<int>(*reader.Integer("joint", 1, robot.dof())) - 1;
  }
  const auto start = reader.Number("start");
  if (!start) reader.Fail("start", "required (s)");
  if (!(*start >= 0.0 && *start < t_end)) {
    reader.Fail("start", fmt::format("must be in [0, t_end = {}) s (got {})", t_end, *start));
  }
  d.start = *start;
  d.duration = std::numeric_limits<double>::infinity();
  if (const auto duration = reader.Number("duration")) {
    if (!(*duration >= sim::kMinDisturbanceDuration)) {
      reader.Fail("duration", fmt::format("must be at least {:g} s (got {})",
                                          sim::kMinDisturbanceDuration, *duration));
    }
    d.duration = *duration;
  }
  const auto torque = reader.Number("torque");
  if (!torque) reader.Fail("torque", "required (N m, N for a prismatic joint)");
  if (!(std::abs(*torque) <= sim::kMaxDisturbance)) {
    reader.Fail("torque",
                fmt::format("must be within +-{:g} (got {})", sim::kMaxDisturbance, *torque));
  }
  d.torque = *torque;
  reader.RejectUnknownKeys();
  return d;
}

// A run's disturbances: one table or a list of them.
std::vector<sim::JointDisturbance> ReadDisturbances(TableReader& reader, const toml::node& node,
                                                    const RobotSpec& robot, double t_end) {
  std::vector<sim::JointDisturbance> out;
  if (const toml::array* list = node.as_array()) {
    if (list->empty()) reader.Fail("disturbance", "expected a table or a list of tables");
    if (list->size() > sim::kMaxDisturbances) {
      reader.Fail("disturbance",
                  fmt::format("at most {} per run (got {})", sim::kMaxDisturbances, list->size()));
    }
    for (size_t i = 0; i < list->size(); ++i) {
      out.push_back(ReadDisturbance(reader, *list->get(i), fmt::format("disturbance[{}]", i + 1),
                                    robot, t_end));
    }
    return out;
  }
  out.push_back(ReadDisturbance(reader, node, "disturbance", robot, t_end));
  return out;
}

// payload = { mass, start }.
SimulationSpec::PayloadChange ReadPayloadChange(TableReader& parent, const toml::node& node,
                                                double t_end) {
  TableReader reader(RequireTable(parent, "payload", node), parent.Dotted("payload"),
                     parent.file());
  SimulationSpec::PayloadChange p;
  const auto mass = reader.Number("mass");
  if (!mass) reader.Fail("mass", "required (kg)");
  if (!(*mass > 0.0 && *mass <= kMaxPayload)) {
    reader.Fail("mass", fmt::format("must be in (0, {:g}] kg (got {})", kMaxPayload, *mass));
  }
  const auto start = reader.Number("start");
  if (!start) reader.Fail("start", "required (s)");
  if (!(*start >= 0.0 && *start <= t_end)) {
    reader.Fail("start", fmt::format("must be in [0, t_end = {}] s (got {})", t_end, *start));
  }
  p.mass = *mass;
  p.start = *start;
  reader.RejectUnknownKeys();
  return p;
}

// What a run on a [robot] has of a [[simulation]] table: x0 and xhat0 of 2n entries, the
// tolerances, a digital controller's sample_time, and the torque limit; the 2-link simulator's
// other options are refused by name. MuJoCo runs a digital controller; an observer runs
// continuously, on the held readings in a digital loop.
void ReadRobotRun(TableReader& reader, const Scenario& scenario, SimulationSpec* spec) {
  const RobotSpec& robot = *scenario.robot;
  const size_t states = 2 * static_cast<size_t>(robot.dof());
  for (const char* key : {"integrator", "dt", "max_step", "velocity_limit", "rate_limit", "arm"}) {
    reader.Forbid(key, "a run on a [robot] yet (dopri5 or MuJoCo, torque limits)");
  }
  spec->x0 = spec->xhat0 = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(states));
  if (auto v = reader.NumberList("x0", states))
    spec->x0 = Eigen::Map<const Eigen::VectorXd>(v->data(), v->size());
  if (auto v = reader.NumberList("xhat0", states))
    spec->xhat0 = Eigen::Map<const Eigen::VectorXd>(v->data(), v->size());
  if (const auto why = OutsideTravel(robot, spec->x0.head(robot.dof()))) reader.Fail("x0", *why);
  if (const toml::node* reference = reader.Get("reference")) {
    if (!spec->controller) reader.Fail("reference", "a reference needs a controller to follow it");
    spec->reference = ReadReference(reader, *reference, robot, spec->x0.head(robot.dof()));
  }
  sim::SimulationOptions& o = spec->options;
  if (auto v = reader.Number("t_end")) o.t_end = *v;
  if (auto v = reader.Number("output_dt")) o.output_dt = *v;
  if (auto v = reader.Number("rel_tol")) o.rel_tol = *v;
  if (auto v = reader.Number("abs_tol")) o.abs_tol = *v;
  // Below about 1e-13 dopri5 cannot meet a relative tolerance in doubles: it takes its step
  // bound's steps and never ends (the 2-link integrator's bounds are its own).
  if (!(o.rel_tol >= 1e-13 && o.rel_tol <= 1e-1)) {
    reader.Fail("rel_tol", fmt::format("must be in [1e-13, 0.1] (got {})", o.rel_tol));
  }
  if (!(o.abs_tol >= 1e-16 && o.abs_tol <= 1.0)) {
    reader.Fail("abs_tol", fmt::format("must be in [1e-16, 1] (got {})", o.abs_tol));
  }
  if (auto T = reader.Number("sample_time")) {
    o.sampling.emplace();
    o.sampling->sample_time = *T;
    if (const toml::node* d = reader.Get("delay"); d != nullptr && d->is_string()) {
      if (*reader.String("delay") != "solve") {
        reader.Fail("delay",
                    "a number of seconds, or \"solve\" (each sample's measured solve time)");
      }
      o.sampling->delay_is_solve_time = true;
    } else if (auto v = reader.Number("delay")) {
      if (!(*v >= 0.0 && *v <= *T)) {
        reader.Fail("delay", fmt::format("must be in [0, sample_time = {}] (got {})", *T, *v));
      }
      o.sampling->delay = *v;
    }
    o.sampling->sensor.noise_std = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(states));
    ReadSensor(reader, &o.sampling->sensor, static_cast<int>(states));
  } else {
    for (const char* key : {"delay", "sensor"}) {
      if (reader.Get(key) != nullptr) reader.Fail(key, "only used with sample_time");
    }
  }
  o.torque_limit.reset();
  spec->joint_torque_limit = ReadRobotTorqueLimit(reader, robot);
  const bool has_events = reader.Get("disturbance") != nullptr || reader.Get("payload") != nullptr;
  if (has_events && !(std::isfinite(o.t_end) && o.t_end > 0.0)) {
    reader.Fail("t_end", fmt::format("must be > 0 (got {})", o.t_end));
  }
  if (const toml::node* d = reader.Get("disturbance")) {
    if (spec->plant == PlantKind::kMujoco) {
      reader.Fail("disturbance", "not used by a MuJoCo run yet (the nonlinear or linear plant)");
    }
    spec->disturbances = ReadDisturbances(reader, *d, robot, o.t_end);
  }
  if (const toml::node* p = reader.Get("payload")) {
    if (spec->plant != PlantKind::kNonlinear) {
      reader.Fail("payload", "only on the nonlinear plant (the plant whose arm it changes)");
    }
    spec->payload = ReadPayloadChange(reader, *p, o.t_end);
  }
  if (spec->plant == PlantKind::kMujoco && !o.sampling) {
    reader.Fail("sample_time", "required: MuJoCo runs a [robot]'s controller as a digital one");
  }
}

// What a run on the 2-link [plant] has of a [[simulation]] table besides the common keys: x0
// and xhat0 of 4 entries, the integrator, the digital controller, the limits and the arm.
void ReadArmRun(TableReader& reader, const Scenario& scenario, SimulationSpec* spec) {
  const auto vector4 = [&reader](std::string_view key, Eigen::VectorXd* out) {
    if (auto v = reader.NumberList(key, 4)) *out = Eigen::Map<const model::Vector4d>(v->data());
  };
  for (const char* key : {"reference", "disturbance", "payload"}) {
    reader.Forbid(key, "a run on the 2-link [plant] yet (write the arm as a [robot])");
  }
  vector4("x0", &spec->x0);
  vector4("xhat0", &spec->xhat0);
  sim::SimulationOptions& o = spec->options;
  if (auto v = reader.Number("t_end")) o.t_end = *v;
  if (auto v = reader.Number("output_dt")) o.output_dt = *v;
  if (auto v = reader.Number("rel_tol")) o.rel_tol = *v;
  if (auto v = reader.Number("abs_tol")) o.abs_tol = *v;
  if (auto v = reader.Number("max_step")) o.max_step = *v;
  if (auto v = reader.Number("dt")) o.dt = *v;
  if (auto integrator = reader.String("integrator")) {
    if (*integrator == "dopri5") {
      o.integrator = sim::Integrator::kDopri5;
    } else if (*integrator == "rk4") {
      o.integrator = sim::Integrator::kRk4;
    } else {
      reader.Fail("integrator", fmt::format("unknown integrator \"{}\" (expected \"dopri5\" or "
                                            "\"rk4\")",
                                            *integrator));
    }
  }
  if (reader.Get("dt") != nullptr && o.integrator != sim::Integrator::kRk4) {
    reader.Fail("dt", "only used by integrator \"rk4\"");
  }
  o.sampling = ReadSampling(reader);
  ApplyLimits(reader, scenario.actuators, &o, true);
  if (const toml::node* arm = reader.Get("arm")) {
    spec->arm = ReadPlant(RequireTable(reader, "arm", *arm), reader.Dotted("arm"), reader.file(),
                          scenario.plant);
  }
}

// One [[simulation]] table; controller and observer names must exist in the scenario.
SimulationSpec ReadSimulation(TableReader& reader, const Scenario& scenario) {
  SimulationSpec spec;
  const auto name = reader.String("name");
  if (!name || name->empty()) reader.Fail("name", "a non-empty name is required");
  RequireIdentifier(reader, "name", *name);
  spec.name = *name;
  spec.plant = ReadPlantKind(reader, true);
  if (auto dt = reader.Number("mujoco_timestep")) {
    if (spec.plant != PlantKind::kMujoco) {
      reader.Fail("mujoco_timestep", "only used by plant \"mujoco\"");
    }
    if (!(*dt >= kMinMujocoTimestep && *dt <= kMaxMujocoTimestep)) {
      reader.Fail("mujoco_timestep", fmt::format("must be in [{:g}, {:g}] s (got {:g})",
                                                 kMinMujocoTimestep, kMaxMujocoTimestep, *dt));
    }
    spec.mujoco_timestep = *dt;
  }
  if (auto controller = reader.String("controller"); controller && *controller != "none") {
    if (scenario.FindController(*controller) == nullptr) {
      reader.Fail("controller", fmt::format("no controller named \"{}\"", *controller));
    }
    spec.controller = *controller;
  }
  spec.observer = reader.String("observer");
  if (spec.observer && scenario.FindObserver(*spec.observer) == nullptr) {
    reader.Fail("observer", fmt::format("no observer named \"{}\"", *spec.observer));
  }
  if (reader.Get("xhat0") != nullptr && !spec.observer) {
    reader.Fail("xhat0", "given without an observer");
  }
  sim::SimulationOptions& o = spec.options;
  if (scenario.robot) {
    ReadRobotRun(reader, scenario, &spec);
  } else {
    ReadArmRun(reader, scenario, &spec);
  }
  RequireDesignPeriods(reader, scenario, spec);
  RequirePlannedLimits(reader, scenario, spec);
  if (spec.options.sampling && spec.options.sampling->delay_is_solve_time) {
    const ControllerSpec* c = spec.controller ? scenario.FindController(*spec.controller) : nullptr;
    if (c == nullptr || PlanningSpec(*c) == nullptr) {
      reader.Fail("delay", fmt::format("\"solve\" is the measured solve time of an mpc or nmpc "
                                       "(the controller {} solves nothing per sample)",
                                       c != nullptr ? fmt::format("\"{}\" ({})", c->name, c->type())
                                                    : std::string("none")));
    }
  }
  if (spec.plant == PlantKind::kMujoco) {
    if (o.t_end / spec.mujoco_timestep > static_cast<double>(o.max_steps)) {
      reader.Fail("mujoco_timestep",
                  fmt::format("t_end / mujoco_timestep = {:.3g} physics steps, more than the bound "
                              "{} of a run",
                              o.t_end / spec.mujoco_timestep, o.max_steps));
    }
    const auto multiple = [&](double a) {
      const double k = std::round(a / spec.mujoco_timestep);
      return k >= 1.0 && std::abs(a - k * spec.mujoco_timestep) <= 1e-9 * a;
    };
    if (!multiple(o.output_dt)) {
      reader.Fail("mujoco_timestep", fmt::format("output_dt ({}) must be a multiple of it ({})",
                                                 o.output_dt, spec.mujoco_timestep));
    }
    // The digital controller's instants fall on physics steps.
    if (o.sampling && !multiple(o.sampling->sample_time)) {
      reader.Fail("sample_time", fmt::format("must be a multiple of mujoco_timestep ({}) (got {})",
                                             spec.mujoco_timestep, o.sampling->sample_time));
    }
    if (o.sampling && o.sampling->delay > 0.0 && !multiple(o.sampling->delay)) {
      reader.Fail("delay", fmt::format("must be 0 or a multiple of mujoco_timestep ({}) (got {})",
                                       spec.mujoco_timestep, o.sampling->delay));
    }
  }
  // The options' own validation names the field first ("t_end: must be > 0 ...").
  if (const auto bad = o.Check()) reader.Fail(bad->field, bad->reason);
  reader.RejectUnknownKeys();
  return spec;
}

std::vector<SimulationSpec> ReadSimulations(TableReader& root, const Scenario& scenario) {
  std::vector<SimulationSpec> specs;
  const toml::node* node = root.Get("simulation");
  if (node == nullptr) return specs;
  const toml::array* array = node->as_array();
  if (array == nullptr || !array->is_homogeneous<toml::table>()) {
    root.Fail("simulation", "expected [[simulation]] tables");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < array->size(); ++i) {
    const toml::table& table = *array->get(i)->as_table();
    TableReader reader(table, fmt::format("simulation[{}]", i + 1), root.file());
    SimulationSpec spec = ReadSimulation(reader, scenario);
    spec.line = static_cast<int>(table.source().begin.line);
    if (!names.insert(spec.name).second) {
      reader.Fail("name", fmt::format("duplicate simulation name \"{}\"", spec.name));
    }
    specs.push_back(std::move(spec));
  }
  return specs;
}

// The [sweep] table.
SweepSpec ReadSweep(TableReader& reader, const Scenario& scenario) {
  SweepSpec spec;
  spec.options.t_end = 1.0;
  const auto controller = reader.String("controller");
  if (!controller) reader.Fail("controller", "required: the name of a \"ts-pdc\" controller");
  const ControllerSpec* c = scenario.FindController(*controller);
  if (c == nullptr || !std::holds_alternative<TsPdcSpec>(c->kind)) {
    reader.Fail("controller", fmt::format("no \"ts-pdc\" controller named \"{}\"", *controller));
  }
  if (c->sample_time) {
    reader.Fail("controller", fmt::format("\"{}\" is a discrete design: the sweep runs continuous "
                                          "ones",
                                          *controller));
  }
  if (std::get<TsPdcSpec>(c->kind).robust) {
    reader.Fail("controller", fmt::format("\"{}\" is robust: the sweep designs nominal PDCs at "
                                          "each rate",
                                          *controller));
  }
  spec.controller = *controller;
  if (auto observer = reader.String("observer")) {
    const ObserverSpec* o = scenario.FindObserver(*observer);
    if (o == nullptr || !std::holds_alternative<TsObserverSpec>(o->kind)) {
      reader.Fail("observer", fmt::format("no \"ts\" observer named \"{}\"", *observer));
    }
    if (o->sample_time) {
      reader.Fail("observer", fmt::format("\"{}\" is a discrete design: the sweep runs continuous "
                                          "ones",
                                          *observer));
    }
    spec.observer = *observer;
  }
  const auto grid = [&reader](std::string_view key, Eigen::Vector3d* out) {
    if (auto g = reader.NumberList(key, 3)) {
      if (!((*g)[0] >= 0.0 && (*g)[1] >= (*g)[0] && (*g)[2] > 0.0)) {
        reader.Fail(key, "expected [from, to, step] with 0 <= from <= to and step > 0");
      }
      if (((*g)[1] - (*g)[0]) / (*g)[2] > 10000.0) reader.Fail(key, "more than 10001 grid points");
      *out = Eigen::Vector3d((*g)[0], (*g)[1], (*g)[2]);
    }
  };
  grid("controller_decay", &spec.controller_decay);
  grid("observer_decay", &spec.observer_decay);
  spec.plant = ReadPlantKind(reader, false);
  if (auto v = reader.NumberList("x0", 4)) spec.x0 = Eigen::Map<const model::Vector4d>(v->data());
  if (auto v = reader.NumberList("xhat0", 4))
    spec.xhat0 = Eigen::Map<const model::Vector4d>(v->data());
  if (auto v = reader.Number("t_end")) spec.options.t_end = *v;
  ApplyLimits(reader, scenario.actuators, &spec.options, false);
  if (const auto bad = spec.options.Check()) reader.Fail(bad->field, bad->reason);
  reader.RejectUnknownKeys();
  return spec;
}

// The [roa] table.
RoaSpec ReadRoa(TableReader& reader) {
  RoaSpec spec;
  if (auto b = reader.NumberList("box", 4)) {
    for (int k = 0; k < 4; ++k) {
      if (!((*b)[static_cast<size_t>(k)] > 0.0 && (*b)[static_cast<size_t>(k)] <= 100.0)) {
        reader.Fail("box", "every entry must be in (0, 100]");
      }
    }
    // The exact embedding of gravity needs the angles of both links inside (-pi, pi).
    if (!((*b)[0] + (*b)[1] < 3.141592653589793)) {
      reader.Fail("box", "the q1 and q2 bounds must add up to less than pi");
    }
    spec.box = Eigen::Map<const model::Vector4d>(b->data());
  }
  reader.RejectUnknownKeys();
  return spec;
}

// What an interval of [uncertainty] may be: `rel` about a nominal value unless `no_rel` says
// why not, below `rel_top`; each end checked by `check` (its reason, or nullopt).
struct IntervalRule {
  std::optional<std::string> no_rel;
  double rel_top = 1.0;
  std::function<std::optional<std::string>(double)> check;
};

// One entry of [uncertainty] at `key` of `reader`: { rel = r } about the nominal value, or
// { min = a, max = b }; the parameter called `name`.
UncertainParameter ReadUncertainInterval(TableReader& reader, std::string_view key,
                                         std::string name, double nominal,
                                         const IntervalRule& rule) {
  TableReader entry(RequireTable(reader, key, *reader.Get(key)), reader.Dotted(key), reader.file());
  UncertainParameter u{std::move(name), nominal, nominal};
  const auto rel = entry.Number("rel");
  const auto min = entry.Number("min"), max = entry.Number("max");
  if (rel) {
    if (min || max) entry.Fail("rel", "give rel or min and max, not both");
    if (rule.no_rel) entry.Fail("rel", *rule.no_rel);
    if (!(*rel >= 0.0 && *rel < rule.rel_top)) {
      entry.Fail("rel", fmt::format("must be in [0, {:g}) (got {})", rule.rel_top, *rel));
    }
    u.min = nominal - *rel * std::abs(nominal);
    u.max = nominal + *rel * std::abs(nominal);
  } else {
    if (!min || !max) entry.Fail(min ? "max" : "min", "required: give rel, or min and max");
    u.min = *min;
    u.max = *max;
    if (!(u.min <= u.max)) {
      entry.Fail("min", fmt::format("must be <= max (got {} > {})", u.min, u.max));
    }
  }
  for (const auto& [end, value] : {std::pair{"min", u.min}, std::pair{"max", u.max}}) {
    if (const auto reason = rule.check(value)) {
      entry.Fail(rel ? "rel" : end, fmt::format("{} bound {}", end, *reason));
    }
  }
  entry.RejectUnknownKeys();
  return u;
}

// The rule of a value in [lo, hi] `unit`.
std::function<std::optional<std::string>(double)> WithinRule(double lo, double hi,
                                                             std::string unit) {
  return [lo, hi, unit = std::move(unit)](double v) -> std::optional<std::string> {
    if (v >= lo && v <= hi) return std::nullopt;
    return fmt::format("must be in [{:g}, {:g}] {} (got {})", lo, hi, unit, v);
  };
}

// The payload's interval: a point mass, nominally none.
UncertainParameter ReadPayloadInterval(TableReader& reader) {
  return ReadUncertainInterval(
      reader, "payload", "payload", 0.0,
      {"the payload is nominally 0 kg: give min and max", 1.0, WithinRule(0.0, kMaxPayload, "kg")});
}

// One [plant] key (or base parameter) of [uncertainty].
UncertainParameter ReadUncertainParameter(TableReader& reader, const model::ParameterField& field,
                                          double nominal) {
  // Positive parameters stay positive: rel < 1.
  const double top = field.bound == model::ParameterBound::kPositive ? 1.0 : 1e6;
  return ReadUncertainInterval(
      reader, field.name, std::string(field.name), nominal,
      {std::nullopt, top, [&field](double v) { return model::CheckParameterValue(field, v); }});
}

// The base parameters an [uncertainty] table may vary instead of the physical ones (an
// identified arm's intervals); d1 and d2 are [plant] keys already.
const std::array<model::ParameterField, 5>& BaseUncertaintyFields() {
  static const std::array<model::ParameterField, 5> fields = {{
      {"J1", nullptr, "kg m^2", "base parameter", model::ParameterBound::kPositive},
      {"J12", nullptr, "kg m^2", "base parameter", model::ParameterBound::kPositive},
      {"J2", nullptr, "kg m^2", "base parameter", model::ParameterBound::kPositive},
      {"mg1", nullptr, "N m", "base parameter", model::ParameterBound::kPositive},
      {"mg2", nullptr, "N m", "base parameter", model::ParameterBound::kPositive},
  }};
  return fields;
}

// Base parameters in [uncertainty]: not beside the physical keys they combine, and every
// corner of their box an arm that exists (model::Realize).
void RequireRealisableBaseBox(TableReader& reader, const UncertaintySpec& spec,
                              const model::ArmParameters& plant) {
  std::vector<std::pair<int, const UncertainParameter*>> base;
  for (const UncertainParameter& p : spec.parameters) {
    for (size_t i = 0; i < BaseUncertaintyFields().size(); ++i) {
      if (p.name == BaseUncertaintyFields()[i].name) base.emplace_back(static_cast<int>(i), &p);
    }
  }
  if (base.empty()) return;
  for (const UncertainParameter& p : spec.parameters) {
    for (const std::string_view physical :
         {"m1", "m2", "l1", "lc1", "lc2", "I1", "I2", "payload"}) {
      if (p.name == physical) {
        reader.Fail(p.name,
                    "cannot vary beside base parameters (J1, J12, J2, mg1, mg2): give the "
                    "uncertainty by one kind");
      }
    }
  }
  for (unsigned corner = 0; corner < (1U << base.size()); ++corner) {
    model::BaseParameters pi = model::BaseOf(plant);
    for (size_t k = 0; k < base.size(); ++k) {
      pi(base[k].first) = (corner >> k) & 1U ? base[k].second->max : base[k].second->min;
    }
    std::string why;
    if (!model::Realize(pi, plant, &why)) {
      reader.Fail(base.front().second->name,
                  fmt::format("the box reaches base parameters of no physical arm: {}", why));
    }
  }
}

// The limits an [identification] starts from: the 2-link arm's defaults with the motors of
// [actuators] where the scenario has them; a robot's file's travel, velocities and efforts.
ident::ExcitationLimits DefaultExcitationLimits(const Scenario& scenario) {
  ident::ExcitationLimits limits;
  if (scenario.robot) {
    const RobotSpec& robot = *scenario.robot;
    return ident::ChainExcitationLimits(
        robot.chain, robot.efforts().value_or(Eigen::VectorXd::Constant(
                         robot.dof(), std::numeric_limits<double>::quiet_NaN())));
  }
  if (const auto& actuators = scenario.actuators) {
    limits.u_max = actuators->torque_limit;
    if (actuators->velocity_limit) limits.qd_max = *actuators->velocity_limit;
  }
  return limits;
}

// [identification]'s limits = { q1 = [lo, hi], ..., dq1, ..., u1, ... } per joint; what is not
// given is DefaultExcitationLimits'.
ident::ExcitationLimits ReadExcitationLimits(TableReader& reader, const Scenario& scenario) {
  ident::ExcitationLimits limits = DefaultExcitationLimits(scenario);
  const int joints = limits.joints();
  const auto require_torques = [&] {
    for (int j = 0; j < joints; ++j) {
      if (!std::isfinite(limits.u_max(j))) {
        reader.Fail("limits", fmt::format("u{0}: the arm's file gives joint {0} no effort: give "
                                          "its torque limit",
                                          j + 1));
      }
    }
  };
  const toml::node* node = reader.Get("limits");
  if (node == nullptr) {
    require_torques();
    return limits;
  }
  TableReader table(RequireTable(reader, "limits", *node), reader.Dotted("limits"), reader.file());
  for (int j = 0; j < joints; ++j) {
    const std::string joint = std::to_string(j + 1);
    if (auto range = table.NumberList("q" + joint, 2)) {
      limits.q_min(j) = (*range)[0];
      limits.q_max(j) = (*range)[1];
    }
    if (auto v = table.Number("dq" + joint)) limits.qd_max(j) = *v;
    if (auto v = table.Number("u" + joint)) limits.u_max(j) = *v;
  }
  table.RejectUnknownKeys();
  require_torques();
  if (std::string why = limits.Validate(); !why.empty()) {
    const std::string key = why.substr(0, why.find(':'));
    table.Fail(key, why.substr(why.find(':') + 2));
  }
  return limits;
}

// The [identification] table.
IdentificationSpec ReadIdentification(TableReader& reader, const Scenario& scenario) {
  IdentificationSpec spec;
  if (scenario.robot) {
    reader.Forbid("arm",
                  "a [robot]'s identification test (its true arm is the robot's file; no "
                  "other yet)");
  }
  spec.plant = ReadWord<PlantKind>(
      reader, "plant", {{"mujoco", PlantKind::kMujoco}, {"nonlinear", PlantKind::kNonlinear}},
      PlantKind::kMujoco);
  if (auto dt = reader.Number("mujoco_timestep")) {
    if (!(*dt >= kMinMujocoTimestep && *dt <= kMaxMujocoTimestep)) {
      reader.Fail("mujoco_timestep", fmt::format("must be in [{:g}, {:g}] s (got {:g})",
                                                 kMinMujocoTimestep, kMaxMujocoTimestep, *dt));
    }
    spec.mujoco_timestep = *dt;
  }
  spec.limits = ReadExcitationLimits(reader, scenario);
  if (auto v = reader.Number("duration")) spec.duration = *v;
  if (auto v = reader.Integer("harmonics", 2, 20)) spec.harmonics = static_cast<int>(*v);
  if (auto v = reader.Integer("periods", 1, 100)) spec.periods = static_cast<int>(*v);
  if (auto v = reader.Integer("starts", 1, 64)) spec.starts = static_cast<int>(*v);
  if (auto v = reader.Integer("evaluations", 10, 1'000'000)) {
    spec.evaluations = static_cast<int>(*v);
  }
  if (auto v = reader.Number("sample_time")) spec.sampling.sample_time = *v;
  const int states = 2 * scenario.joints();
  spec.sampling.sensor.noise_std = Eigen::VectorXd::Zero(states);
  ReadSensor(reader, &spec.sampling.sensor, states);
  {
    ident::ExcitationOptions o;
    o.duration = spec.duration;
    o.harmonics = spec.harmonics;
    o.sample_time = spec.sampling.sample_time;
    if (std::string why = o.Validate(); !why.empty()) {
      const std::string key = why.substr(0, why.find(':'));
      reader.Fail(key, why.substr(why.find(':') + 2));
    }
  }
  const double steps = spec.sampling.sample_time / spec.mujoco_timestep;
  if (!(std::abs(steps - std::round(steps)) <= 1e-9 * steps && std::round(steps) >= 1.0)) {
    reader.Fail("sample_time", fmt::format("must be a whole number of physics steps of {:g} s "
                                           "(got {:g} s)",
                                           spec.mujoco_timestep, spec.sampling.sample_time));
  }
  if (spec.periods * spec.duration / spec.mujoco_timestep > 1e8) {
    reader.Fail("periods", "periods x duration / mujoco_timestep exceeds 1e8 physics steps");
  }
  if (auto v = reader.Number("tracking_bandwidth")) {
    if (!(*v > 0.0 && *v * spec.sampling.sample_time <= 0.5)) {
      reader.Fail("tracking_bandwidth",
                  fmt::format("must be > 0 and at most 0.5 / sample_time rad/s (got {})", *v));
    }
    spec.tracking_bandwidth = *v;
  }
  if (const toml::node* arm = reader.Get("arm")) {
    spec.arm = ReadPlant(RequireTable(reader, "arm", *arm), reader.Dotted("arm"), reader.file(),
                         scenario.plant);
  }
  reader.RejectUnknownKeys();
  return spec;
}

// The keys of [uncertainty] that say how arms are drawn: distribution, samples, seed.
void ReadDrawKeys(TableReader& reader, UncertaintySpec* out) {
  UncertaintySpec& spec = *out;
  spec.distribution = ReadWord<Distribution>(
      reader, "distribution",
      {{"uniform", Distribution::kUniform}, {"normal", Distribution::kNormal}},
      Distribution::kUniform);
  if (auto v = reader.Integer("samples", 1, 1000000)) spec.samples = static_cast<int>(*v);
  if (auto v = reader.Integer("seed", 0, kMaxScenarioSeed)) {
    spec.seed = static_cast<std::uint64_t>(*v);
  }
}

// The uncertain parameters of a [robot]'s arm, each read from its link or joint table.
void ReadRobotLinkParameters(TableReader& reader, const model::SerialChain& chain,
                             UncertaintySpec* spec) {
  std::vector<UncertainParameter> damping;
  for (int k = 1; k <= chain.dof(); ++k) {
    const model::ChainJoint& joint = chain.joints[static_cast<size_t>(k - 1)];
    if (const std::string key = fmt::format("link{}", k); reader.Get(key) != nullptr) {
      TableReader link(RequireTable(reader, key, *reader.Get(key)), reader.Dotted(key),
                       reader.file());
      if (link.Get("mass") != nullptr) {
        spec->parameters.push_back(
            ReadUncertainInterval(link, "mass", key + ".mass", joint.inertia.mass,
                                  {std::nullopt, 1.0, WithinRule(1e-6, 1e6, "kg")}));
        spec->parameters.back().index = k;
      }
      if (link.Get("com") != nullptr) {
        const double distance = joint.inertia.com.norm();
        if (!(distance > 1e-9)) {
          link.Fail("com", fmt::format("link {}'s centre of mass is at its frame's origin: no "
                                       "direction to move it along",
                                       k));
        }
        spec->parameters.push_back(ReadUncertainInterval(
            link, "com", key + ".com", distance, {std::nullopt, 1.0, WithinRule(0.0, 1e3, "m")}));
        spec->parameters.back().index = k;
      }
      link.RejectUnknownKeys();
    }
    if (const std::string key = fmt::format("joint{}", k); reader.Get(key) != nullptr) {
      TableReader table(RequireTable(reader, key, *reader.Get(key)), reader.Dotted(key),
                        reader.file());
      if (table.Get("damping") != nullptr) {
        std::optional<std::string> no_rel;
        if (joint.damping == 0.0) {
          no_rel = fmt::format("joint {}'s damping is nominally 0: give min and max", k);
        }
        damping.push_back(ReadUncertainInterval(table, "damping", key + ".damping", joint.damping,
                                                {no_rel, 1.0, WithinRule(0.0, 1e6, "N m s/rad")}));
        damping.back().index = k;
      }
      table.RejectUnknownKeys();
    }
  }
  for (UncertainParameter& p : damping) spec->parameters.push_back(std::move(p));
}

// The [uncertainty] table of a [robot] scenario: the links' masses and centres of mass, the
// joints' damping, a payload at the tip.
UncertaintySpec ReadRobotUncertainty(TableReader& reader, const toml::table& table,
                                     const model::SerialChain& chain) {
  // A key no arm of n joints has, named with what it may be instead.
  for (const auto& [key, node] : table) {
    const std::string_view k = key.str();
    int index = 0;
    bool known = k == "payload" || k == "distribution" || k == "samples" || k == "seed";
    for (const std::string_view prefix : {"link", "joint"}) {
      if (!k.starts_with(prefix) || k.size() == prefix.size() || k.size() > prefix.size() + 2) {
        continue;
      }
      const std::string_view digits = k.substr(prefix.size());
      if (digits[0] != '0' &&
          std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        index = std::stoi(std::string(digits));
        known = index >= 1 && index <= chain.dof();
      }
    }
    if (!known && k.find('.') != std::string_view::npos) {
      reader.Fail(k,
                  "one quoted key with a dot in its name: write the key unquoted "
                  "(link2.mass = { ... }) or as a table ([uncertainty.link2] mass = { ... })");
    }
    if (!known) {
      reader.Fail(k, fmt::format("not a parameter of this arm: a [robot]'s are link1..link{0} "
                                 "(mass, com), joint1..joint{0} (damping) and payload",
                                 chain.dof()));
    }
  }
  UncertaintySpec spec;
  ReadRobotLinkParameters(reader, chain, &spec);
  if (reader.Get("payload") != nullptr) spec.parameters.push_back(ReadPayloadInterval(reader));
  ReadDrawKeys(reader, &spec);
  reader.RejectUnknownKeys();
  return spec;
}

// The [uncertainty] table.
UncertaintySpec ReadUncertainty(TableReader& reader, const model::ArmParameters& plant) {
  UncertaintySpec spec;
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    if (reader.Get(field.name) != nullptr) {
      spec.parameters.push_back(ReadUncertainParameter(reader, field, plant.*field.member));
    }
  }
  const model::BaseParameters nominal_base = model::BaseOf(plant);
  for (size_t i = 0; i < BaseUncertaintyFields().size(); ++i) {
    const model::ParameterField& field = BaseUncertaintyFields()[i];
    if (reader.Get(field.name) != nullptr) {
      spec.parameters.push_back(
          ReadUncertainParameter(reader, field, nominal_base(static_cast<int>(i))));
    }
  }
  if (reader.Get("payload") != nullptr) {
    spec.parameters.push_back(ReadPayloadInterval(reader));
  }
  ReadDrawKeys(reader, &spec);
  reader.RejectUnknownKeys();
  RequireRealisableBaseBox(reader, spec, plant);
  return spec;
}

}  // namespace

sim::Sampling DefaultIdentificationSampling() {
  sim::Sampling sampling;
  sampling.sample_time = 1e-3;
  sampling.sensor.q_resolution = 2.0 * std::numbers::pi / 65536.0;
  sampling.sensor.velocity = sim::VelocitySource::kDifference;
  return sampling;
}

std::optional<Eigen::VectorXd> TorqueLimitOf(const SimulationSpec& spec) {
  if (spec.joint_torque_limit) return spec.joint_torque_limit;
  if (spec.options.torque_limit) return Eigen::VectorXd(*spec.options.torque_limit);
  return std::nullopt;
}

const MpcSpec* PlanningSpec(const ControllerSpec& controller) {
  return std::visit(
      [](const auto& kind) -> const MpcSpec* {
        if constexpr (std::is_base_of_v<MpcSpec, std::decay_t<decltype(kind)>>) {
          return &kind;
        } else {
          return nullptr;
        }
      },
      controller.kind);
}

bool SameLimit(const std::optional<Eigen::VectorXd>& a, const std::optional<Eigen::VectorXd>& b) {
  return a.has_value() == b.has_value() && (!a || (a->size() == b->size() && *a == *b));
}

std::string TorqueLimitText(const std::optional<Eigen::VectorXd>& limit) {
  if (!limit) return "none";
  std::vector<std::string> entries;
  for (const double v : *limit) entries.push_back(std::isinf(v) ? "none" : fmt::format("{}", v));
  return fmt::format("[{}] N m", fmt::join(entries, ", "));
}

const char* PlannedLimitSource(const Scenario& scenario) {
  return scenario.robot ? "the robot file's efforts" : "[actuators]'s torque limit";
}

const model::ArmParameters& PlantOf(const Scenario& scenario, const SimulationSpec& spec) {
  return spec.arm ? *spec.arm : scenario.plant;
}

const char* ToString(Distribution distribution) {
  return distribution == Distribution::kNormal ? "normal" : "uniform";
}

namespace {

// A robust PDC is designed on the [uncertainty] box: it needs one, narrow enough to bound the
// inverse mass matrix. A sliding-mode law without eta derives it from the table.
void RequireUncertaintyOfDesigns(const Scenario& s) {
  for (const ControllerSpec& c : s.controllers) {
    const auto* smc = std::get_if<SlidingModeSpec>(&c.kind);
    if (smc != nullptr && smc->derived_eta && !s.uncertainty) {
      throw ScenarioError(s.source, c.line, "eta",
                          fmt::format("controller '{}': required without an [uncertainty] table "
                                      "(from one, eta is derived when omitted)",
                                      c.name));
    }
  }
  for (const ControllerSpec& c : s.controllers) {
    const auto* ts = std::get_if<TsPdcSpec>(&c.kind);
    if (ts == nullptr || !ts->robust) continue;
    if (!s.uncertainty) {
      throw ScenarioError(s.source, c.line, "robust",
                          fmt::format("controller '{}': needs an [uncertainty] table", c.name));
    }
    try {
      fuzzy::UncertainArmModel(RangesOf(s.plant, *s.uncertainty), ts->ts.box,
                               fuzzy::GravityCompensation::kNominal);
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(s.source, c.line, "robust",
                          fmt::format("controller '{}': {}", c.name, e.what()));
    }
  }
}

}  // namespace

fuzzy::ArmRanges RangesOf(const model::ArmParameters& nominal, const UncertaintySpec& spec) {
  // A box of base parameters (d1, d2 among them when they vary).
  const auto base_index = [](std::string_view name) {
    for (int i = 0; i < model::kBaseParameterCount; ++i) {
      if (model::BaseParameterInfos()[static_cast<size_t>(i)].name == name) return i;
    }
    return -1;
  };
  bool by_base = false;
  for (const UncertainParameter& p : spec.parameters) {
    const int i = base_index(p.name);
    by_base = by_base || (i >= 0 && i < 5);
  }
  if (by_base) {
    model::BaseParameters lowest = model::BaseOf(nominal), highest = lowest;
    for (const UncertainParameter& p : spec.parameters) {
      const int i = base_index(p.name);
      if (i < 0) continue;
      lowest(i) = p.min;
      highest(i) = p.max;
    }
    return fuzzy::ArmRanges::FromBase(nominal, lowest, highest);
  }
  model::ArmParameters lowest = nominal, highest = nominal;
  fuzzy::Interval payload;
  for (const UncertainParameter& p : spec.parameters) {
    if (p.name == "payload") {
      payload = {p.min, p.max};
      continue;
    }
    for (const model::ParameterField& field : model::ArmParameterFields()) {
      if (field.name == p.name) {
        lowest.*field.member = p.min;
        highest.*field.member = p.max;
      }
    }
  }
  return fuzzy::ArmRanges::Between(nominal, lowest, highest, payload);
}

Scenario ParseScenario(std::string_view text, std::string_view source_name) {
  const std::string file(source_name);
  if (text.size() > kMaxScenarioBytes) {
    throw ScenarioError(file, 0, "",
                        fmt::format("larger than {} bytes: not a scenario", kMaxScenarioBytes));
  }
  if (auto why = internal::CheckStructure(text, kMaxKeyParts, kMaxNesting)) {
    throw ScenarioError(file, why->first, "", why->second);
  }
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(file, static_cast<int>(e.source().begin.line), "",
                        fmt::format("TOML syntax error: {}", e.description()));
  }

  Scenario scenario;
  scenario.source = file;
  TableReader reader(root, "", file);
  if (auto name = reader.String("name")) {
    if (name->empty()) reader.Fail("name", "must not be empty");
    scenario.name = *name;
  }
  if (auto description = reader.String("description")) scenario.description = *description;
  if (const toml::node* robot = reader.Get("robot")) {
    TableReader robot_reader(RequireTable(reader, "robot", *robot), "robot", file);
    scenario.robot = ReadRobot(robot_reader);
    scenario.robot->line = static_cast<int>(robot->source().begin.line);
    // What is made for the 2-link arm only, by its mathematics or not yet on n joints.
    reader.Forbid("plant", "a [robot] scenario: its arm is the robot's file");
    reader.Forbid("actuators",
                  "a [robot] scenario: its motors are the file's <limit effort> (a run's "
                  "torque_limit overrides them)");
    reader.Forbid("sweep", "a [robot] scenario: the sweep is of TS-fuzzy designs, 2-link only");
    reader.Forbid("roa", "a [robot] scenario yet (a study of the 2-link [plant] for now)");
  }
  if (const toml::node* plant = reader.Get("plant")) {
    scenario.plant = ReadPlant(RequireTable(reader, "plant", *plant), "plant", file, {});
  }
  if (const toml::node* a = reader.Get("actuators")) {
    TableReader a_reader(RequireTable(reader, "actuators", *a), "actuators", file);
    scenario.actuators = ReadActuators(a_reader);
    scenario.actuators->line = static_cast<int>(a->source().begin.line);
  }
  scenario.controllers = ReadSpecs<ControllerSpec>(reader, "controller", scenario);
  scenario.observers = ReadSpecs<ObserverSpec>(reader, "observer", scenario);
  scenario.simulations = ReadSimulations(reader, scenario);
  if (const toml::node* sweep = reader.Get("sweep")) {
    TableReader sweep_reader(RequireTable(reader, "sweep", *sweep), "sweep", file);
    scenario.sweep = ReadSweep(sweep_reader, scenario);
    scenario.sweep->line = static_cast<int>(sweep->source().begin.line);
  }
  if (const toml::node* roa = reader.Get("roa")) {
    TableReader roa_reader(RequireTable(reader, "roa", *roa), "roa", file);
    scenario.roa = ReadRoa(roa_reader);
    scenario.roa->line = static_cast<int>(roa->source().begin.line);
  }
  if (const toml::node* u = reader.Get("uncertainty")) {
    const toml::table& table = RequireTable(reader, "uncertainty", *u);
    TableReader u_reader(table, "uncertainty", file);
    scenario.uncertainty = scenario.robot
                               ? ReadRobotUncertainty(u_reader, table, scenario.robot->chain)
                               : ReadUncertainty(u_reader, scenario.plant);
    scenario.uncertainty->line = static_cast<int>(u->source().begin.line);
    if (scenario.uncertainty->parameters.empty()) {
      reader.Fail("uncertainty", scenario.robot ? "names no parameter: give at least one of "
                                                  "linkK.mass, linkK.com, jointK.damping, payload"
                                                : "names no parameter: give at least one [plant] "
                                                  "key or payload");
    }
  }
  if (const toml::node* id = reader.Get("identification")) {
    TableReader id_reader(RequireTable(reader, "identification", *id), "identification", file);
    scenario.identification = ReadIdentification(id_reader, scenario);
    scenario.identification->line = static_cast<int>(id->source().begin.line);
  }
  if (const toml::node* c = reader.Get("comparison")) {
    TableReader c_reader(RequireTable(reader, "comparison", *c), "comparison", file);
    scenario.comparison = ReadComparison(c_reader, scenario);
    scenario.comparison->line = static_cast<int>(c->source().begin.line);
  }
  RequireUncertaintyOfDesigns(scenario);
  reader.RejectUnknownKeys();
  return scenario;
}

std::optional<Eigen::VectorXd> RobotSpec::efforts() const {
  Eigen::VectorXd out(dof());
  bool any = false;
  for (int i = 0; i < dof(); ++i) {
    const std::optional<double> effort = chain.joints[static_cast<size_t>(i)].limits.effort;
    out(i) = effort.value_or(std::numeric_limits<double>::infinity());
    any = any || effort.has_value();
  }
  if (!any) return std::nullopt;
  return out;
}

void RequireTwoLinkArm(const Scenario& scenario, std::string_view what) {
  if (!scenario.robot) return;
  throw std::invalid_argument(
      fmt::format("{}: made for the 2-link [plant] only for now; {} names a [robot] of {} joints "
                  "(its designs and runs are armctl design and simulate)",
                  what, scenario.source, scenario.joints()));
}

Scenario LoadScenarioFile(const std::filesystem::path& path) {
  return ParseScenario(ReadScenarioFile(path), path.string());
}

std::string ReadScenarioFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  // Opened first, then inspected: what is read is what was checked. Only regular files of a
  // bounded size (a folder, /dev/zero or a FIFO is not a scenario).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    throw ScenarioError(file, 0, "", fmt::format("cannot open it ({})", std::strerror(errno)));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    throw ScenarioError(file, 0, "", fmt::format("cannot inspect it ({})", std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) {
    throw ScenarioError(file, 0, "",
                        S_ISDIR(st.st_mode) ? "is a folder, not a scenario file"
                                            : "is not a regular file (a device, FIFO or socket)");
  }
  if (static_cast<uintmax_t>(st.st_size) > kMaxScenarioBytes) {
    throw ScenarioError(
        file, 0, "",
        fmt::format("is {} bytes; a scenario is at most {} bytes", st.st_size, kMaxScenarioBytes));
  }
  std::string text(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      throw ScenarioError(file, 0, "", fmt::format("cannot read it ({})", std::strerror(errno)));
    }
    if (n == 0) break;  // shrank while read
    done += static_cast<size_t>(n);
  }
  text.resize(done);
  return text;
}

std::map<std::string, bool> KeysRead(std::string_view text, std::string_view source_name) {
  internal::KeyRecorder recorder;
  (void)ParseScenario(text, source_name);
  return std::move(recorder.keys);
}

Scenario ThesisScenario() { return ParseScenario(ThesisScenarioText(), kThesisSourceName); }

const ControllerSpec* Scenario::FindController(std::string_view wanted) const {
  for (const ControllerSpec& spec : controllers) {
    if (spec.name == wanted) return &spec;
  }
  return nullptr;
}

const SimulationSpec* Scenario::FindSimulation(std::string_view wanted) const {
  for (const SimulationSpec& spec : simulations) {
    if (spec.name == wanted) return &spec;
  }
  return nullptr;
}

const ObserverSpec* Scenario::FindObserver(std::string_view wanted) const {
  for (const ObserverSpec& spec : observers) {
    if (spec.name == wanted) return &spec;
  }
  return nullptr;
}

const char* ToString(PlantKind kind) {
  switch (kind) {
    case PlantKind::kLinear:
      return "linear";
    case PlantKind::kNonlinear:
      return "nonlinear";
    case PlantKind::kMujoco:
      return "mujoco";
  }
  return "?";
}

namespace {

// The rules of a spec's kind in its role.
template <typename Variant>
kinds::KindRules RulesOf(const Variant& kind, kinds::Role role) {
  return std::visit(
      [role](const auto& k) { return kinds::Rules(kinds::Tag<std::decay_t<decltype(k)>>{}, role); },
      kind);
}

}  // namespace

// The kinds' type strings are literals (strategies/<kind>/scenario.cpp): data() ends in '\0'.
const char* ControllerSpec::type() const {
  return RulesOf(kind, kinds::Role::kController).type.data();
}

bool ControllerSpec::designed_on_any_arm() const {
  return RulesOf(kind, kinds::Role::kController).any_arm;
}

const char* ObserverSpec::type() const { return RulesOf(kind, kinds::Role::kObserver).type.data(); }

bool ObserverSpec::designed_on_any_arm() const {
  return RulesOf(kind, kinds::Role::kObserver).any_arm;
}

}  // namespace armctl::scenario
