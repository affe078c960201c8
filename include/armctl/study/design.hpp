#pragma once

// Designs every controller and observer of a scenario (thesis sections 3.2-3.5, 4.3-4.5). Each
// result mirrors its spec: the variant alternative of a result is the algorithm that made it,
// with that algorithm's own result struct and status.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "armctl/cluster/cluster.hpp"
#include "armctl/control/computed_torque.hpp"
#include "armctl/control/lqr.hpp"
#include "armctl/control/mpc.hpp"
#include "armctl/control/nmpc.hpp"
#include "armctl/control/observer_design.hpp"
#include "armctl/control/pd_gravity.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/control/sliding_mode.hpp"
#include "armctl/control/slotine_li.hpp"
#include "armctl/control/tracking_law.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/ident/chain_base_parameters.hpp"
#include "armctl/linear/linearization.hpp"
#include "armctl/model/chain_dynamics.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/study/brief_report.hpp"

namespace armctl::study {

/// The status of a design, as the algorithm that made it reports it.
using DesignStatus =
    std::variant<control::LqrStatus, control::PlacementStatus, lmi::LmiStatus,
                 control::PdGravityStatus, control::TrackingLawStatus, control::MpcStatus>;

/// True for LqrStatus::kSuccess, PlacementStatus::kSuccess and LmiStatus::kFeasible.
bool Succeeded(const DesignStatus& status);
const char* ToString(const DesignStatus& status);

/// A TS-fuzzy design: its model and the LMI design on it.
struct FuzzyDesignOn {
  std::shared_ptr<const fuzzy::TsModel> ts_model;
  fuzzy::FuzzyDesign fuzzy;
};

/// A PD-plus-gravity design and the arm whose gravity it compensates.
struct PdGravityDesignOn {
  model::ArmParameters arm;
  control::PdGravityResult pd;
};

/// What every model-based tracking design (computed-torque, sliding-mode, adaptive, passivity)
/// has: the [robot]'s chain its law is built on, the check of its gains, its regulation target
/// and the law's linearisation there.
struct TrackingDesignOn {
  model::SerialChain arm;
  control::TrackingLawStatus status = control::TrackingLawStatus::kInvalidGains;
  std::string message;     ///< empty on success
  Eigen::VectorXd target;  ///< q*, rad (n)
  /// K = -du/dx at (q*, 0) with the desired motion (q*, 0, 0) (control::LinearisedGain), n x 2n.
  Eigen::MatrixXd linearised_K;
  /// The poles of the chain's linearisation at q* under the law's linearisation, its own state
  /// (m entries: an integral, estimates) included: eig([A - B K, -B Kw; Wx, Ww]), 2n + m.
  Eigen::VectorXcd closed_loop_poles;
  Eigen::Index law_states = 0;  ///< m, the size of the law's own state
};
struct ComputedTorqueDesignOn {
  control::ComputedTorqueGains gains;
  TrackingDesignOn on;
};
struct SlidingModeDesignOn {
  control::SlidingModeGains gains;
  std::optional<control::SwitchingGainDesign> derived;  ///< where eta came from [uncertainty]
  TrackingDesignOn on;
};
struct AdaptiveDesignOn {
  control::AdaptiveGains gains;
  ident::ChainBaseParameters base;  ///< what theta estimates
  TrackingDesignOn on;
};
struct PassivityDesignOn {
  control::PassivityGains gains;
  TrackingDesignOn on;
};
/// pd-gravity on a [robot]'s chain (control/chain_pd_gravity.hpp), the tracking kinds' frame.
struct ChainPdGravityDesignOn {
  control::ChainPdGains gains;
  TrackingDesignOn on;
};

// The laws a controller runs: what a closed loop, an export or a certificate is built from.
// Each kind's design offers one (ControllerDesign::law); a consumer visits the variant with
// one case per law (armctl/overloaded.hpp), so a new law it does not handle does not compile.

/// u = u0 - K (x - x0): linear state feedback about the operating point (lqr, place).
struct AffineLaw {
  const Eigen::MatrixXd* K = nullptr;  ///< n x 2n (2 x 4 on the 2-link arm)
  Eigen::VectorXd x0;                  ///< 2n
  Eigen::VectorXd u0;                  ///< n
};

/// u = G(q) - Kp (q - q*) - Kd dq on `arm` (pd-gravity).
struct PdGravityLaw {
  const PdGravityDesignOn* design = nullptr;
};

/// u = G(q) - sum h_i(x) F_i x: a polytopic gain set on a TS model (ts-pdc).
struct PdcLaw {
  const FuzzyDesignOn* design = nullptr;
};

/// A model-based tracking law on a [robot] (control/tracking_law.hpp): `make` builds a run's own
/// law (its working memory its own) on the design's chain.
struct TrackingLawOf {
  std::function<std::unique_ptr<control::TrackingLaw>()> make;
};
/// One quadratic program per sample under the torque limits: a digital law with a state of its
/// own (its warm start, its trajectory), run at its design's period only. One of the two is set:
/// a linear MPC (mpc, control/mpc.hpp) or a nonlinear one (nmpc, control/nmpc.hpp).
struct MpcLaw {
  const control::MpcResult* linear = nullptr;
  const control::NmpcResult* nonlinear = nullptr;
};
using ControlLaw = std::variant<AffineLaw, PdGravityLaw, PdcLaw, TrackingLawOf, MpcLaw>;

/// The laws an observer runs.
/// xhat' = A xhat + B u + L (y - C xhat) on the linearisation (lqr, place).
struct LuenbergerLaw {
  const Eigen::MatrixXd* L = nullptr;  ///< 4 x 2
};
/// The TS-fuzzy observer with gains K_i (ts).
struct TsObserverLaw {
  const FuzzyDesignOn* design = nullptr;
};
using ObserverLaw = std::variant<LuenbergerLaw, TsObserverLaw>;

/// A designed controller of any kind (scenario::ControllerSpec::kind): its result mirrors the
/// spec, and the studies use it through the capabilities below, never by its kind.
struct ControllerDesign {
  std::string name;
  linear::ArmLinearization linearization;  ///< the model at `at` (the linear kinds' design model)
  /// The [robot]'s chain it was designed on (the model a time-varying MPC linearises along a
  /// reference); none on the 2-link [plant].
  std::optional<model::SerialChain> chain;
  using Result =
      std::variant<control::LqrResult, control::PlacementResult, FuzzyDesignOn, PdGravityDesignOn,
                   ChainPdGravityDesignOn, ComputedTorqueDesignOn, SlidingModeDesignOn,
                   AdaptiveDesignOn, PassivityDesignOn, control::MpcResult, control::NmpcResult>;
  Result result;
  /// s: a direct discrete design on the ZOH model at this period (its poles are then z-plane
  /// poles, eig(Ad - Bd K)); nullopt: continuous.
  std::optional<double> sample_time;
  /// Linear: every closed-loop pole in the open left half plane (inside the unit circle when
  /// discrete); fuzzy: certified by the LMIs (inside the box). An unstable placement is
  /// designed as asked, with a warning.
  bool stable = false;
  std::vector<std::string> warnings;
  double seconds = 0.0;  ///< wall time of the design (DesignAll), s

