#pragma once

// A scenario is a whole study in one TOML file: the plant, and (in later modules) the
// controllers, observers and simulations run on it. See README.md for the format.

#include <filesystem>
#include <string>
#include <string_view>

#include "armctl/model/arm_parameters.hpp"
#include "armctl/scenario/scenario_error.hpp"

namespace armctl::scenario {

struct Scenario {
  std::string name = "unnamed";  ///< short identifier, used in reports
  std::string description;       ///< free text
  model::ArmParameters plant;    ///< the [plant] table, defaults from Table 2.2
  std::string source;            ///< where it was read from, for messages
};

/// Parses scenario text. `source_name` is used in error messages.
/// @throws ScenarioError naming file, line, key and reason for any bad input: TOML syntax,
///         unknown keys, wrong types, non-finite numbers, out-of-range parameters.
Scenario ParseScenario(std::string_view text, std::string_view source_name);

/// Reads and parses a scenario file. @throws ScenarioError, also when it cannot be read.
Scenario LoadScenarioFile(const std::filesystem::path& path);

/// The thesis scenario (scenarios/thesis.toml) as compiled into the library.
std::string_view ThesisScenarioText();

/// ParseScenario(ThesisScenarioText(), ...).
Scenario ThesisScenario();

/// The resolved scenario, every default filled in, as TOML that ParseScenario reads back to
/// the same study.
std::string ToToml(const Scenario& scenario);

}  // namespace armctl::scenario
