// The C of an "mpc" controller: not written yet. Its unit needs the QP solver
// (control/box_qp.c, C99 already) with its tables and a warm start in the unit's state; until
// then an export of one says so instead of writing a unit that does something else.

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& /*unit*/, const study::ControllerDesign& d,
                     const control::MpcResult& /*r*/) {
  throw std::invalid_argument(fmt::format(
      "export: controller '{}' is an mpc, whose C unit is not written yet (leave it out with "
      "--only)",
      d.name));
}

}  // namespace armctl::codegen::kinds
