// The C of an "mpc" controller: its condensed QP's tables (in double, whatever the unit's
// precision), the QP solver itself (control/box_qp.c, copied with its names made the unit's
// and static) and NAME_control, which solves one QP per sample with the plan and workspace kept
// in the unit's state. NAME_step returns the QP's status.

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string_view>

#include "armctl/control/box_qp.h"
#include "armctl/demand.hpp"

namespace armctl::codegen::kinds {

namespace {

// The text between two marker lines of a solver file (the markers excluded).
std::string Between(std::string_view text, std::string_view begin, std::string_view end) {
  const size_t a = text.find(begin);
  const size_t b = text.find(end);
  ARMCTL_DEMAND(a != std::string_view::npos && b != std::string_view::npos && a < b,
                "the QP solver's export markers are missing");
  const size_t from = text.find('\n', a) + 1;
  const size_t to = text.rfind('\n', b) + 1;  // the end marker's line is left out whole
  return std::string(text.substr(from, to - from));
}

void ReplaceAll(std::string& s, std::string_view from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
}

// The solver as the unit's: its types and functions, armctl_qp_ renamed NAME_qp_ (and the
// constants' ARMCTL_QP_ NAME_qp_), the entry point static.
std::string SolverText(const std::string& name) {
  std::string types = Between(internal::CTemplate("control/box_qp.h"),
                              "armctl export: the types begin", "armctl export: the types end");
  std::string solver =
      Between(internal::CTemplate("control/box_qp.c"), "armctl export: the solver begins",
              "armctl export: the solver ends");
  std::string text = "/* The QP solver (armctl's control/box_qp.c, as the library runs it). */\n" +
                     types + "\n" + solver;
  ReplaceAll(text, "armctl_qp_status armctl_qp_solve(", "static armctl_qp_status armctl_qp_solve(");
  ReplaceAll(text, "armctl_qp_", name + "_qp_");
  ReplaceAll(text, "ARMCTL_QP_", name + "_qp_");
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text + "\n";
}

// A bound as C: +-DBL_MAX for an unlimited torque.
Eigen::VectorXd FiniteOr(const Eigen::VectorXd& v, double big) {
  return v.unaryExpr([big](double x) { return std::isfinite(x) ? x : (x > 0 ? big : -big); });
}

}  // namespace

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const control::MpcResult& r) {
  const int nv = r.variables();
  const int ns = r.soft_rows();
  const std::string nx = fmt::format("[{}]", r.A.rows()), nu = fmt::format("[{}]", r.inputs());
  const std::string v = fmt::format("[{}]", nv);
  FeedbackC c;
  c.tables = fmt::format("#define {}_NS {} /* the QP's soft rows */\n", unit.name(), ns);
  // Unlimited torques: DBL_MAX stands in for infinity (C99 has no infinite literal), and the
  // solver's comparisons treat both alike for the finite iterates it makes.
  const double big = std::numeric_limits<double>::max();
  c.tables += unit.DoubleTable("H", v + v, r.H) + unit.DoubleTable("F", v + nx, r.F) +
              unit.DoubleTable("lo", v, FiniteOr(r.lo, big)) +
              unit.DoubleTable("hi", v, FiniteOr(r.hi, big)) + unit.DoubleTable("x0", nx, r.x0) +
              unit.DoubleTable("u0", nu, r.u0);
  if (ns > 0) {
    const std::string s = fmt::format("[{}]", ns);
    c.tables += unit.DoubleTable("G", s + v, r.G) + unit.DoubleTable("S", s + nx, r.S) +
                unit.DoubleTable("h0", s, r.h0);
  }
  internal::TemplateData data;
  data.set("soft", ns > 0);
  data.set("w", internal::Literal(r.w));
  data.set("max_iterations", std::to_string(r.max_iterations));
  data.set("tolerance", internal::Literal(r.tolerance));
  c.functions = SolverText(unit.name()) + "\n" + unit.Render("mpc/control.c", data);
  c.operating_torque = r.u0;
  c.mpc = true;
  c.mpc_variables = nv;
  c.mpc_work = armctl_qp_work_doubles(nv, ns);
  c.provenance = fmt::format(
      "Linear MPC: horizon {} samples, {} QP variables, {} soft state-box rows, at most {} QP "
      "iterations per sample.\nUnconstrained first move (the DARE's gain), u = u0 - K (x - "
      "x0):\n{}The unit regulates to x0: a run's reference (the time-varying MPC of tracking) is "
      "not exported.\n",
      r.horizon, nv, ns, r.max_iterations, internal::MatrixText(r.K));
  c.provenance += PolesText(d, "without active limits");
  return c;
}

}  // namespace armctl::codegen::kinds
