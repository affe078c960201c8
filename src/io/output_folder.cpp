#include "armctl/io/output_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

namespace armctl::io {

namespace fs = std::filesystem;

namespace {

// The marker names armctl has written: the current one and that of earlier reports.
constexpr const char* kLegacyMarker = ".armctl-report";
constexpr std::string_view kMarkerText = "written by armctl";

// Staging folders of this process not yet committed (for the signal thread).
std::mutex g_registry_mutex;
std::set<fs::path>& Registry() {
  static std::set<fs::path> registry;
  return registry;
}

void Register(const fs::path& p) {
  const std::lock_guard lock(g_registry_mutex);
  Registry().insert(p);
}

void Unregister(const fs::path& p) {
  const std::lock_guard lock(g_registry_mutex);
  Registry().erase(p);
}

std::string Errno() { return std::strerror(errno); }

// Writes all of `content` to fd; on failure closes fd and throws naming `path`.
void WriteAll(int fd, std::string_view content, const fs::path& path) {
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string reason = n < 0 ? Errno() : std::string("no progress");
      ::close(fd);
      throw FilesystemError(path, fmt::format("cannot write ({})", reason));
    }
    done += static_cast<size_t>(n);
  }
}

// True when `p` is a regular file (not a symlink) whose content starts with kMarkerText.
bool IsMarker(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(p, ec))) return false;
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  char buffer[64] = {0};
  const ssize_t n = ::read(fd, buffer, sizeof(buffer) - 1);
  ::close(fd);
  return n >= static_cast<ssize_t>(kMarkerText.size()) &&
         std::string_view(buffer, kMarkerText.size()) == kMarkerText;
}

// An existing folder that armctl may replace: empty, or holding its marker.
bool IsReplaceable(const fs::path& dir, std::string* why) {
  std::error_code ec;
  const bool empty = fs::is_empty(dir, ec);
  if (ec) {
    *why = fmt::format("cannot be read ({})", ec.message());
    return false;
  }
  if (empty || IsMarker(dir / kOutputMarker) || IsMarker(dir / kLegacyMarker)) return true;
  *why = fmt::format(
      "exists and was not written by armctl (no {} marker): armctl replaces only its own or "
      "empty folders",
      kOutputMarker);
  return false;
}

// True when `p` is `of` or one of its ancestors (both absolute and normalised).
bool IsSelfOrAncestor(const fs::path& p, fs::path of) {
  while (true) {
    if (p == of) return true;
    if (of == of.root_path() || !of.has_relative_path()) return false;
    of = of.parent_path();
  }
}

// The process id in a staging name ".<name>.tmp-<pid>-XXXXXX", or 0.
long StagingPid(const std::string& entry, const std::string& prefix) {
  if (entry.rfind(prefix, 0) != 0) return 0;
  const std::string rest = entry.substr(prefix.size());
  char* end = nullptr;
  const long pid = std::strtol(rest.c_str(), &end, 10);
  if (end == rest.c_str() || *end != '-' || pid <= 0) return 0;
  return pid;
}

// Removes staging folders of `name` beside it whose process is gone.
void RemoveStale(const fs::path& parent, const std::string& name) {
  const std::string prefix = fmt::format(".{}.tmp-", name);
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = StagingPid(it->path().filename().string(), prefix);
    if (pid == 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // still running
    std::error_code type_ec;
    if (!fs::is_directory(fs::symlink_status(it->path(), type_ec))) continue;
    std::error_code rm_ec;
    fs::remove_all(it->path(), rm_ec);  // best effort: a stale folder that stays is harmless
  }
}

}  // namespace

FilesystemError::FilesystemError(const fs::path& path, const std::string& reason)
    : std::runtime_error(fmt::format("{}: {}", path.string(), reason)), path_(path) {}

std::string OutputFolderRefusal(const fs::path& target) {
  if (target.empty()) return "the output folder is empty";
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(target, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {
    return fmt::format("cannot be inspected ({})", ec.message());
  }
  const bool exists = fs::exists(status);
  if (fs::is_symlink(status)) return "is a symbolic link: armctl never writes through one";
  if (exists && !fs::is_directory(status)) return "exists and is not a folder";

  const fs::path absolute = fs::weakly_canonical(fs::absolute(target, ec), ec);
  if (ec) return fmt::format("cannot be resolved ({})", ec.message());
  if (absolute == absolute.root_path()) return "is the root folder";
  const fs::path cwd = fs::canonical(fs::current_path(ec), ec);
  if (!ec && IsSelfOrAncestor(absolute, cwd)) {
    return "is the working folder or one of its ancestors";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    std::error_code home_ec;
    const fs::path h = fs::canonical(home, home_ec);
    if (!home_ec && IsSelfOrAncestor(absolute, h)) {
      return "is the home folder or one of its ancestors";
    }
  }
  if (exists) {
    std::string why;
    if (!IsReplaceable(target, &why)) return why;
  }
  return {};
}

OutputFolder::OutputFolder(fs::path target, std::string what)
    : target_(std::move(target)), what_(std::move(what)) {
  if (std::string why = OutputFolderRefusal(target_); !why.empty()) {
    throw FilesystemError(target_, why);
  }
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw FilesystemError(parent, fmt::format("cannot create it ({})", ec.message()));
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    throw FilesystemError(parent, fmt::format("not writable ({})", Errno()));
  }
  const std::string name = target_.filename().string();
  RemoveStale(parent, name);
  std::string pattern =
      (parent / fmt::format(".{}.tmp-{}-XXXXXX", name, static_cast<long>(::getpid()))).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw FilesystemError(parent, fmt::format("cannot create a folder in it ({})", Errno()));
  }
  staging_ = pattern;
  Register(staging_);
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // our own staging folder; nothing else is touched
  Unregister(staging_);
}

