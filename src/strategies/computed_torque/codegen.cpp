// The C of a "computed-torque" controller: the arm's inverse dynamics with a PD or PID outer
// loop (computed_torque/law.c on tracking/chain.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::ComputedTorqueDesignOn& r) {
  const control::ComputedTorqueGains& g = r.gains;
  const std::string dim = fmt::format("[{}]", g.Kp.size());
  const bool integral = g.Ki.size() > 0;
  TrackingLawC law;
  law.law_template = "computed_torque/law.c";
  law.inverse_dynamics = true;
  law.tables = unit.Table("Kp", dim, g.Kp) + unit.Table("Kd", dim, g.Kd) +
               (integral ? unit.Table("Ki", dim, g.Ki) : "");
  law.data.set("integral", integral);
  law.provenance = fmt::format(
      "Computed torque: u = ID(q, qd, a) + F(qd), a = qdd_d - Kd (qd - qd_d) - Kp (q - q_d){}\n"
      "Kp = [{}] 1/s^2, Kd = [{}] 1/s{}\n",
      integral ? " - Ki w,\nw' = q - q_d (the integral of the position error)" : "",
      fmt::join(g.Kp, ", "), fmt::join(g.Kd, ", "),
      integral ? fmt::format(", Ki = [{}] 1/s^3", fmt::join(g.Ki, ", ")) : "");
  law.state_doc = "the integral of q - q_d per joint, rad s";
  return TrackingFeedback(unit, d, r.on, law);
}

}  // namespace armctl::codegen::kinds
