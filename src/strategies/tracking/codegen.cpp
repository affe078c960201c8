// The model-based tracking kinds in an exported unit: not generated yet (their C needs the arm's
// inverse dynamics generated into the unit), so armctl export refuses them by name rather than
// write a unit that computes something else.

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace armctl::codegen::kinds {

FeedbackC TrackingFeedback(const study::ControllerDesign& d) {
  throw std::invalid_argument(
      fmt::format("controller '{}': the C export of a \"{}\" controller (a model-based law with "
                  "the arm's inverse dynamics) is not available yet; export an lqr or place "
                  "controller",
                  d.name, d.type()));
}

}  // namespace armctl::codegen::kinds