void OutputFolder::Write(const fs::path& relative, std::string_view content) const {
  const fs::path path = staging_ / relative;
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec)
    throw FilesystemError(path.parent_path(), fmt::format("cannot create ({})", ec.message()));
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) throw FilesystemError(path, fmt::format("cannot write ({})", Errno()));
  WriteAll(fd, content, path);
  if (::close(fd) != 0) throw FilesystemError(path, fmt::format("cannot write ({})", Errno()));
}

void OutputFolder::Commit() {
  Write(kOutputMarker, fmt::format("{} {}\n", kMarkerText, what_));
  // The target is checked again: it may have changed while the work ran.
  if (std::string why = OutputFolderRefusal(target_); !why.empty()) {
    throw FilesystemError(target_, why);
  }
  // Nothing there yet: a plain rename that never replaces.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) == 0) {
    committed_ = true;
    Unregister(staging_);
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY) {
    throw FilesystemError(target_,
                          fmt::format("cannot move the new folder into place ({})", Errno()));
  }
  // An armctl folder (or an empty one) is there: swap atomically, then remove what came out,
  // after checking once more that it is armctl's.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
    throw FilesystemError(target_, fmt::format("cannot replace it ({})", Errno()));
  }
  std::string why;
  if (!IsReplaceable(staging_, &why)) {
    // Someone put a foreign folder there meanwhile: give it back untouched.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      committed_ = true;  // the staging path now holds the foreign folder: never remove it
      Unregister(staging_);
      throw FilesystemError(target_, fmt::format("was replaced by a foreign folder during the run, "
                                                 "which is now at {} ({})",
                                                 staging_.string(), Errno()));
    }
    throw FilesystemError(target_, why);
  }
  committed_ = true;
  Unregister(staging_);
  std::error_code ec;
  fs::remove_all(staging_, ec);  // the replaced armctl folder, renamed to our staging name
  if (ec) {
    throw FilesystemError(staging_, fmt::format("the new folder is in place, but the old one "
                                                "could not be removed ({})",
                                                ec.message()));
  }
}

std::string NewFileRefusal(const fs::path& path) {
  std::error_code ec;
  if (path.empty() || !path.has_filename()) return "names no file";
  if (fs::symlink_status(path, ec).type() != fs::file_type::not_found) {
    return "exists; armctl writes a new file and never replaces one";
  }
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    return fmt::format("its folder {} does not exist", parent.string());
  }
  return {};
}

void WriteNewFile(const fs::path& path, std::string_view content) {
  if (std::string why = NewFileRefusal(path); !why.empty()) throw FilesystemError(path, why);
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string pattern = (parent / fmt::format(".{}.tmp-{}-XXXXXX", path.filename().string(),
                                              static_cast<long>(::getpid())))
                            .string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0)
    throw FilesystemError(parent, fmt::format("cannot create a file in it ({})", Errno()));
  const fs::path staging = pattern;
  Register(staging);
  struct Cleanup {  // our own temporary file, unless it was renamed into place
    const fs::path& staging;
    bool keep = false;
    ~Cleanup() {
      if (!keep) ::unlink(staging.c_str());
      Unregister(staging);
    }
  } cleanup{staging};
  WriteAll(fd, content, path);
  const bool readable = ::fchmod(fd, 0644) == 0;  // mkstemp's 0600 is for the staging alone
  if (::close(fd) != 0 || !readable) {
    throw FilesystemError(path, fmt::format("cannot write ({})", Errno()));
  }
  if (::renameat2(AT_FDCWD, staging.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE) != 0) {
    throw FilesystemError(path, errno == EEXIST
                                    ? std::string("appeared during the run; it is left as it is")
                                    : fmt::format("cannot move the file into place ({})", Errno()));
  }
  cleanup.keep = true;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream content;
  if (in) content << in.rdbuf();
  if (!in || in.bad()) throw FilesystemError(path, "cannot be read");
  return content.str();
}

void RemoveStagingFolders() {
  const std::lock_guard lock(g_registry_mutex);
  for (const fs::path& p : Registry()) {
    for (int attempt = 0; attempt < 3; ++attempt) {
      std::error_code ec;
      fs::remove_all(p, ec);
      if (!ec && !fs::exists(p, ec)) break;
    }
  }
  Registry().clear();
}

}  // namespace armctl::io
