#pragma once

// The strategy kinds in the study layer, one folder each (src/strategies/<kind>/study.cpp):
// lqr, place, ts_pdc (with the "ts" observer) and pd_gravity, with what lqr and place share in
// linear/. A kind's study.cpp holds its design (from its scenario spec), what the design offers
// the studies (its capabilities) and the blocks it puts in a closed loop. design.cpp and
// closed_loop.cpp reach each kind through one visit over the spec or result variant that calls
// the kind's overload, so a kind added to a variant without its functions here does not
// compile. docs/adding-a-strategy.md walks through adding one.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armctl/model/arm_parameters.hpp"
#include "armctl/scenario/scenario.hpp"
#include "armctl/sim/controller.hpp"
#include "armctl/sim/observer.hpp"
#include "armctl/study/brief_report.hpp"
#include "armctl/study/design.hpp"

namespace armctl::study::kinds {

/// What a controller design offers (the capabilities of ControllerDesign, one struct per
/// kind's result).
struct ControllerCapabilities {
  DesignStatus status;
  const std::string* message = nullptr;
  const char* type = "";
  ControlLaw law;
  const Eigen::MatrixXd* K = nullptr;  ///< a linear gain about the operating point
  const Eigen::VectorXcd* poles = nullptr;
  Eigen::VectorXd operating_point = Eigen::VectorXd::Zero(4);  ///< 2n
  std::optional<model::Vector4d> validity_box;
  const Eigen::MatrixXd* riccati_P = nullptr;
  bool own_state = false;  ///< the law has a state of its own (an integral, estimates)
};

/// What an observer design offers.
struct ObserverCapabilities {
  DesignStatus status;
  const std::string* message = nullptr;
  const char* type = "";
  ObserverLaw law;
};

/// What every kind's design starts from: the arm, the spec and the [uncertainty] table (a
/// robust design's), and the design with its name, linearisation and period filled in.
struct DesignInput {
  const model::ArmParameters& plant;
  const scenario::UncertaintySpec* uncertainty = nullptr;
  const model::SerialChain* robot = nullptr;  ///< the [robot]'s chain, on a robot
};

// ---- shared by the linear kinds (linear/study.cpp) --------------------------------------------

/// The model a linear kind is designed on: the linearisation, or its ZOH discretisation.
struct DesignModel {
  Eigen::MatrixXd A, B, C;
  std::optional<double> sample_time;
};
DesignModel ModelFor(const linear::StateSpace& sys, std::optional<double> sample_time);

/// A successful design's poles judged: *stable when every pole is in the open left half plane
/// (inside the unit circle when `discrete`), and a warning appended when some are not (a
/// placement does what it is asked).
void JudgePoles(const Eigen::VectorXcd& poles, bool observer, bool discrete, bool* stable,
                std::vector<std::string>* warnings);

/// A Luenberger observer (either linear kind) into its design: the dual design's warnings, its
/// error poles judged when it succeeded, and the result.
ObserverDesign WithLuenberger(ObserverDesign d, control::ObserverDesign r);

/// What a linear controller offers: u = u0 - K (x - x0) about its linearisation, with its poles.
ControllerCapabilities AffineCapabilities(const ControllerDesign& d, DesignStatus status,
                                          const std::string& message, const char* type,
                                          const Eigen::MatrixXd& K, const Eigen::VectorXcd& poles);

// ---- lqr (lqr.cpp) -----------------------------------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::LqrSpec& spec);
ObserverDesign Design(ObserverDesign d, const DesignInput& in, const scenario::LqrSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::LqrResult& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::LqrResult& r);
BriefReport BriefOf(const ControllerDesign& d, const control::LqrResult& r);

// ---- place (place.cpp) -------------------------------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::PlaceSpec& spec);
ObserverDesign Design(ObserverDesign d, const DesignInput& in, const scenario::PlaceSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::PlacementResult& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::PlacementResult& r);
BriefReport BriefOf(const ControllerDesign& d, const control::PlacementResult& r);

/// The brief report of a linear gain (K, its poles, the linearisation point), `summary` set.
BriefReport LinearBrief(const ControllerDesign& d, const Eigen::MatrixXd& K,
                        const Eigen::VectorXcd& poles);

/// The block of u = u0 - K (x - x0) about the design's linearisation.
std::unique_ptr<sim::Controller> AffineController(const ControllerDesign& d,
                                                  const Eigen::MatrixXd& K);

/// Both linear observer kinds (lqr and place) give a control::ObserverDesign: a Luenberger
/// observer on the linearisation.
ObserverCapabilities CapabilitiesOf(const ObserverDesign& d, const control::ObserverDesign& r);
std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& d,
                                            const control::ObserverDesign& r);
BriefReport BriefOf(const ObserverDesign& d, const control::ObserverDesign& r);
/// The observer run at the samples of period `sample_time` (its own, for a direct discrete
/// design; else the ZOH of the continuous one).
std::unique_ptr<sim::DiscreteObserver> MakeDigitalObserver(const ObserverDesign& d,
                                                           const control::ObserverDesign& r,
                                                           double sample_time);

