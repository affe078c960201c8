#pragma once

// armctl's Python module (_core, re-exported by the armctl package): the pieces each binding
// file adds, and the conversions they share.

#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace armctl::python {

/// A numerical outcome that is not a result (a placement that failed, a design the LMIs
/// refuse, a certificate that does not hold): armctl.NumericalError, a RuntimeError.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A JSON value as the Python object json.loads would give (dict, list, float, int, str, None).
pybind11::object ToPython(const nlohmann::json& j);

void BindModel(pybind11::module_& m);    // ArmParameters, dynamics, linearisation
void BindControl(pybind11::module_& m);  // lqr, dlqr, place, ctrb, obsv, c2d
void BindFuzzy(pybind11::module_& m);    // ts_model, pdc_design
void BindStudy(pybind11::module_& m);    // scenarios: design, simulate, roa, robustness, sampling

}  // namespace armctl::python