  DesignStatus status() const;
  bool ok() const { return Succeeded(status()); }
  const std::string& message() const;  ///< empty on success, else one line
  const char* type() const;            ///< the kind's name (scenario::ControllerSpec::type)

  // Capabilities.
  /// The law the controller runs. Only when ok().
  ControlLaw law() const;
  /// A linear gain: u = u0 - K (x - x0) + O(|x - x0|^2) about the operating point, exactly for
  /// the linear kinds, the law's linearisation for pd-gravity; 2 x 4, with eig(A - B K) (z-plane
  /// poles of a direct discrete design). nullptr when the law has none (a PDC).
  const Eigen::MatrixXd* K() const;
  const Eigen::VectorXcd* closed_loop_poles() const;
  /// The state the loop is brought to and its torque there: x0 of the linearisation, except a
  /// PDC's (its TS model is of the arm about upright: x = 0).
  Eigen::VectorXd operating_point() const;  ///< 2n entries
  /// Where the law is the certified one: a PDC's TS-model box; nullopt: everywhere.
  std::optional<model::Vector4d> validity_box() const;
  /// The law has a state of its own (a PID's integral, an adaptive law's estimates): K() is its
  /// gain on x alone, and the sampled-loop analysis of static gains does not apply.
  bool has_own_state() const;
  /// The Riccati solution of an LQR (a Lyapunov matrix of its linear loop), or nullptr.
  const Eigen::MatrixXd* riccati_P() const;
  /// A PDC's TS model and LMI design, or nullptr.
  const FuzzyDesignOn* pdc() const { return std::get_if<FuzzyDesignOn>(&result); }
};

/// A designed observer: Luenberger xhat' = A xhat + B u + L (y - C xhat) (linear kinds), or the
/// fuzzy observer.
struct ObserverDesign {
  std::string name;
  linear::ArmLinearization linearization;
  std::variant<control::ObserverDesign, FuzzyDesignOn> result;
  Eigen::VectorXcd requested_poles;                                      ///< type "place"
  fuzzy::PremiseSource premises_from = fuzzy::PremiseSource::kEstimate;  ///< type "ts"
  /// s: a direct discrete design (poles in the z-plane), in `form`; nullopt: continuous.
  std::optional<double> sample_time;
  control::DiscreteObserverForm form = control::DiscreteObserverForm::kCurrent;
  bool stable = false;  ///< the estimation error decays (every pole in the open LHP, or |z| < 1)
  std::vector<std::string> warnings;
  double seconds = 0.0;  ///< wall time of the design (DesignAll), s

