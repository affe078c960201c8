// The linear design algorithms: continuous and discrete LQR, robust pole placement, the Kalman
// matrices and the zero-order-hold discretisation.

#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "armctl/control/lqr.hpp"
#include "armctl/control/pole_placement.hpp"
#include "armctl/linear/analysis.hpp"
#include "armctl/linear/discretization.hpp"
#include "bindings.hpp"

namespace armctl::python {

namespace py = pybind11;

namespace {

using Matrix = Eigen::MatrixXd;

control::LqrOptions WithCross(const std::optional<Matrix>& N) {
  control::LqrOptions o;
  o.N = N;
  return o;
}

}  // namespace

void BindControl(py::module_& m) {
  py::class_<control::LqrResult>(
      m, "LqrResult",
      "A Riccati design: K (m x n, u = -K x), P (n x n, symmetric PSD), poles (eig(A - B K)),\n"
      "status ('success' or why not: e.g. 'not stabilizable'), message, relative_residual, ok.")
      .def_readonly("K", &control::LqrResult::K)
      .def_readonly("P", &control::LqrResult::P)
      .def_readonly("poles", &control::LqrResult::closed_loop_poles)
      .def_property_readonly(
          "status", [](const control::LqrResult& r) { return control::ToString(r.status); })
      .def_readonly("message", &control::LqrResult::message)
      .def_readonly("relative_residual", &control::LqrResult::relative_residual)
      .def_property_readonly("ok", &control::LqrResult::ok)
      .def("__repr__", [](const control::LqrResult& r) {
        return fmt::format("LqrResult(status='{}', K: {}x{})", control::ToString(r.status),
                           r.K.rows(), r.K.cols());
      });

  m.def(
      "lqr",
      [](const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
         const std::optional<Matrix>& N) {
        py::gil_scoped_release release;
        return control::Lqr(A, B, Q, R, WithCross(N));
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
      "Continuous-time LQR: minimises the integral of x'Qx + 2x'Nu + u'Ru by u = -K x, with\n"
      "K = R^-1 (B'P + N'), P the stabilising solution of the Riccati equation\n"
      "A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0 (Schur method on the balanced Hamiltonian\n"
      "pencil, ordered QZ). Shapes: A n x n, B n x m, Q n x n, R m x m, N n x m.\n"
      "Raises ValueError on wrong shapes or non-finite entries; a numerical refusal (R not\n"
      "positive definite, not stabilisable, no stabilising solution) is the result's status.");
  m.def(
      "dlqr",
      [](const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R,
         const std::optional<Matrix>& N) {
        py::gil_scoped_release release;
        return control::DiscreteLqr(A, B, Q, R, WithCross(N));
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
      "Discrete-time LQR: minimises the sum of x'Qx + 2x'Nu + u'Ru by u = -K x,\n"
      "K = (R + B'PB)^-1 (B'PA + N'), A - B K Schur stable. Shapes and errors as lqr.");
  m.def(
      "place",
      [](const Matrix& A, const Matrix& B, const Eigen::VectorXcd& poles) {
        if (poles.size() != A.rows()) {  // a wrong request, not a numerical refusal
          throw std::invalid_argument(fmt::format(
              "place: poles: {} given for a system of {} states", poles.size(), A.rows()));
        }
        control::PlacementResult r;
        {
          py::gil_scoped_release release;
          r = control::PlacePoles(A, B, poles);
        }
        if (!r.ok()) throw NumericalError("place: " + r.message);
        return r.K;
      },
      py::arg("A"), py::arg("B"), py::arg("poles"),
      "K (m x n) with eig(A - B K) = poles: robust multi-input placement (Kautsky, Nichols and\n"
      "Van Dooren's method 0, the family of MATLAB's place and scipy's place_poles). Real\n"
      "poles and complex-conjugate pairs, each at most rank(B) times. Raises ValueError on\n"
      "wrong shapes, NumericalError when the poles cannot be placed.");
  m.def(
      "ctrb", [](const Matrix& A, const Matrix& B) { return linear::ControllabilityMatrix(A, B); },
      py::arg("A"), py::arg("B"), "[B, AB, ..., A^(n-1) B]: n x (n m).");
  m.def(
      "obsv", [](const Matrix& A, const Matrix& C) { return linear::ObservabilityMatrix(A, C); },
      py::arg("A"), py::arg("C"), "[C; CA; ...; C A^(n-1)]: (n p) x n.");
  m.def(
      "c2d",
      [](const Matrix& A, const Matrix& B, double T) {
        const linear::DiscreteModel d = linear::ZeroOrderHold(A, B, T);
        return py::make_tuple(d.Ad, d.Bd);
      },
      py::arg("A"), py::arg("B"), py::arg("T"),
      "(Ad, Bd): the zero-order-hold discretisation at sample time T > 0 [s],\n"
      "exp([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]].");
}

}  // namespace armctl::python
