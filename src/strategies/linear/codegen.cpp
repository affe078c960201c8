// The C of the linear kinds (lqr, place): u = u0 - K (x - x0), and the Luenberger observer in
// its discrete form (templates linear/feedback.c and linear/observer.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "armctl/linear/analysis.hpp"
#include "armctl/linear/discretization.hpp"

namespace armctl::codegen::kinds {

using internal::MatrixText;

FeedbackC AffineFeedback(const UnitText& unit, const study::ControllerDesign& d,
                         const Eigen::MatrixXd& K) {
  const linear::ArmLinearization& lin = d.linearization;
  FeedbackC c;
  const std::string nu = fmt::format("[{}]", K.rows()), nx = fmt::format("[{}]", K.cols());
  c.tables =
      unit.Table("K", nu + nx, K) + unit.Table("x0", nx, lin.x0) + unit.Table("u0", nu, lin.u0);
  c.functions = unit.Render("linear/feedback.c", {});
  c.operating_torque = lin.u0;
  c.provenance = fmt::format("Gain K (u = u0 - K (x - x0)):\n{}", MatrixText(K));
  c.provenance += fmt::format("Operating point x0 = [{}], u0 = [{}]\n", fmt::join(lin.x0, ", "),
                              fmt::join(lin.u0, ", "));
  c.provenance += PolesText(d, "of the design");
  return c;
}

std::string PolesText(const study::ControllerDesign& d, const char* what) {
  return fmt::format(
      "Closed-loop poles {} ({}): {}\n", what,
      d.sample_time ? "z-plane, direct discrete design" : "s-plane, continuous design",
      linear::FormatComplexList(*d.closed_loop_poles()));
}

ObserverC ObserverOf(const UnitText& unit, const study::ObserverDesign& d,
                     const control::ObserverDesign& r, double sample_time) {
  const linear::ArmLinearization& lin = d.linearization;
  const Eigen::MatrixXd& L = r.L;
  const Eigen::Index n = lin.sys.B.cols(), states = lin.sys.A.rows();
  const std::string nx = fmt::format("[{}]", states), nu = fmt::format("[{}]", n);
  const bool direct = d.sample_time.has_value();
  const bool current = direct && d.form == linear::DiscreteObserverForm::kCurrent;
  ObserverC o;
  o.tables = unit.Table("obs_x0", nx, lin.x0) + unit.Table("obs_u0", nu, lin.u0);
  if (!direct) {
    // The zero-order hold of (A - L C, [B L]): exact with u and y held over each period.
    const Eigen::MatrixXd A_obs = lin.sys.A - L * lin.sys.C;
    Eigen::MatrixXd inputs(states, n + L.cols());
    inputs << lin.sys.B, L;
    const linear::DiscreteModel z = linear::ZeroOrderHold(A_obs, inputs, sample_time);
    o.tables += unit.Table("obs_A", nx + nx, z.Ad) +
                unit.Table("obs_B", nx + nu, z.Bd.leftCols(n)) +
                unit.Table("obs_L", nx + nu, z.Bd.rightCols(L.cols())) +
                unit.Table("obs_y0", nu, lin.sys.C * lin.x0);
    o.form =
        "a continuous design, discretised at the sample time: its equation with u and y held\n"
        "over each period solved exactly (the zero-order hold of (A - L C, [B L]);\n"
        "sim::ZohLuenbergerObserver): xhat_k = x0 + Phi (xhat_{k-1} - x0)\n"
        "+ Gu (u_{k-1} - u0) + Gy (y_{k-1} - C x0). Exact when the torque applies for the\n"
        "whole period.";
  } else {
    const linear::DiscreteModel z = linear::ZeroOrderHold(lin.sys.A, lin.sys.B, sample_time);
    o.tables += unit.Table("obs_A", nx + nx, z.Ad) + unit.Table("obs_B", nx + nu, z.Bd) +
                unit.Table("obs_L", nx + nu, L);
    o.form = current
                 ? "a direct discrete design, current form (sim::DiscreteLuenbergerObserver):\n"
                   "xbar_k = x0 + Ad (xhat_{k-1} - x0) + Bd (u_{k-1} - u0),\n"
                   "xhat_k = xbar_k + L (y_k - C xbar_k); at the first sample\n"
                   "xhat_0 = xhat0 + L (y_0 - C xhat0)."
                 : "a direct discrete design, predictor form (sim::DiscreteLuenbergerObserver):\n"
                   "xhat_k = x0 + Ad (xhat_{k-1} - x0) + Bd (u_{k-1} - u0)\n"
                   "+ L (y_{k-1} - C xhat_{k-1}).";
  }
  internal::TemplateData data;
  data.set("zoh", !direct);
  data.set("current", current);
  o.functions = unit.Render("linear/observer.c", data);
  o.provenance = fmt::format("Gain L:\n{}Error poles of the design: {}\n", MatrixText(r.L),
                             linear::FormatComplexList(r.poles));
  return o;
}

}  // namespace armctl::codegen::kinds
