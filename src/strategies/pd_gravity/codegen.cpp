// The C of a "pd-gravity" controller: u = G(q) - Kp (q - q*) - Kd dq (pd_gravity/feedback.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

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

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::ChainPdGravityDesignOn& r) {
  const std::string dim = fmt::format("[{}]", r.gains.kp.size());
  TrackingLawC law;
  law.law_template = "pd_gravity/chain_law.c";
  law.tables = unit.Table("kp", dim, r.gains.kp) + unit.Table("kd", dim, r.gains.kd);
  law.provenance = fmt::format(
      "PD plus gravity compensation on the arm's chain: u = G(q) - Kp (q - q_d) - Kd (qd - qd_d),\n"
      "globally asymptotically stable at a fixed target on the exact model (Takegaki-Arimoto).\n"
      "Kp = [{}] N m/rad, Kd = [{}] N m s/rad\n",
      fmt::join(r.gains.kp, ", "), fmt::join(r.gains.kd, ", "));
  return TrackingFeedback(unit, d, r.on, law);
}

}  // namespace armctl::codegen::kinds
