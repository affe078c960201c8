#pragma once

// A scenario is a whole study in one TOML file: the plant, and (in later modules) the
// controllers, observers and simulations run on it. See README.md for the format.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "armctl/control/chain_pd_gravity.hpp"
#include "armctl/control/computed_torque.hpp"
#include "armctl/control/pd_gravity.hpp"
#include "armctl/control/reference.hpp"
#include "armctl/control/sliding_mode.hpp"
#include "armctl/control/slotine_li.hpp"
#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/fuzzy/uncertain_model.hpp"
#include "armctl/ident/excitation.hpp"
#include "armctl/linear/discretization.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "armctl/model/serial_chain.hpp"
#include "armctl/scenario/scenario_error.hpp"
#include "armctl/sim/chain_simulator.hpp"
#include "armctl/sim/simulator.hpp"

namespace armctl::scenario {

/// Where a simulation runs.
enum class PlantKind {
  kLinear,     ///< the linearisation at the controller's operating point
  kNonlinear,  ///< the Euler-Lagrange model (2.12)
  kMujoco,     ///< the MuJoCo multibody plant
};

/// The MuJoCo physics step a scenario or `armctl mjcf` may give [s]: below 1e-6 s a run of
/// seconds takes millions of steps, above 1e-2 s RK4 on the arm is far from the model.
inline constexpr double kMinMujocoTimestep = 1e-6;
inline constexpr double kMaxMujocoTimestep = 1e-2;

/// "linear", "nonlinear", "mujoco" (the scenario's spelling).
const char* ToString(PlantKind kind);

/// Linear-quadratic design (controller: lqr(A, B, Q, R, N); observer: by duality with C).
struct LqrSpec {
  Eigen::MatrixXd Q;                 ///< state weight, n x n symmetric PSD
  Eigen::MatrixXd R;                 ///< input (controller) or output (observer) weight, SPD
  std::optional<Eigen::MatrixXd> N;  ///< controllers only: cross weight, n x m
};

/// Linear model predictive control (type "mpc", control/mpc.hpp): a direct discrete design at
/// its sample_time on the ZOH model of the linearisation at `at`.
struct MpcSpec {
  Eigen::MatrixXd Q;  ///< state weight, 2n x 2n symmetric PSD (as an LQR's)
  Eigen::MatrixXd R;  ///< torque weight, n x n SPD
  int horizon = 20;   ///< N samples
  /// |q_i| <= b_i, |dq_i| <= b_{n+i} (rad, rad/s; 2n), soft; nullopt: none.
  std::optional<Eigen::VectorXd> state_box;
  double soft_penalty = 0.0;  ///< the price of a squared violation of the box (with it)
  /// The QP's iterations per sample (working-set changes, or Newton steps with a state box);
  /// without the key 3 per QP variable (horizon x joints), at least 50.
  int max_iterations = 50;
  /// The torque limits it plans within: [actuators]'s, on a [robot] the file's efforts (filled
  /// by the reader, not a key of its own); nullopt: none.
  std::optional<Eigen::VectorXd> torque_limit;
  /// [actuators] limits it does not plan within, which its runs apply all the same (filled by
  /// the reader): its design warns of them.
  bool rate_limit_unplanned = false;
  bool velocity_limit_unplanned = false;
};

/// Nonlinear MPC by real-time iterations (type "nmpc", control/nmpc.hpp): the same keys as
/// "mpc", on the 2-link arm's nonlinear model over the horizon.
struct NmpcSpec : MpcSpec {};

/// Pole placement (conjugate pairs, each pole at most 2 times).
struct PlaceSpec {
  Eigen::VectorXcd poles;
  /// Discrete designs: `poles` are z-plane poles (the key poles_z) rather than s-plane poles
  /// mapped by z = exp(s T).
  bool z_plane = false;
};

/// The TS model both fuzzy designs are made on.
struct TsModelSpec {
  fuzzy::TsModelKind model = fuzzy::TsModelKind::kThesis;
  model::Vector4d box{0.5, 0.5, 3.5, 3.5};  ///< |q1|, |q2| rad, |q1dot|, |q2dot| rad/s
};

/// A TS-fuzzy PDC controller by LMIs (type "ts-pdc").
struct TsPdcSpec {
  TsModelSpec ts;
  std::optional<double> decay;        ///< alpha; nullopt means "max" (bisection)
  std::optional<double> input_bound;  ///< N m, (4.31)
  std::optional<double> gain_bound;   ///< certified bound on every ||F_i||_2
  bool minimize_gain = false;         ///< gain_bound = "min": the gain-norm objective
  std::optional<model::Vector4d> x0;  ///< initial-state condition (4.29)-(4.30)
  fuzzy::PdcConditions conditions = fuzzy::PdcConditions::kThesis;
  /// robust = true: designed on every arm of the [uncertainty] box (fuzzy::PdcOptions::robust);
  /// needs model = "exact", a continuous design, the thesis's conditions and [uncertainty].
  bool robust = false;
};

/// PD plus gravity compensation (type "pd-gravity", control/pd_gravity.hpp):
/// u = G(q) - Kp (q - q*) - Kd dq, the target q* the controller's `at`. The gains are given
/// (kp and kd) or chosen from a bandwidth and damping ratio (control::PdGainsFromBandwidth).
/// On a [robot] (control/chain_pd_gravity.hpp) kp and kd are a number (every joint) or n.
struct PdGravitySpec {
  std::optional<control::PdGains> gains;  ///< kp, kd: N m/rad, N m s/rad, diagonal, > 0
  /// A [robot]'s kp and kd (n each), in place of `gains`.
  std::optional<control::ChainPdGains> chain_gains;
  double bandwidth = 0.0;  ///< rad/s, when no gains are given
  double damping = 1.0;    ///< the damping ratio, with `bandwidth`
};

// The model-based tracking kinds (issue 38, control/tracking_law.hpp), designed on a [robot]'s
// chain; their regulation target q* is the controller's `at`. Their per-joint keys are a number
// (every joint) or n numbers.

/// Computed torque (type "computed-torque", control/computed_torque.hpp): Kp and Kd (and Ki), or
/// natural_frequency and damping_ratio (control::ComputedTorqueGainsFrom).
struct ComputedTorqueSpec {
  control::ComputedTorqueGains gains;
  /// rad/s and 1, when the gains were given so (what `armctl scenario` prints back).
  std::optional<Eigen::VectorXd> natural_frequency, damping_ratio;
};

/// Sliding mode with a boundary layer (type "sliding-mode", control/sliding_mode.hpp).
struct SlidingModeSpec {
  control::SlidingModeGains gains;  ///< eta empty where it is derived
  /// Where `eta` is omitted: it is derived from [uncertainty] (control::DeriveSwitchingGain)
  /// over the joints' travel (a full turn about `at` where a revolute joint has none), the speeds
  /// within +-speed and the law's accelerations within +-acceleration.
  struct DerivedEta {
    Eigen::VectorXd speed;         ///< rad/s per joint: `speed`, or the file's velocity limits
    Eigen::VectorXd acceleration;  ///< rad/s^2 per joint: `acceleration`
  };
  std::optional<DerivedEta> derived_eta;
};

/// Slotine-Li passivity-based control (type "passivity", control/slotine_li.hpp).
struct PassivitySpec {
  control::PassivityGains gains;
};

/// Slotine-Li adaptive control (type "adaptive", control/slotine_li.hpp): gamma and theta0 one
/// per base parameter of the robot (ident::FindBaseParameters), theta0 zero by default.
struct AdaptiveSpec {
  control::AdaptiveGains gains;
  ident::ChainBaseParameters base;  ///< the robot's, found once by the reader
};

/// A TS-fuzzy observer by LMIs (type "ts").
struct TsObserverSpec {
  TsModelSpec ts;
  double decay = 0.0;  ///< alpha
  fuzzy::PremiseSource premises_from = fuzzy::PremiseSource::kEstimate;
};

/// A [[controller]] table: linear kinds are designed on the linearisation at `at` (a
/// configuration held by gravity torque), the fuzzy kind on a TS model over its box.
struct ControllerSpec {
  std::string name;
  /// rad, the linearisation configuration: 2 entries, or a [robot]'s n (zeros by default).
  Eigen::VectorXd at = Eigen::VectorXd::Zero(2);
  std::variant<LqrSpec, PlaceSpec, TsPdcSpec, PdGravitySpec, ComputedTorqueSpec, SlidingModeSpec,
               AdaptiveSpec, PassivitySpec, MpcSpec, NmpcSpec>
      kind;
  /// s: a direct discrete design at this period (ZOH model; DARE, z-plane placement, discrete
  /// LMIs); its simulations must sample at it. nullopt: a continuous design.
  std::optional<double> sample_time;
  int line = 0;  ///< where the table starts, for messages

