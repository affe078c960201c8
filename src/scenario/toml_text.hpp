#pragma once

// Values as TOML text that ParseScenario reads back to the same values (scenario_toml.cpp):
// what every part of `armctl scenario`'s output, a kind's keys included, is written with.

#include <Eigen/Core>
#include <string>

namespace armctl::scenario::internal {

/// A string as a TOML basic string: quotes, backslashes and every control character escaped,
/// so no content can end the string or start a table.
std::string TomlValue(const std::string& value);
/// A float in its shortest form that reads back to the same double, always a TOML float.
std::string TomlValue(double value);
std::string VectorToToml(const Eigen::Ref<const Eigen::VectorXd>& v);
/// A matrix: its diagonal when it is diagonal, else rows.
std::string MatrixToToml(const Eigen::MatrixXd& M);
/// Poles: real ones as numbers, complex ones as "a+bj" strings.
std::string PolesToToml(const Eigen::VectorXcd& poles);

}  // namespace armctl::scenario::internal
