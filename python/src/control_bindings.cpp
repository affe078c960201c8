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

// lqr's and dlqr's arguments, read as real matrices (TypeError naming the argument otherwise).
struct RiccatiArgs {
  Matrix A, B, Q, R;
  control::LqrOptions options;
};

RiccatiArgs ReadRiccatiArgs(const char* function, const py::object& A, const py::object& B,
                            const py::object& Q, const py::object& R, const py::object& N,
                            bool allow_indefinite, double max_relative_residual) {
  const auto arg = [&](const py::object& M, const char* name) {
    return RealMatrixArg(M, fmt::format("{}: {}", function, name).c_str());
  };
  RiccatiArgs a{arg(A, "A"), arg(B, "B"), arg(Q, "Q"), arg(R, "R"), {}};
  if (!N.is_none()) a.options.N = arg(N, "N");
  a.options.allow_indefinite_weights = allow_indefinite;
  a.options.max_relative_residual = max_relative_residual;
  return a;
}

// A placement refused for what was asked (not for what the system is): a ValueError.
bool IsRequestError(control::PlacementStatus s) {
  return s == control::PlacementStatus::kWrongPoleCount ||
         s == control::PlacementStatus::kUnpairedComplexPole ||
         s == control::PlacementStatus::kMultiplicityTooHigh ||
         s == control::PlacementStatus::kRankDeficientB;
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

  constexpr const char* kWeightsDoc =
      "allow_indefinite_weights: solve with Q (or [Q N; N' R]) indefinite, as a Riccati solver\n"
      "does (an LQR refuses them by default). max_relative_residual: the acceptance bar.\n";
  m.def(
      "lqr",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const py::object& N, bool allow_indefinite_weights, double max_relative_residual) {
        const RiccatiArgs a =
            ReadRiccatiArgs("lqr", A, B, Q, R, N, allow_indefinite_weights, max_relative_residual);
        py::gil_scoped_release release;
        return control::Lqr(a.A, a.B, a.Q, a.R, a.options);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
      py::kw_only(), py::arg("allow_indefinite_weights") = false,
      py::arg("max_relative_residual") = control::LqrOptions{}.max_relative_residual,
      (std::string(
           "Continuous-time LQR: minimises the integral of x'Qx + 2x'Nu + u'Ru by u = -K x, with\n"
           "K = R^-1 (B'P + N'), P the stabilising solution of the Riccati equation\n"
           "A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0 (Schur method on the scaled, balanced\n"
           "Hamiltonian pencil, ordered QZ, Newton steps when the residual asks for them).\n"
           "Shapes: A n x n, B n x m, Q n x n, R m x m, N n x m; real arrays only.\n") +
       kWeightsDoc +
       "Raises TypeError for complex, object or non-numeric arrays, ValueError on wrong shapes\n"
       "or non-finite entries; a numerical refusal (R not positive definite, not stabilisable,\n"
       "no stabilising solution, marginally stable, inaccurate solution) is the result's status,\n"
       "and status 'success' means the residual and closed-loop checks passed.")
          .c_str());
  m.def(
      "dlqr",
      [](const py::object& A, const py::object& B, const py::object& Q, const py::object& R,
         const py::object& N, bool allow_indefinite_weights, double max_relative_residual) {
        const RiccatiArgs a =
            ReadRiccatiArgs("dlqr", A, B, Q, R, N, allow_indefinite_weights, max_relative_residual);
        py::gil_scoped_release release;
        return control::DiscreteLqr(a.A, a.B, a.Q, a.R, a.options);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"), py::arg("N") = py::none(),
      py::kw_only(), py::arg("allow_indefinite_weights") = false,
      py::arg("max_relative_residual") = control::LqrOptions{}.max_relative_residual,
      (std::string("Discrete-time LQR: minimises the sum of x'Qx + 2x'Nu + u'Ru by u = -K x,\n"
                   "K = (R + B'PB)^-1 (B'PA + N'), A - B K Schur stable. R may be singular\n"
                   "(positive semidefinite) when R + B'PB is positive definite.\n") +
       kWeightsDoc + "Errors and statuses as lqr.")
          .c_str());
  m.def(
      "place",
      [](const py::object& A_in, const py::object& B_in, const py::object& poles_in) {
        const Matrix A = RealMatrixArg(A_in, "place: A");
        const Matrix B = RealMatrixArg(B_in, "place: B");
        const Eigen::VectorXcd poles = ComplexVectorArg(poles_in, "place: poles");
        if (poles.size() != A.rows()) {  // a wrong request, not a numerical refusal
          throw std::invalid_argument(fmt::format(
              "place: poles: {} given for a system of {} states", poles.size(), A.rows()));
        }
        control::PlacementResult r;
        {
          py::gil_scoped_release release;
          r = control::PlacePoles(A, B, poles);
        }
        if (IsRequestError(r.status)) throw std::invalid_argument("place: " + r.message);
        if (!r.ok()) throw NumericalError("place: " + r.message);
        return r.K;
      },
      py::arg("A"), py::arg("B"), py::arg("poles"),
      "K (m x n) with eig(A - B K) = poles: robust multi-input placement (Kautsky, Nichols and\n"
      "Van Dooren's method 0, the family of MATLAB's place and scipy's place_poles). Real\n"
      "poles and complex-conjugate pairs in any order (the gain does not depend on it), each\n"
      "at most rank(B) times. Raises TypeError for complex or non-numeric A or B, ValueError\n"
      "on wrong shapes or an impossible request (pole count, unpaired complex pole, a pole\n"
      "repeated more than rank(B) times, B rank deficient), NumericalError when the poles\n"
      "cannot be placed ((A, B) not controllable, eigenvectors dependent, an achieved pole\n"
      "farther than 1e-6 relative from its target).");
  m.def(
      "ctrb",
      [](const py::object& A, const py::object& B) {
        return linear::ControllabilityMatrix(RealMatrixArg(A, "ctrb: A"),
                                             RealMatrixArg(B, "ctrb: B"));
      },
      py::arg("A"), py::arg("B"), "[B, AB, ..., A^(n-1) B]: n x (n m).");
  m.def(
      "obsv",
      [](const py::object& A, const py::object& C) {
        return linear::ObservabilityMatrix(RealMatrixArg(A, "obsv: A"),
                                           RealMatrixArg(C, "obsv: C"));
      },
      py::arg("A"), py::arg("C"), "[C; CA; ...; C A^(n-1)]: (n p) x n.");
  m.def(
      "c2d",
      [](const py::object& A, const py::object& B, double T) {
        const linear::DiscreteModel d =
            linear::ZeroOrderHold(RealMatrixArg(A, "c2d: A"), RealMatrixArg(B, "c2d: B"), T);
        return py::make_tuple(d.Ad, d.Bd);
      },
      py::arg("A"), py::arg("B"), py::arg("T"),
      "(Ad, Bd): the zero-order-hold discretisation at sample time T > 0 [s],\n"
      "exp([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]].");
}

}  // namespace armctl::python