  DesignStatus status() const;
  bool ok() const { return Succeeded(status()); }
  const std::string& message() const;
  const char* type() const;  ///< the kind's name (scenario::ObserverSpec::type)

  // Capabilities.
  /// The law the observer runs. Only when ok().
  ObserverLaw law() const;
  /// A Luenberger design (its gain L, error poles and Riccati P or placement data), or nullptr.
  const control::ObserverDesign* luenberger() const {
    return std::get_if<control::ObserverDesign>(&result);
  }
  /// A TS-fuzzy observer's model and LMI design, or nullptr.
  const FuzzyDesignOn* ts_observer() const { return std::get_if<FuzzyDesignOn>(&result); }
};

/// A controller designed on `plant`; a robust PDC (robust = true) on every arm of
/// `uncertainty`'s box about it. @throws std::invalid_argument for a robust spec without one.
ControllerDesign DesignController(const model::ArmParameters& plant,
                                  const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty = nullptr);
ObserverDesign DesignObserver(const model::ArmParameters& plant,
                              const scenario::ObserverSpec& spec);

/// A design on a [robot]: of a kind designed on any arm, on the chain's linearisation about
/// spec.at (linear::LinearizeChain); `uncertainty` for a sliding-mode law that derives its eta
/// from it. The scenario refuses the other kinds on a robot; given one here, a contract
/// violation (ARMCTL_DEMAND).
ControllerDesign DesignController(model::ChainDynamics& robot, const scenario::ControllerSpec& spec,
                                  const scenario::UncertaintySpec* uncertainty = nullptr);
ObserverDesign DesignObserver(model::ChainDynamics& robot, const scenario::ObserverSpec& spec);

/// The design of a scenario's spec on its arm: its [robot] where it has one, else its [plant]
/// (and [uncertainty], for a robust PDC).
ControllerDesign DesignController(const scenario::Scenario& scenario,
                                  const scenario::ControllerSpec& spec);
ObserverDesign DesignObserver(const scenario::Scenario& scenario,
                              const scenario::ObserverSpec& spec);

/// A design's brief report (study/brief_report.hpp): its kind's facts, then those of every
/// design (stable; sample_time and pole_plane, "s" or "z"; an observer's discrete form) and the
/// warnings. report/brief_report.hpp renders it.
BriefReport Brief(const ControllerDesign& d);
BriefReport Brief(const ObserverDesign& d);

/// The TS model of a fuzzy spec.
std::shared_ptr<const fuzzy::TsModel> MakeTsModel(const model::ArmParameters& plant,
                                                  const scenario::TsModelSpec& spec);

/// The LMI options of the fuzzy designs: lmilab's semantics (every LMI shifted in feasp).
lmi::LmiOptions FuzzyLmiOptions();

/// The PDC options of a "ts-pdc" spec (decay 0 when it is "max": the caller bisects).
fuzzy::PdcOptions PdcOptionsFor(const scenario::TsPdcSpec& spec);

/// The PDC design a spec asks for at its decay rate (or `decay` when given): the gain-norm
/// objective, a fixed rate, or the largest rate by bisection; discrete at `sample_time`.
/// `robust`: the uncertain polytope of a robust spec (fuzzy::PdcOptions::robust).
fuzzy::FuzzyDesign DesignPdcFor(const fuzzy::TsModel& model, const scenario::TsPdcSpec& spec,
                                std::optional<double> decay = std::nullopt,
                                std::optional<double> sample_time = std::nullopt,
                                std::shared_ptr<const fuzzy::UncertainArmModel> robust = nullptr);

/// The fuzzy observer a spec asks for (at `decay` when given; discrete at `sample_time`).
fuzzy::FuzzyDesign DesignFuzzyObserverFor(const fuzzy::TsModel& model,
                                          const scenario::TsObserverSpec& spec,
                                          std::optional<double> decay = std::nullopt,
                                          std::optional<double> sample_time = std::nullopt);

/// The period a strategy's digital parts fix, if any: the controller's when it is a discrete
/// design, else its observer's (`observer` may be null). A direct discrete design runs only at
/// its own period; the scenario keeps a pair's two periods equal.
std::optional<double> DesignPeriod(const ControllerDesign& controller,
                                   const ObserverDesign* observer);

/// Every design of the scenario, in file order, each timed (`seconds`).
struct DesignSet {
  std::vector<ControllerDesign> controllers;
  std::vector<ObserverDesign> observers;

  const ControllerDesign* FindController(std::string_view name) const;
  const ObserverDesign* FindObserver(std::string_view name) const;
};

/// With a cluster of several ranks each rank designs every size()-th of them and every rank
/// returns the whole set (cluster/cluster.hpp): each design is made once.
DesignSet DesignAll(const scenario::Scenario& scenario,
                    const cluster::Cluster& cluster = cluster::LocalCluster());

}  // namespace armctl::study
