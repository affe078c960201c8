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

/// Their C is not generated yet: @throws std::invalid_argument naming the controller and kind.
FeedbackC TrackingFeedback(const study::ControllerDesign& d);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::ComputedTorqueDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::SlidingModeDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::AdaptiveDesignOn& r);
FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::PassivityDesignOn& r);

}  // namespace armctl::codegen::kinds
