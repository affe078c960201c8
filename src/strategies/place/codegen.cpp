// The C of a "place" controller: its gain as linear state feedback (linear/codegen.cpp).

#include "strategies/codegen.hpp"

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::PlacementResult& r) {
  return AffineFeedback(unit, d, r.K);
}

}  // namespace armctl::codegen::kinds
