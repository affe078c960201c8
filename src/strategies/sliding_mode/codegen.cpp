// The C of a "sliding-mode" controller: not generated yet (tracking/codegen.cpp).

#include "strategies/codegen.hpp"

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& /*unit*/, const study::ControllerDesign& d,
                     const study::SlidingModeDesignOn& /*r*/) {
  return TrackingFeedback(d);
}

}  // namespace armctl::codegen::kinds
