#pragma once

// A [robot] scenario for tests: the text's tables under a [robot] that names one of the shipped
// arms (scenarios/arms/), read as if the scenario were in scenarios/.

#include <fmt/format.h>

#include <filesystem>
#include <string>

#include "armctl/scenario/scenario.hpp"
#include "support/random_chain.hpp"

namespace armctl::testing {

/// `tables` under `[robot] FORMAT = "arms/ARM"`.
inline scenario::Scenario RobotScenario(const char* arm, const std::string& tables,
                                        const char* format = "urdf") {
  const std::filesystem::path source = ArmFile(arm).parent_path().parent_path() / "robot.toml";
  return scenario::ParseScenario(fmt::format("[robot]\n{} = \"arms/{}\"\n{}", format, arm, tables),
                                 source.string());
}

}  // namespace armctl::testing