// ---- ts-pdc and the "ts" observer (ts_pdc.cpp) -------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::TsPdcSpec& spec);
ObserverDesign Design(ObserverDesign d, const DesignInput& in,
                      const scenario::TsObserverSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const FuzzyDesignOn& r);
ObserverCapabilities CapabilitiesOf(const ObserverDesign& d, const FuzzyDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d, const FuzzyDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const FuzzyDesignOn& r);
BriefReport BriefOf(const ObserverDesign& d, const FuzzyDesignOn& r);
std::unique_ptr<sim::Observer> MakeObserver(const ObserverDesign& d, const FuzzyDesignOn& r);
std::unique_ptr<sim::DiscreteObserver> MakeDigitalObserver(const ObserverDesign& d,
                                                           const FuzzyDesignOn& r,
                                                           double sample_time);

// ---- pd-gravity (pd_gravity.cpp) ---------------------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::PdGravitySpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const PdGravityDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const PdGravityDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const PdGravityDesignOn& r);
// On a [robot]'s chain (the same spec; pd_gravity/study.cpp).
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const ChainPdGravityDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const ChainPdGravityDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const ChainPdGravityDesignOn& r);

// ---- shared by the model-based tracking kinds (tracking/study.cpp) ---------------------------

/// A tracking kind's law on an arm (its gains bound in by value).
using TrackingLawMaker =
    std::function<std::unique_ptr<control::TrackingLaw>(const model::SerialChain&)>;

/// The design every tracking kind makes of its gains' check and its law: the chain, the target
/// (the design's `at`), the law linearised at rest there (without the model's Coulomb friction,
/// as the chain's linearisation has none) and the poles of the loop with the law's own state:
/// eig([A - B K, -B Kw; Wx, Ww]). `judged_by_poles`: `stable` from those poles (a warning when
/// some are not in the open left half plane); else the kind's stability is a Lyapunov argument
/// (the adaptive law's estimates are neutral directions of its linearisation) and `stable` is
/// its gains' check. A warning when the law's initial state does not hold the target.
ControllerDesign TrackingDesign(ControllerDesign d, const DesignInput& in,
                                control::TrackingLawStatus status, const std::string& why,
                                const TrackingLawMaker& make, bool judged_by_poles,
                                TrackingDesignOn* on);
/// What a tracking design offers: its status, its law on the design's chain, K and poles, the
/// target, and whether the law has a state of its own.
ControllerCapabilities TrackingCapabilities(const ControllerDesign& d, const TrackingDesignOn& on,
                                            const char* type, const TrackingLawMaker& make);
/// Its block in a 2-link closed loop: a contract violation (the kinds are designed on a robot).
std::unique_ptr<sim::Controller> TrackingOnTwoLinkLoop(const ControllerDesign& d);
/// The facts every tracking design reports after its gains: the target, K and its poles.
void AddTrackingFacts(BriefReport& b, const ControllerDesign& d, const TrackingDesignOn& on);

// ---- computed-torque, sliding-mode, adaptive, passivity (their study.cpp) ---------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::ComputedTorqueSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const ComputedTorqueDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const ComputedTorqueDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const ComputedTorqueDesignOn& r);

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::SlidingModeSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const SlidingModeDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const SlidingModeDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const SlidingModeDesignOn& r);

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::AdaptiveSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const AdaptiveDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const AdaptiveDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const AdaptiveDesignOn& r);

ControllerDesign Design(ControllerDesign d, const DesignInput& in,
                        const scenario::PassivitySpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const PassivityDesignOn& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const PassivityDesignOn& r);
BriefReport BriefOf(const ControllerDesign& d, const PassivityDesignOn& r);

// ---- mpc (mpc/study.cpp) ----------------------------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::MpcSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::MpcResult& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::MpcResult& r);
BriefReport BriefOf(const ControllerDesign& d, const control::MpcResult& r);

/// What both MPC kinds share (mpc/study.cpp): the options of a spec, and their solver's counts
/// as a run reports them.
control::MpcOptions MpcOptionsOf(const scenario::MpcSpec& spec);
/// A warning for each limit the MPC's runs apply and its QP does not plan within: every torque
/// limit when it has none (`unlimited` says what that makes it), [actuators]'s rate and speed.
void WarnUnplannedLimits(const DesignInput& in, const scenario::MpcSpec& spec,
                         const char* unlimited, std::vector<std::string>* warnings);
sim::SolverReport SolverReportOf(const control::MpcSolverReport& r);

// ---- nmpc (nmpc/study.cpp) --------------------------------------------------------------------

ControllerDesign Design(ControllerDesign d, const DesignInput& in, const scenario::NmpcSpec& spec);
ControllerCapabilities CapabilitiesOf(const ControllerDesign& d, const control::NmpcResult& r);
std::unique_ptr<sim::Controller> MakeController(const ControllerDesign& d,
                                                const control::NmpcResult& r);
BriefReport BriefOf(const ControllerDesign& d, const control::NmpcResult& r);

}  // namespace armctl::study::kinds
