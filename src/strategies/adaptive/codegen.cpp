// The C of an "adaptive" controller: Slotine-Li's adaptive law, its estimates of the arm's base
// parameters updated at every sample (adaptive/law.c on tracking/chain.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::AdaptiveDesignOn& r) {
  const control::AdaptiveGains& g = r.gains;
  const std::string dim = fmt::format("[{}]", g.lambda.size());
  const std::string base_dim = fmt::format("[{}]", g.gamma.size());
  TrackingLawC law;
  law.law_template = "adaptive/law.c";
  law.rnea = false;
  law.slotine_li = true;
  law.regressor = true;
  law.tables = unit.Table("lambda", dim, g.lambda) + unit.Table("Kd", dim, g.Kd) +
               unit.Table("gamma", base_dim, g.gamma) +
               fmt::format("static const int {}_base_index{} = {{{}}};\n", unit.name(), base_dim,
                           fmt::join(r.base.independent, ", "));
  law.provenance = fmt::format(
      "Adaptive (Slotine-Li): u = Y(q, qd, v, a) w + F(qd) - Kd s, w' = -Gamma Y' s, with\n"
      "v = qd_d - Lambda e, a = qdd_d - Lambda e', s = e' + Lambda e, e = q - q_d, and w the\n"
      "estimates of the arm's {} base parameters: {}\n"
      "lambda = [{}] 1/s, Kd = [{}] N m s/rad, gamma = [{}]\n",
      r.base.rank, fmt::join(r.base.names, ", "), fmt::join(g.lambda, ", "), fmt::join(g.Kd, ", "),
      fmt::join(g.gamma, ", "));
  law.state_doc = "the base parameters' estimates, in the order above";
  return TrackingFeedback(unit, d, r.on, law);
}

}  // namespace armctl::codegen::kinds
