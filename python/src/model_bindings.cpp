// ArmParameters and the arm's dynamics: mass matrix, forward dynamics (one state or a batch),
// the linearisation about a configuration.

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "armctl/linear/linearization.hpp"
#include "armctl/model/arm_dynamics.hpp"
#include "armctl/model/arm_parameters.hpp"
#include "bindings.hpp"

namespace armctl::python {

namespace py = pybind11;

namespace {

// f(p, x, u) for one state (x (4,), u (2,)) or a batch (x (N, 4), u (N, 2) or (2,)): (4,) or
// (N, 4). The batch loop runs without the GIL.
py::array ForwardDynamicsPy(const model::ArmParameters& p, const py::object& x_in,
                            const py::object& u_in) {
  const Array x = RealArrayArg(x_in, "x"), u = RealArrayArg(u_in, "u");
  if (x.ndim() == 1) {
    if (x.shape(0) != 4) {
      throw std::invalid_argument("x: expected shape (4,) or (N, 4), got " + ShapeOf(x));
    }
    if (u.ndim() != 1 || u.shape(0) != 2) {
      throw std::invalid_argument("u: expected shape (2,) for one state, got " + ShapeOf(u));
    }
    const model::Vector4d xv(x.data()[0], x.data()[1], x.data()[2], x.data()[3]);
    const model::Vector4d f = model::ForwardDynamics(p, xv, {u.data()[0], u.data()[1]});
    Array out(4);
    std::copy(f.data(), f.data() + 4, out.mutable_data());
    return out;
  }
  if (x.ndim() != 2 || x.shape(1) != 4) {
    throw std::invalid_argument("x: expected shape (4,) or (N, 4), got " + ShapeOf(x));
  }
  const py::ssize_t n = x.shape(0);
  const bool shared_u = u.ndim() == 1 && u.shape(0) == 2;
  if (!shared_u && (u.ndim() != 2 || u.shape(0) != n || u.shape(1) != 2)) {
    throw std::invalid_argument(fmt::format(
        "u: expected shape (2,) or ({}, 2) for x of shape {}, got {}", n, ShapeOf(x), ShapeOf(u)));
  }
  Array out({n, static_cast<py::ssize_t>(4)});
  const double* xs = x.data();
  const double* us = u.data();
  double* f = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const double* xi = xs + 4 * i;
      const double* ui = shared_u ? us : us + 2 * i;
      const model::Vector4d fi =
          model::ForwardDynamics(p, {xi[0], xi[1], xi[2], xi[3]}, {ui[0], ui[1]});
      std::copy(fi.data(), fi.data() + 4, f + 4 * i);
    }
  }
  return out;
}

}  // namespace

void BindModel(py::module_& m) {
  const model::ArmParameters thesis;
  auto cls = py::class_<model::ArmParameters>(
      m, "ArmParameters",
      "Physical parameters of the planar two-link arm, SI units (thesis Table 2.2 by default).\n"
      "m1, m2 [kg]; l1, l2, lc1, lc2 [m] (lc: joint to centre of mass); I1, I2 [kg m^2] about\n"
      "each link's centre of mass; g [m/s^2]; d1, d2 [N m s/rad] viscous joint damping.\n"
      "Raises ValueError naming the field for a value out of its physical range.");
  cls.def(py::init([](double m1, double m2, double l1, double l2, double lc1, double lc2, double I1,
                      double I2, double g, double d1, double d2) {
            model::ArmParameters p{m1, m2, l1, l2, lc1, lc2, I1, I2, g, d1, d2};
            std::string why;
            if (!p.Validate(&why)) throw std::invalid_argument(why);
            return p;
          }),
          py::kw_only(), py::arg("m1") = thesis.m1, py::arg("m2") = thesis.m2,
          py::arg("l1") = thesis.l1, py::arg("l2") = thesis.l2, py::arg("lc1") = thesis.lc1,
          py::arg("lc2") = thesis.lc2, py::arg("I1") = thesis.I1, py::arg("I2") = thesis.I2,
          py::arg("g") = thesis.g, py::arg("d1") = thesis.d1, py::arg("d2") = thesis.d2);
  for (const model::ParameterField& field : model::ArmParameterFields()) {
    const auto member = field.member;
    cls.def_property(
        std::string(field.name).c_str(),
        [member](const model::ArmParameters& p) { return p.*member; },
        [field](model::ArmParameters& p, double value) {
          if (auto reason = model::CheckParameterValue(field, value)) {
            throw std::invalid_argument(fmt::format("plant.{}: {}", field.name, *reason));
          }
          p.*field.member = value;
        },
        fmt::format("{} [{}]", field.description, field.unit).c_str());
  }
  cls.def("__repr__", [](const model::ArmParameters& p) {
    std::vector<std::string> items;
    for (const auto& f : model::ArmParameterFields()) {
      items.push_back(fmt::format("{}={}", f.name, p.*f.member));
    }
    return fmt::format("ArmParameters({})", fmt::join(items, ", "));
  });

  m.def(
      "mass_matrix",
      [](const model::ArmParameters& p, const py::object& q) {
        const Eigen::VectorXd qv = VectorArg(RealArrayArg(q, "q"), 2, "q");
        return Eigen::MatrixXd(model::MassMatrix(p, Eigen::Vector2d(qv)));
      },
      py::arg("p"), py::arg("q"),
      "M(q): the 2 x 2 mass matrix (symmetric positive definite) at q = [q1, q2] [rad].");
  m.def("forward_dynamics", &ForwardDynamicsPy, py::arg("p"), py::arg("x"), py::arg("u"),
        "xdot = f(x, u) of the full model (gravity, damping): x = [q1, q2, dq1, dq2] [rad,\n"
        "rad/s], u = [tau1, tau2] [N m]. One state: x (4,), u (2,) -> (4,). A batch: x (N, 4),\n"
        "u (N, 2) or (2,) for all -> (N, 4), computed without the GIL.");
  m.def(
      "linearize",
      [](const model::ArmParameters& p, const py::object& q0) {
        const Eigen::Vector2d q = q0.is_none()
                                      ? Eigen::Vector2d::Zero()
                                      : Eigen::Vector2d(VectorArg(RealArrayArg(q0, "q0"), 2, "q0"));
        const linear::ArmLinearization lin = linear::LinearizeAtConfiguration(p, q);
        return py::make_tuple(lin.sys.A, lin.sys.B);
      },
      py::arg("p"), py::arg("q0") = py::none(),
      "(A, B): the linearisation at the configuration q0 [rad] at rest (default upright,\n"
      "q0 = 0), held by u0 = G(q0): A 4 x 4, B 4 x 2 (thesis (3.5), (3.6) at q0 = 0).");
}

}  // namespace armctl::python
