#pragma once

#include <filesystem>
#include <string_view>

namespace armctl::io {

/// Writes `content` to `path` so that readers see either the old file or the whole new one:
/// the bytes go to a temporary file in the same folder, which is then renamed over `path`.
/// On failure nothing is left behind. @throws std::runtime_error naming the path and cause.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

}  // namespace armctl::io