  /// The kind's name: "lqr", "place", "ts-pdc", "pd-gravity", "computed-torque",
  /// "sliding-mode", "adaptive", "passivity", "mpc" or "nmpc".
  const char* type() const;
  /// Whether the kind is designed on any serial arm (a [robot]), not only the 2-link [plant].
  bool designed_on_any_arm() const;
};

/// An [[observer]] table.
struct ObserverSpec {
  std::string name;
  Eigen::VectorXd at = Eigen::VectorXd::Zero(2);  ///< as a controller's
  std::variant<LqrSpec, PlaceSpec, TsObserverSpec> kind;
  std::optional<double> sample_time;  ///< s: a direct discrete design, as for controllers
  /// Discrete Luenberger observers: predictor or current (the default); "ts" is predictor.
  linear::DiscreteObserverForm form = linear::DiscreteObserverForm::kCurrent;
  int line = 0;

  /// "lqr", "place" or "ts".
  const char* type() const;
  bool designed_on_any_arm() const;  ///< as a controller's
};

/// The [actuators] table: the arm's motors. Every [[simulation]] and the [sweep] run under these
/// limits unless they give their own (a number, [joint 1, joint 2] or "none"), and so does every
/// study, which runs its strategies under their simulations' limits.
struct ActuatorSpec {
  Eigen::Vector2d torque_limit = Eigen::Vector2d::Zero();  ///< N m per joint, > 0 (required)
  std::optional<Eigen::Vector2d> velocity_limit;           ///< rad/s per joint, > 0
  /// N m/s per joint, > 0: a digital controller's torque changes by at most rate T per sample.
  std::optional<Eigen::Vector2d> rate_limit;
  int line = 0;
};

/// The [robot] table (issue 37): the arm as a serial chain of n joints, read from a URDF
/// (urdf = FILE) or an MJCF model (mjcf = FILE), FILE relative to the scenario's folder; in
/// place of [plant]. Its joints' <limit effort> are the motors' torques. The kinds designed on
/// any arm (lqr and place, controllers and observers, on the linearisation at `at`) and its
/// simulations run on it; the rest stays with the 2-link [plant] for now and is refused at load
/// with that reason.
struct RobotSpec {
  std::string format;          ///< "urdf" or "mjcf": the key that named the file
  std::filesystem::path path;  ///< the file, resolved against the scenario's folder
  model::SerialChain chain;    ///< as read (its gravity replaced by `gravity` where given)
  int line = 0;

