// The scenario's spelling of the fuzzy module's kinds (one place, with no dependency on the
// LMI solvers: scenario loading and the fuzzer link only this).

#include "armctl/fuzzy/fuzzy_loop.hpp"
#include "armctl/fuzzy/pdc_design.hpp"
#include "armctl/fuzzy/ts_model.hpp"

namespace armctl::fuzzy {

const char* ToString(TsModelKind kind) {
  switch (kind) {
    case TsModelKind::kThesis:
      return "thesis";
    case TsModelKind::kExact:
      return "exact";
    case TsModelKind::kNaive:
      return "naive";
  }
  return "?";
}

const char* ToString(PdcConditions conditions) {
  return conditions == PdcConditions::kTuan2001 ? "tuan2001" : "thesis";
}

const char* ToString(PremiseSource source) {
  return source == PremiseSource::kPlant ? "plant" : "estimate";
}

}  // namespace armctl::fuzzy
