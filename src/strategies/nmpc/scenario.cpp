// The "nmpc" kind's keys: the "mpc" kind's (mpc/scenario.cpp), read by its reader.

#include "strategies/scenario.hpp"

namespace armctl::scenario::kinds {

KindRules Rules(Tag<NmpcSpec>, Role role) {
  KindRules r = Rules(Tag<MpcSpec>{}, role);
  r.type = "nmpc";
  return r;
}

NmpcSpec Read(TableReader& reader, Tag<NmpcSpec>, const ReadContext& context) {
  return NmpcSpec{ReadMpcKeys(reader, context, "nmpc")};
}

std::string ToToml(const NmpcSpec& spec) { return ToToml(static_cast<const MpcSpec&>(spec)); }

}  // namespace armctl::scenario::kinds
