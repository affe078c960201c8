// The armctl._core extension module: numpy in and out, errors as Python exceptions
// (std::invalid_argument, armctl's bad-input error, becomes ValueError with the same message).

#include <pybind11/pybind11.h>

#include "bindings.hpp"

namespace armctl::python {

pybind11::object ToPython(const nlohmann::json& j) {
  // Kept for the life of the process and never destroyed: a static py::object would be
  // released after the interpreter has finalised.
  static const auto* loads = new pybind11::object(pybind11::module_::import("json").attr("loads"));
  return (*loads)(j.dump());
}

}  // namespace armctl::python

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  m.doc() =
      "armctl: a two-link robot arm's model, its controllers and observers (LQR, pole "
      "placement, TS-fuzzy PDC by LMIs), simulations and studies, from numpy.";
  py::register_exception<armctl::python::NumericalError>(m, "NumericalError", PyExc_RuntimeError);
  armctl::python::BindModel(m);
  armctl::python::BindControl(m);
  armctl::python::BindFuzzy(m);
  armctl::python::BindStudy(m);
}
