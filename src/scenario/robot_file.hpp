#pragma once

// The arm file of a [robot] table, read by its format: the seam between the scenario's reader
// and the readers of arm files (the fuzz harness links a URDF-only one, without MuJoCo).

#include <filesystem>
#include <string_view>

#include "armctl/model/serial_chain.hpp"

namespace armctl::scenario::internal {

/// The chain of `path` read as `format`, "urdf" (model/urdf.hpp) or "mjcf" (MuJoCo).
/// @throws std::invalid_argument with the reader's one-line message.
model::SerialChain ReadRobotFile(std::string_view format, const std::filesystem::path& path);

}  // namespace armctl::scenario::internal
