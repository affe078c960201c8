// The Takagi-Sugeno models of the arm and the PDC design by LMIs (thesis chapter 4).

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>

#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"
#include "armctl/study/design.hpp"
#include "bindings.hpp"

namespace armctl::python {

namespace py = pybind11;

namespace {

fuzzy::TsModelKind KindOf(const std::string& kind) {
  for (const auto k :
       {fuzzy::TsModelKind::kExact, fuzzy::TsModelKind::kThesis, fuzzy::TsModelKind::kNaive}) {
    if (kind == fuzzy::ToString(k)) return k;
  }
  throw std::invalid_argument(
      fmt::format("kind: \"exact\", \"thesis\" or \"naive\" (got \"{}\")", kind));
}

fuzzy::PdcConditions ConditionsOf(const std::string& conditions) {
  for (const auto c : {fuzzy::PdcConditions::kThesis, fuzzy::PdcConditions::kTuan2001}) {
    if (conditions == fuzzy::ToString(c)) return c;
  }
  throw std::invalid_argument(
      fmt::format("conditions: \"thesis\" or \"tuan2001\" (got \"{}\")", conditions));
}

}  // namespace

void BindFuzzy(py::module_& m) {
  using fuzzy::TsModel;
  py::class_<TsModel, std::shared_ptr<TsModel>>(
      m, "TsModel",
      "A TS-fuzzy model of the gravity-compensated arm over a state box: rules vertices\n"
      "(A_i 4 x 4, B_i 4 x 2) blended by weights h_i(x) >= 0 summing to 1.")
      .def_property_readonly("kind", [](const TsModel& t) { return fuzzy::ToString(t.kind()); })
      .def_property_readonly("rules", &TsModel::rules)
      .def_property_readonly("premises", &TsModel::premises)
      .def_property_readonly("box", [](const TsModel& t) { return Eigen::Vector4d(t.box()); })
      .def_property_readonly(
          "vertices",
          [](const TsModel& t) {
            std::vector<py::tuple> out;
            for (const auto& v : t.vertices()) {
              out.push_back(py::make_tuple(Eigen::MatrixXd(v.A), Eigen::MatrixXd(v.B)));
            }
            return out;
          })
      .def(
          "weights",
          [](const TsModel& t, const py::object& x) {
            Eigen::VectorXd h(t.rules());
            t.Weights(Eigen::Vector4d(VectorArg(RealArrayArg(x, "x"), 4, "x")), h.data());
            return h;
          },
          py::arg("x"), "h(x): the rules' normalised weights at the state x (4,).")
      .def("__repr__", [](const TsModel& t) {
        return fmt::format("TsModel(kind='{}', rules={})", fuzzy::ToString(t.kind()), t.rules());
      });
  m.def(
      "ts_model",
      [](const model::ArmParameters& p, const py::object& box, const std::string& kind) {
        return std::make_shared<TsModel>(
            p, KindOf(kind), Eigen::Vector4d(VectorArg(RealArrayArg(box, "box"), 4, "box")));
      },
      py::arg("p"), py::arg("box"), py::arg("kind") = "exact",
      "The TS model of the arm over |q1| <= box[0], |q2| <= box[1] (< pi/2), |dq1| <= box[2],\n"
      "|dq2| <= box[3] [rad, rad/s]. kind 'exact' (16 rules, sum h_i (A_i, B_i) = (A(x), B(x))\n"
      "in the box), 'thesis' (32 rules, approximates B(x)) or 'naive' (128 rules, exact).");

  py::class_<fuzzy::FuzzyDesign>(
      m, "FuzzyDesign",
      "A PDC design: F (list of 2 x 4 gains, u = -sum h_i F_i x), P (4 x 4 Lyapunov matrix),\n"
      "decay, status ('feasible' when the LMIs' eigenvalue re-check passed, else why not),\n"
      "message, max_gain_norm, cond_X, solve_time [s], ok.")
      .def_property_readonly("F",
                             [](const fuzzy::FuzzyDesign& d) {
                               std::vector<Eigen::MatrixXd> F(d.F.begin(), d.F.end());
                               return F;
                             })
      .def_property_readonly("P", [](const fuzzy::FuzzyDesign& d) { return Eigen::MatrixXd(d.P); })
      .def_readonly("decay", &fuzzy::FuzzyDesign::decay)
      .def_property_readonly("status",
                             [](const fuzzy::FuzzyDesign& d) { return lmi::ToString(d.status); })
      .def_readonly("message", &fuzzy::FuzzyDesign::message)
      .def_readonly("max_gain_norm", &fuzzy::FuzzyDesign::max_gain_norm)
      .def_readonly("cond_X", &fuzzy::FuzzyDesign::cond_X)
      .def_readonly("solve_time", &fuzzy::FuzzyDesign::solve_time_s)
      .def_property_readonly("ok", &fuzzy::FuzzyDesign::ok)
      .def("__repr__", [](const fuzzy::FuzzyDesign& d) {
        return fmt::format("FuzzyDesign(status='{}', rules={}, decay={})", lmi::ToString(d.status),
                           d.F.size(), d.decay);
      });
  m.def(
      "pdc_design",
      [](const TsModel& model, double decay, const std::string& conditions,
         std::optional<double> input_bound, const py::object& x0, std::optional<double> gain_bound,
         bool state_bounds) {
        if (!(decay >= 0.0) || !std::isfinite(decay)) {
          throw std::invalid_argument(fmt::format("decay: must be >= 0 (got {})", decay));
        }
        fuzzy::PdcOptions o;
        o.decay = decay;
        o.conditions = ConditionsOf(conditions);
        o.input_bound = input_bound;
        if (!x0.is_none()) o.x0 = Eigen::Vector4d(VectorArg(RealArrayArg(x0, "x0"), 4, "x0"));
        o.gain_bound = gain_bound;
        o.state_bounds = state_bounds;
        o.lmi = study::FuzzyLmiOptions();
        py::gil_scoped_release release;
        return fuzzy::DesignPdc(model, o);
      },
      py::arg("model"), py::kw_only(), py::arg("decay") = 0.0, py::arg("conditions") = "thesis",
      py::arg("input_bound") = py::none(), py::arg("x0") = py::none(),
      py::arg("gain_bound") = py::none(), py::arg("state_bounds") = true,
      "The PDC u = -sum h_i(x) F_i x of `model` by LMIs (thesis (4.26)-(4.31)): decay rate\n"
      "alpha >= 0 [1/s], conditions 'thesis' or 'tuan2001', optional input bound [N m] with the\n"
      "initial state x0 inside the invariant ellipsoid, optional certified gain bound. The\n"
      "LMIs are solved without the GIL; infeasibility is the result's status, never gains.");
}

}  // namespace armctl::python
