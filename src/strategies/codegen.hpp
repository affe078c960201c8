#pragma once

// The strategy kinds in the codegen layer (src/strategies/<kind>/codegen.cpp): each kind's part
// of an exported unit, its C from its templates (src/strategies/<kind>/*.c.mustache) and the
// header's account of it. c_writer.cpp reaches each kind by one visit over the design's result
// that calls the kind's overload, so a kind added to the result variant without its C here does
// not compile (docs/adding-a-strategy.md).

#include <Eigen/Core>
#include <string>

#include "armctl/study/design.hpp"
#include "codegen/c_text.hpp"

namespace armctl::codegen::kinds {

using internal::TemplateData;
using internal::UnitText;

/// A controller's part of a unit: NAME_feedback(x, u) and its tables.
struct FeedbackC {
  std::string tables;
  std::string functions;
  bool gravity = false;  ///< it calls NAME_gravity_torque
  /// The header's account of the law, after the controller's scenario table.
  std::string provenance;
  /// The torque that holds the arm at the operating point (NAME_OPERATING_TORQUE), N m.
  Eigen::VectorXd operating_torque = Eigen::VectorXd::Zero(2);
  /// A model-based tracking law: NAME_law(s, x, u) reads the desired motion of the unit's state
  /// (NAME_set_desired; the tables hold NAME_target, where NAME_init puts it).
  bool tracking = false;
  /// Its own state's initial value w0 (NAME_w0 in the tables), or empty: it has none.
  Eigen::VectorXd initial_law_state;
  std::string law_state_doc;  ///< what w is, for the header
  /// An MPC: NAME_control(s, x, u) solves its QP with the unit state's plan and workspace
  /// (NAME_NV variables, NAME_QP_WORK doubles), and NAME_step returns the QP's status.
  bool mpc = false;
  int mpc_variables = 0;
  size_t mpc_work = 0;
};

/// An observer's part of a unit: NAME_observer_start and NAME_observer_update, their tables.
struct ObserverC {
  std::string tables;
  std::string functions;
  bool gravity = false;  ///< it calls NAME_gravity_torque
  std::string form;      ///< the header's account of its discrete form
  std::string provenance;
};

// ---- shared by the linear kinds (linear/codegen.cpp) ------------------------------------------

/// u = u0 - K (x - x0) about the design's linearisation.
FeedbackC AffineFeedback(const UnitText& unit, const study::ControllerDesign& d,
                         const Eigen::MatrixXd& K);
/// "Closed-loop poles `what` (s-plane, continuous design): ...".
std::string PolesText(const study::ControllerDesign& d, const char* what);
/// A Luenberger observer (lqr or place), run at period `sample_time`.
ObserverC ObserverOf(const UnitText& unit, const study::ObserverDesign& d,
                     const control::ObserverDesign& r, double sample_time);

// ---- each kind ---------------------------------------------------------------------------------

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::LqrResult& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::PlacementResult& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::PdGravityDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::FuzzyDesignOn& r);
ObserverC ObserverOf(const UnitText& unit, const study::ObserverDesign& d,
                     const study::FuzzyDesignOn& r, double sample_time);

// ---- the model-based tracking kinds (tracking/codegen.cpp) -------------------------------------

/// A tracking law's own part of its unit: its template NAME_law and what that reads.
struct TrackingLawC {
  std::string law_template;  ///< "computed_torque/law.c"
  std::string tables;        ///< its gains
  TemplateData data;         ///< its template's flags
  /// What of the arm's generated dynamics it calls (tracking/chain.c): Newton-Euler (NAME_rnea),
  /// inverse dynamics with friction (NAME_inverse_dynamics), Slotine-Li's reference motion,
  /// the links' regressors (the adaptive law's).
  bool rnea = true, inverse_dynamics = false, slotine_li = false, regressor = false;
  std::string provenance;  ///< the header's account of the law and its gains
  std::string state_doc;   ///< what its own state is (the header's), when it has one
};

/// The unit's part of a tracking law on `on.arm`: the arm's dynamics as tables and C (the
/// compiled chain of model::ChainDynamics, its Coulomb friction as control::ModelTorques
/// has it), the target, the law's initial state (from a law `d` makes), and the law's own C.
FeedbackC TrackingFeedback(const UnitText& unit, const study::ControllerDesign& d,
                           const study::TrackingDesignOn& on, const TrackingLawC& law);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::ComputedTorqueDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::SlidingModeDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::AdaptiveDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::PassivityDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::ChainPdGravityDesignOn& r);
/// A linear MPC: its QP's tables, the solver and NAME_control (mpc/codegen.cpp).
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::MpcResult& r);
/// A nonlinear MPC: refused for now (nmpc/codegen.cpp says why).
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::NmpcResult& r);

}  // namespace armctl::codegen::kinds
