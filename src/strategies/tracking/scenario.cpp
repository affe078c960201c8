// What the model-based tracking kinds' readers share: per-joint keys, the refusal of a discrete
// design, and a failed gain check as the refusal of its key.

#include "strategies/scenario.hpp"

#include <fmt/format.h>

#include "scenario/toml_text.hpp"

namespace armctl::scenario::kinds {

Eigen::VectorXd RequirePerJoint(TableReader& reader, std::string_view key, Eigen::Index n,
                                std::string_view type) {
  auto v = reader.NumberOrList(key, n, "per joint");
  if (!v)
    reader.Fail(key, fmt::format("required for type \"{}\" (a number, or {} numbers)", type, n));
  return *v;
}

void RequireContinuousLaw(TableReader& reader, const ReadContext& context, std::string_view type) {
  if (context.discrete) {
    reader.Fail("sample_time", fmt::format("\"{}\" is a continuous law: a simulation's "
                                           "sample_time runs it digitally",
                                           type));
  }
}

void FailGains(TableReader& reader, const std::string& why) {
  const size_t colon = why.find(':');
  if (colon == std::string::npos) reader.Fail("type", why);
  const size_t start = why.find_first_not_of(' ', colon + 1);
  reader.Fail(why.substr(0, colon), why.substr(start == std::string::npos ? colon + 1 : start));
}

std::string PerJointToml(std::string_view key, const Eigen::VectorXd& v, std::string_view unit) {
  return fmt::format("{} = {}{}\n", key, internal::VectorToToml(v),
                     unit.empty() ? std::string() : fmt::format("  # {}", unit));
}

}  // namespace armctl::scenario::kinds
