// The C of a "pd-gravity" controller: u = G(q) - Kp (q - q*) - Kd dq (pd_gravity/feedback.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>

#include "armctl/model/arm_dynamics.hpp"

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::PdGravityDesignOn& r) {
  const control::PdGravityResult& pd = r.pd;
  FeedbackC c;
  c.gravity = true;
  c.tables = unit.Table("ctrl_gravity", "[2]", model::GravityCoefficients(r.arm)) +
             unit.Table("kp", "[2]", pd.gains.kp) + unit.Table("kd", "[2]", pd.gains.kd) +
             unit.Table("target", "[2]", pd.target);
  c.functions = unit.Render("pd_gravity/feedback.c", {});
  c.operating_torque = model::GravityVector(r.arm, d.operating_point().head<2>());
  c.provenance = fmt::format(
      "PD plus gravity compensation: u = G(q) - Kp (q - q*) - Kd dq, globally\n"
      "asymptotically stable on the exact model (Takegaki-Arimoto).\n"
      "Kp = diag({}, {}) N m/rad, Kd = diag({}, {}) N m s/rad, q* = [{}, {}] rad\n",
      pd.gains.kp(0), pd.gains.kp(1), pd.gains.kd(0), pd.gains.kd(1), pd.target(0), pd.target(1));
  c.provenance += PolesText(d, "of its linearisation at q*");
  return c;
}

}  // namespace armctl::codegen::kinds
