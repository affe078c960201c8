#include "armctl/scenario/scenario_error.hpp"

#include <fmt/format.h>

#include <utility>

namespace armctl::scenario {

namespace {

std::string Compose(const std::string& file, int line, const std::string& key,
                    const std::string& reason) {
  std::string where = file;
  if (line > 0) where += fmt::format(":{}", line);
  if (!key.empty()) return fmt::format("{}: {}: {}", where, key, reason);
  return fmt::format("{}: {}", where, reason);
}

}  // namespace

ScenarioError::ScenarioError(std::string file, int line, std::string key, std::string reason)
    : std::invalid_argument(Compose(file, line, key, reason)),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

}  // namespace armctl::scenario
