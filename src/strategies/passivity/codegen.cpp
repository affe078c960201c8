// The C of a "passivity" controller: not generated yet (tracking/codegen.cpp).

#include "strategies/codegen.hpp"

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& /*unit*/, const study::ControllerDesign& d,
                     const study::PassivityDesignOn& /*r*/) {
  return TrackingFeedback(d);
}

}  // namespace armctl::codegen::kinds
