// The C of a "sliding-mode" controller: the arm's inverse dynamics with the switching term in
// its boundary layer (sliding_mode/law.c on tracking/chain.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::SlidingModeDesignOn& r) {
  const control::SlidingModeGains& g = r.gains;
  const std::string dim = fmt::format("[{}]", g.lambda.size());
  TrackingLawC law;
  law.law_template = "sliding_mode/law.c";
  law.inverse_dynamics = true;
  law.tables = unit.Table("lambda", dim, g.lambda) + unit.Table("eta", dim, g.eta) +
               unit.Table("boundary_layer", dim, g.boundary_layer);
  law.provenance = fmt::format(
      "Sliding mode: s = (qd - qd_d) + Lambda (q - q_d), u = ID(q, qd, a) + F(qd),\n"
      "a = qdd_d - Lambda (qd - qd_d) - eta sat(s / phi)\n"
      "lambda = [{}] 1/s, eta = [{}] rad/s^2, phi = [{}] rad/s\n",
      fmt::join(g.lambda, ", "), fmt::join(g.eta, ", "), fmt::join(g.boundary_layer, ", "));
  return TrackingFeedback(unit, d, r.on, law);
}

}  // namespace armctl::codegen::kinds