  int dof() const { return static_cast<int>(chain.joints.size()); }
  /// The motors: the file's efforts (N m, or N for a prismatic joint), +inf for a joint without
  /// one (an MJCF motor without a range: that joint unlimited); nullopt when no joint has one.
  std::optional<Eigen::VectorXd> efforts() const;
};

/// A [[simulation]] table: one closed-loop run.
struct SimulationSpec {
  std::string name;
  PlantKind plant = PlantKind::kNonlinear;
  double mujoco_timestep = 1e-4;          ///< s, the physics step of "mujoco"
  std::optional<std::string> controller;  ///< a controller's name; none: natural response
  std::optional<std::string> observer;    ///< an observer's name
  /// [q; qdot], rad and rad/s: 4 entries, or 2n on a [robot] (zeros by default).
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(4);
  Eigen::VectorXd xhat0 = Eigen::VectorXd::Zero(4);  ///< observer's initial estimate
  sim::SimulationOptions options;                    ///< t_end, integrator, limits, tolerances
  /// On a [robot]: N m (N) per joint, +inf where a joint is unlimited; its file's efforts unless
  /// the run gives torque_limit (a number, n entries each a number or "none", or "none":
  /// nullopt). options' limits are the 2-link arm's.
  std::optional<Eigen::VectorXd> joint_torque_limit;
  /// The desired motion the controller follows (reference = { type = "quintic", to, duration }
  /// or { type = "sinusoid", amplitude, frequency, offset }; the quintic starts, and the
  /// sinusoid's offset defaults to, x0's angles). nullopt: a regulation to the controller's
  /// target.
  std::optional<control::JointReference> reference;
  /// On a [robot]: disturbance = { joint, start, duration, torque } (or a list of them): a
  /// torque on a joint (1-based in the file, 0-based here) from outside the controller, a pulse
  /// or, without duration, a step. The nonlinear and linear plants.
  std::vector<sim::JointDisturbance> disturbances;
  /// On a [robot]: payload = { mass, start }: from `start` s the plant carries `mass` kg at the
  /// arm's tip (model::WithPayload); the designs keep the arm without it. The nonlinear plant.
  struct PayloadChange {
    double mass = 0.0;   ///< kg, > 0
    double start = 0.0;  ///< s, in [0, t_end]
  };
  std::optional<PayloadChange> payload;
  /// [simulation.arm]: the arm this run's plant is, where it differs from the one the designs
  /// were made for ([plant] keys and payload, the rest from [plant]). nullopt: [plant].
  std::optional<model::ArmParameters> arm;
  int line = 0;
};

/// The [sweep] table (thesis 4.6): decay rates of a fuzzy controller and observer over grids,
/// every pair simulated. Grids are [from, to, step].
struct SweepSpec {
  std::string controller;               ///< a "ts-pdc" controller, its decay replaced
  std::optional<std::string> observer;  ///< a "ts" observer, its decay replaced
  Eigen::Vector3d controller_decay{0.0, 1.0, 0.01};
  Eigen::Vector3d observer_decay{0.0, 1.0, 0.01};
  PlantKind plant = PlantKind::kNonlinear;  ///< linear or nonlinear
  model::Vector4d x0{0.5, 0.5, 0.0, 0.0};
  model::Vector4d xhat0 = model::Vector4d::Zero();
  sim::SimulationOptions options;  ///< t_end 1 s by default
  int line = 0;
};

/// The [roa] table: where regions of attraction are certified and sampled (armctl roa).
struct RoaSpec {
  /// Half-widths [q1, q2, dq1, dq2] of the box about each design's operating point (rad,
  /// rad/s): the random initial states and the (q1, q2) grid lie in it, and every certified set
  /// inside it (a TS-PDC's also inside its model's box, where its TS model holds).
  model::Vector4d box{0.5, 0.5, 3.5, 3.5};
  int line = 0;
};

/// One uncertain parameter of [uncertainty]: a [plant] key, or "payload" (a point mass in kg at
/// the tip of link 2, model::WithPayload; nominally none). On a [robot]: "linkK.mass" (kg, the
/// link's inertia scaled with it), "linkK.com" (m: its centre of mass's distance from the joint
/// frame's origin, moved along the nominal direction), "jointK.damping" (N m s/rad), "payload"
/// (at the arm's tip, model::TipPoint).
struct UncertainParameter {
  std::string name;
  double min = 0.0, max = 0.0;  ///< the interval; `rel` gives nominal * (1 -+ rel)
  int index = 0;                ///< on a [robot]: K of linkK.* and jointK.* (1-based); else 0
};

enum class Distribution {
  kUniform,  ///< uniform on [min, max]
  kNormal,   ///< mean (min + max) / 2, sigma (max - min) / 6, truncated to [min, max]
};

/// "uniform", "normal".
const char* ToString(Distribution distribution);

/// The [uncertainty] table: the arms a robustness study samples (armctl robustness).
struct UncertaintySpec {
  /// In the order of [plant]'s keys (model::ArmParameterFields), then payload; on a [robot]
  /// by link (mass, com), then by joint (damping), then payload.
  std::vector<UncertainParameter> parameters;
  Distribution distribution = Distribution::kUniform;
  int samples = 1000;
  std::uint64_t seed = 1;
  int line = 0;
};

/// The digital controller of an identification run by default: 1 ms, 16-bit encoders
/// (2 pi / 65536 rad), velocities by difference.
sim::Sampling DefaultIdentificationSampling();

/// The [identification] table: identification in the loop (armctl identify --validate, and the
/// report's identification section). An excitation trajectory (ident::DesignExcitation on
/// [plant]) is followed on the true arm's plant by a computed-torque tracking controller that
/// runs as a digital controller (sampled, quantised and noisy encoders); its recorded angles
/// and torques are identified, the estimate compared with the true arm, and every
/// [[simulation]] run on the true arm with the designs made on [plant] and on the identified
/// arm.
struct IdentificationSpec {
  /// [identification.arm]: the true arm ([plant] keys or base parameters, the rest from
  /// [plant]); nullopt: [plant] itself.
  std::optional<model::ArmParameters> arm;
  PlantKind plant = PlantKind::kMujoco;  ///< "mujoco" or "nonlinear"
  double mujoco_timestep = 1e-4;         ///< s, the physics step (the RK4 step of "nonlinear")
  ident::ExcitationLimits limits;        ///< limits = { q1 = [lo, hi], dq1 = v, u1 = t, ... }
  double duration = 10.0;                ///< s, one period of the excitation
  int harmonics = 5;
  int periods = 1;         ///< the reference is followed this many times (more data)
  int starts = 4;          ///< the excitation search's Nelder-Mead starts
  int evaluations = 3000;  ///< and its evaluations per start, at most
  /// sample_time (1 ms) and [identification.sensor]: by default 16-bit encoders, no other
  /// noise, velocities by difference.
  sim::Sampling sampling = DefaultIdentificationSampling();
  double tracking_bandwidth = 20.0;  ///< rad/s, of the tracking loop's error dynamics
  int line = 0;
};

/// The largest weight of [comparison]'s weights (they are relative: only their ratios count).
inline constexpr double kMaxComparisonWeight = 1e6;

/// The axes a [comparison] may constrain or rank by: the keys of the comparison's axes
/// (report/verdict.hpp), in the order the report lists them.
inline constexpr std::array<std::string_view, 12> kComparisonAxes = {
    "settling_time",     "iae",
    "peak_torque",       "control_energy",
    "certified_volume",  "measured_fraction",
    "success_rate",      "p95_settling",
    "max_sample_period", "tracking_rms",
    "tracking_peak",     "disturbed_tracking"};

/// The [comparison] table: what the report's recommendation asks of a strategy, and how it
/// ranks the ones that qualify. Every key is optional; without the table (or without priority
/// and weights) the report states the defaults it used (report::DefaultComparison).
struct ComparisonSpec {
  /// Hard constraints. N m per joint (2 entries, or n on a [robot]): the largest |u_i| of the
  /// common runs at most this.
  std::optional<Eigen::VectorXd> peak_torque;
  /// s: the period the controller board runs at; a continuous design's T* must reach it, a
  /// direct discrete design must be designed at a whole multiple of it and stable there.
  std::optional<double> sample_time;
  std::optional<double> min_success_rate;     ///< %, over [uncertainty]: needs that table
  std::optional<double> min_region_fraction;  ///< %, of the sampled initial states that converge
  /// The ranking, one of: axis keys (kComparisonAxes), most important first. Each one keeps the
  /// strategies within `tolerance` (relative) of the best on it; the best on the last wins.
  std::vector<std::string> priority;
  /// Or weights per axis key (>= 0, one > 0): the lowest sum of weight x value relative to the
  /// best wins (best / value where higher is better).
  std::vector<std::pair<std::string, double>> weights;
  double tolerance = 0.1;  ///< in [0, 1)
  int line = 0;
};

struct Scenario;

/// The ranges of the dynamics' constants over the [uncertainty] box about `nominal` (the arm
/// with every parameter at its minimum, and at its maximum, and the payload interval).
fuzzy::ArmRanges RangesOf(const model::ArmParameters& nominal, const UncertaintySpec& spec);

/// The arm a simulation's plant is: its own [simulation.arm], else [plant].
const model::ArmParameters& PlantOf(const Scenario& scenario, const SimulationSpec& spec);

/// The torque limit a run has, N m per joint: a [robot] run's joint_torque_limit, else the
/// 2-link simulator's options.torque_limit; nullopt: unlimited.
std::optional<Eigen::VectorXd> TorqueLimitOf(const SimulationSpec& spec);

/// The MPC keys of an "mpc" or "nmpc" controller (a controller that plans within its torque
/// limits), else null.
const MpcSpec* PlanningSpec(const ControllerSpec& controller);

/// Whether two torque limits are the same (both none, or equal entry by entry).
bool SameLimit(const std::optional<Eigen::VectorXd>& a, const std::optional<Eigen::VectorXd>& b);

/// "[a, b] N m", or "none": a torque limit in words.
std::string TorqueLimitText(const std::optional<Eigen::VectorXd>& limit);

/// Where an MPC's torque limits come from, in words: "[actuators]'s torque limit", or on a [robot]
/// "the robot file's efforts".
const char* PlannedLimitSource(const Scenario& scenario);

struct Scenario {
  std::string name = "unnamed";                      ///< short identifier, used in reports
  std::string description;                           ///< free text
  model::ArmParameters plant;                        ///< the [plant] table, defaults from Table 2.2
  std::optional<RobotSpec> robot;                    ///< the [robot] table, in place of [plant]
  std::vector<ControllerSpec> controllers;           ///< [[controller]] tables, in file order
  std::vector<ObserverSpec> observers;               ///< [[observer]] tables, in file order
  std::vector<SimulationSpec> simulations;           ///< [[simulation]] tables, in file order
  std::optional<ActuatorSpec> actuators;             ///< the [actuators] table
  std::optional<SweepSpec> sweep;                    ///< the [sweep] table
  std::optional<RoaSpec> roa;                        ///< the [roa] table
  std::optional<UncertaintySpec> uncertainty;        ///< the [uncertainty] table
  std::optional<IdentificationSpec> identification;  ///< the [identification] table
  std::optional<ComparisonSpec> comparison;          ///< the [comparison] table
  std::string source;                                ///< where it was read from, for messages

