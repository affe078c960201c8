#pragma once

// Output folders that armctl writes whole, and may replace only when it wrote them.
//
// A command that writes a folder (reproduce, simulate --out, sweep --out) builds it under a
// staging name beside the target (`.<name>.tmp-<pid>-XXXXXX`) and swaps it into place at the
// end (renameat2 with RENAME_EXCHANGE, or RENAME_NOREPLACE when there is nothing yet). An
// interrupted run leaves no half folder; a later run removes stale staging folders of dead
// processes.
//
// What may be replaced: only an empty folder, or a folder holding armctl's marker file
// (kOutputMarker, which lists the files armctl wrote) and nothing else: a file the user added
// in it makes it foreign. A file, a symlink, a foreign folder, "/", the working folder, the home
// folder and every ancestor of either are refused before any work starts, and nothing is
// touched. The folders armctl creates on the way to the target are removed again when nothing
// is written; the target gets the permissions the umask gives a new folder.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armctl::io {

/// A filesystem problem caused by a path the user gave or by the machine (unwritable, full,
/// busy, not armctl's): what() is one line naming the path and the reason. The CLI maps it to
/// exit code 2.
class FilesystemError : public std::runtime_error {
 public:
  FilesystemError(const std::filesystem::path& path, const std::string& reason);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Name of the marker file that identifies a folder written by armctl.
inline constexpr const char* kOutputMarker = ".armctl-output";

/// The folder a path names, the one form every check and write uses: lexically normal, without
/// a trailing separator ("out/" and "out/." are "out").
std::filesystem::path NormalizedOutputPath(const std::filesystem::path& path);

/// Why `target` may not be written as an output folder, or an empty string when it may.
/// Checks the rules above without changing anything.
std::string OutputFolderRefusal(const std::filesystem::path& target);

class OutputFolder {
 public:
  /// Checks `target` (see above), removes stale staging folders of dead armctl processes beside
  /// it, creates the parent folders if needed and the staging folder.
  /// `what` names the command in the marker file ("reproduce").
  /// @throws FilesystemError naming the path and the reason; nothing is changed then.
  OutputFolder(const std::filesystem::path& target, std::string what);
  /// Removes the staging folder unless Commit() succeeded.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  /// Where the files go until Commit().
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }

  /// Writes `content` to staging()/relative (folders created). @throws FilesystemError.
  void Write(const std::filesystem::path& relative, std::string_view content) const;

  /// Writes the marker and swaps the staging folder into place; the folder it replaces (which
  /// is re-checked to be armctl's or empty) is removed. @throws FilesystemError; the target is
  /// then as it was.
  void Commit();

 private:
  void CreateParents(const std::filesystem::path& parent);
  void RemoveCreatedParents();

  std::filesystem::path target_;
  std::filesystem::path staging_;
  std::string what_;
  std::vector<std::filesystem::path> created_parents_;  ///< innermost first
  bool committed_ = false;
};

/// Writes `content` to a new file at `path` (armctl excite --out FILE): staged beside it under
/// a temporary name and renamed into place only if nothing is at `path` by then, so an existing
/// file (or folder, or link) is never replaced and an interrupted run leaves no half file. The
/// parent folder must exist. @throws FilesystemError naming the path and the reason.
void WriteNewFile(const std::filesystem::path& path, std::string_view content);

/// Why WriteNewFile would refuse `path` now (something is there, no parent folder), or an
/// empty string.
std::string NewFileRefusal(const std::filesystem::path& path);

/// The whole content of a regular file (a figure, a log). @throws FilesystemError when it
/// cannot be read.
std::string ReadFile(const std::filesystem::path& path);

/// Removes every staging folder of this process that is not committed yet. Async-signal use is
/// not safe: call it from a normal thread (the CLI's signal thread does).
void RemoveStagingFolders();

}  // namespace armctl::io
