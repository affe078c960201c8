// The C of an "nmpc" controller: not written yet. Its unit would need the arm's dynamics and
// their derivatives in C besides the QP solver (the linear MPC's unit has the solver); until then
// an export of one says so instead of writing a unit that does something else.

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& /*unit*/, const study::ControllerDesign& d,
                     const control::NmpcResult& /*r*/) {
  throw std::invalid_argument(fmt::format(
      "export: controller '{}' is an nmpc, whose C unit is not written yet (an mpc's is; leave "
      "it out with --only)",
      d.name));
}

}  // namespace armctl::codegen::kinds