  /// The arm's joints: the [robot]'s, or the 2-link [plant]'s 2.
  int joints() const { return robot ? robot->dof() : 2; }

  /// The controller or observer called `name`, or nullptr.
  const ControllerSpec* FindController(std::string_view name) const;
  const ObserverSpec* FindObserver(std::string_view name) const;
  const SimulationSpec* FindSimulation(std::string_view name) const;
};

/// Refuses a [robot] scenario for what is made for the 2-link [plant] only (`what`: "regions of
/// attraction"). @throws std::invalid_argument naming it, the scenario and its arm.
void RequireTwoLinkArm(const Scenario& scenario, std::string_view what);

/// Bounds on scenario text, checked before it is parsed: a scenario is a small file.
inline constexpr size_t kMaxScenarioBytes = 1 << 20;  ///< 1 MiB
inline constexpr int kMaxKeyParts = 16;               ///< parts of a dotted key or table header
inline constexpr int kMaxNesting = 32;                ///< depth of nested arrays and tables

/// Parses scenario text. `source_name` is used in error messages.
/// @throws ScenarioError naming file, line, key and reason for any bad input: TOML syntax,
///         unknown keys, wrong types, non-finite numbers, out-of-range parameters.
Scenario ParseScenario(std::string_view text, std::string_view source_name);

/// Reads and parses a scenario file: a regular file of at most kMaxScenarioBytes.
/// @throws ScenarioError, also when it cannot be read or is a folder, device or FIFO.
Scenario LoadScenarioFile(const std::filesystem::path& path);

/// The text of a scenario file, read as LoadScenarioFile reads it (ParseScenario(text,
/// path.string()) then loads it): rank 0 of a distributed study reads, the others parse.
/// @throws ScenarioError when it cannot be read or is not a regular file of a bounded size.
std::string ReadScenarioFile(const std::filesystem::path& path);

/// The thesis scenario (scenarios/thesis.toml) as compiled into the library.
std::string_view ThesisScenarioText();

/// ParseScenario(ThesisScenarioText(), ...).
Scenario ThesisScenario();

/// The loader's vocabulary as it reads `text`: every key it looked for, as a dotted path
/// without array indices ("controller.kp", "simulation.sensor.noise_std"), true where `text`
/// gives it. docs/scenario-reference.md is checked against it (tests/scenario).
/// @throws ScenarioError as ParseScenario.
std::map<std::string, bool> KeysRead(std::string_view text, std::string_view source_name);

/// The resolved scenario, every default filled in, as TOML that ParseScenario reads back to
/// the same study.
std::string ToToml(const Scenario& scenario);

}  // namespace armctl::scenario
