// The C of a "passivity" controller: Slotine-Li's passivity-based law on the arm's generated
// dynamics (passivity/law.c on tracking/chain.c).

#include "strategies/codegen.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace armctl::codegen::kinds {

FeedbackC FeedbackOf(const UnitText& unit, const study::ControllerDesign& d,
                     const study::PassivityDesignOn& r) {
  const control::PassivityGains& g = r.gains;
  const std::string dim = fmt::format("[{}]", g.lambda.size());
  TrackingLawC law;
  law.law_template = "passivity/law.c";
  law.slotine_li = true;
  law.tables = unit.Table("lambda", dim, g.lambda) + unit.Table("Kd", dim, g.Kd);
  law.provenance = fmt::format(
      "Passivity-based (Slotine-Li): u = M a + C(q, qd) v + D v + G + F(qd) - Kd s, with\n"
      "v = qd_d - Lambda e, a = qdd_d - Lambda e', s = e' + Lambda e, e = q - q_d\n"
      "lambda = [{}] 1/s, Kd = [{}] N m s/rad\n",
      fmt::join(g.lambda, ", "), fmt::join(g.Kd, ", "));
  return TrackingFeedback(unit, d, r.on, law);
}

}  // namespace armctl::codegen::kinds
