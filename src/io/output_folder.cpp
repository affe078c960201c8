#include "armctl/io/output_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

namespace armctl::io {

namespace fs = std::filesystem;

namespace {

// The marker names armctl has written: the current one and that of earlier reports.
constexpr const char* kLegacyMarker = ".armctl-report";
constexpr std::string_view kMarkerText = "written by armctl";
// The marker's list of the files armctl wrote follows this line.
constexpr std::string_view kMarkerFiles = "\nfiles:\n";
// In a marker's list: the marker lists nothing (an earlier armctl's). Not a file name.
constexpr std::string_view kUnlisted = "\n";
// A marker longer than this is not armctl's (its lists are of figures and tables: kilobytes).
constexpr size_t kMaxMarkerBytes = size_t{1} << 20;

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

// The files a marker lists (one relative path per line after kMarkerFiles), or nullopt when
// `p` is no marker of armctl's.
std::optional<std::set<std::string>> MarkerFiles(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(p, ec))) return std::nullopt;
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return std::nullopt;
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = ::read(fd, buffer, sizeof(buffer))) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 || text.size() > kMaxMarkerBytes) {
      ::close(fd);
      return std::nullopt;
    }
    text.append(buffer, static_cast<size_t>(n));
  }
  ::close(fd);
  if (!text.starts_with(kMarkerText)) return std::nullopt;
  std::set<std::string> files;
  const size_t list = text.find(kMarkerFiles);
  if (list == std::string::npos) {
    files.insert(std::string(kUnlisted));  // an earlier armctl's
    return files;
  }
  std::istringstream lines(text.substr(list + kMarkerFiles.size()));
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty()) files.insert(line);
  }
  return files;
}

// The first entry under `dir` that is not among `files` (regular files, relative paths) nor a
// folder on the way to one of them, or "" when there is none; *unreadable says why `dir` could
// not be read through (then nothing may be replaced either).
std::string ForeignEntry(const fs::path& dir, const std::set<std::string>& files,
                         std::string* unreadable) {
  std::set<std::string> folders;
  for (const std::string& f : files) {
    for (fs::path up = fs::path(f).parent_path(); !up.empty(); up = up.parent_path()) {
      folders.insert(up.string());
    }
  }
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::string relative = it->path().lexically_relative(dir).string();
    if (relative == kOutputMarker || relative == kLegacyMarker) continue;
    std::error_code type_ec;
    const fs::file_status status = it->symlink_status(type_ec);
    const bool listed = fs::is_directory(status)
                            ? folders.contains(relative)
                            : fs::is_regular_file(status) && files.contains(relative);
    if (!listed) return relative;
  }
  if (ec) *unreadable = ec.message();
  return {};
}

// An existing folder that armctl may replace: empty, or holding its marker and nothing but the
// files the marker lists.
bool IsReplaceable(const fs::path& dir, std::string* why) {
  std::error_code ec;
  const bool empty = fs::is_empty(dir, ec);
  if (ec) {
    *why = fmt::format("cannot be read ({})", ec.message());
    return false;
  }
  if (empty) return true;
  std::optional<std::set<std::string>> files = MarkerFiles(dir / kOutputMarker);
  if (!files) files = MarkerFiles(dir / kLegacyMarker);
  if (!files) {
    *why = fmt::format(
        "exists and was not written by armctl (no {} marker): armctl replaces only its own or "
        "empty folders",
        kOutputMarker);
    return false;
  }
  if (files->contains(std::string(kUnlisted))) {
    *why =
        "was written by an earlier armctl, whose marker does not list its files: armctl "
        "cannot tell them from yours (move or remove the folder)";
    return false;
  }
  std::string unreadable;
  const std::string foreign = ForeignEntry(dir, *files, &unreadable);
  if (!unreadable.empty()) {
    *why = fmt::format("cannot be read through ({}): armctl replaces only what it can see",
                       unreadable);
    return false;
  }
  if (!foreign.empty()) {
    *why = fmt::format(
        "holds {}, which armctl did not write: armctl replaces a folder of its own only when it "
        "holds nothing else (move it, or choose another folder)",
        foreign);
    return false;
  }
  return true;
}

// The regular files under `dir`, relative, one per line (the marker's list).
std::string FileList(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (fs::is_regular_file(it->symlink_status(type_ec))) {
      files.push_back(it->path().lexically_relative(dir).string());
    }
  }
  if (ec) throw FilesystemError(dir, fmt::format("cannot be listed ({})", ec.message()));
  std::sort(files.begin(), files.end());
  std::string out;
  for (const std::string& f : files) out += f + "\n";
  return out;
}

// The permissions the umask gives a new folder (mkdtemp's are 0700). The umask is read from
// /proc (reading it with umask() would change it for a moment, for every thread).
fs::perms NewFolderPermissions() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.starts_with("Umask:")) {
      const unsigned long mask = std::strtoul(line.c_str() + 6, nullptr, 8);
      return static_cast<fs::perms>(0777UL & ~mask);
    }
  }
  return static_cast<fs::perms>(0755);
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

fs::path NormalizedOutputPath(const fs::path& path) {
  fs::path p = path.lexically_normal();
  while (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  return p;
}

std::string OutputFolderRefusal(const fs::path& given) {
  if (given.empty()) return "an empty path: name the folder to write into";
  const fs::path target = NormalizedOutputPath(given);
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

OutputFolder::OutputFolder(const fs::path& target, std::string what)
    : target_(NormalizedOutputPath(target)), what_(std::move(what)) {
  if (std::string why = OutputFolderRefusal(target_); !why.empty()) {
    throw FilesystemError(target_, why);
  }
  const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
  CreateParents(parent);
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    const std::string reason = Errno();
    RemoveCreatedParents();
    throw FilesystemError(parent, fmt::format("not writable ({})", reason));
  }
  const std::string name = target_.filename().string();
  RemoveStale(parent, name);
  std::string pattern =
      (parent / fmt::format(".{}.tmp-{}-XXXXXX", name, static_cast<long>(::getpid()))).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    const std::string reason = Errno();
    RemoveCreatedParents();
    throw FilesystemError(parent, fmt::format("cannot create a folder in it ({})", reason));
  }
  staging_ = pattern;
  Register(staging_);
  std::error_code ec;
  fs::permissions(staging_, NewFolderPermissions(), ec);
  if (ec) {
    std::error_code cleanup;
    fs::remove(staging_, cleanup);  // our own, empty staging folder
    Unregister(staging_);
    RemoveCreatedParents();
    throw FilesystemError(staging_, fmt::format("cannot set its permissions ({})", ec.message()));
  }
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // our own staging folder; nothing else is touched
  Unregister(staging_);
  RemoveCreatedParents();
}

void OutputFolder::CreateParents(const fs::path& parent) {
  // The missing ancestors, outermost last, so that they can be removed innermost first.
  std::error_code ec;
  for (fs::path up = parent; !up.empty() && up != up.root_path(); up = up.parent_path()) {
    if (fs::exists(fs::symlink_status(up, ec))) break;
    created_parents_.push_back(up);
  }
  fs::create_directories(parent, ec);
  if (ec) {
    const std::string reason = ec.message();
    RemoveCreatedParents();
    throw FilesystemError(parent, fmt::format("cannot create it ({})", reason));
  }
}

void OutputFolder::RemoveCreatedParents() {
  // rmdir removes a folder only when it is empty: never anything another process put there.
  for (const fs::path& p : created_parents_) {
    if (::rmdir(p.c_str()) != 0) break;
  }
  created_parents_.clear();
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
  const std::string files = FileList(staging_);
  Write(kOutputMarker, fmt::format("{} {}{}{}", kMarkerText, what_, kMarkerFiles, files));
  // The target is checked again: it may have changed while the work ran.
  if (std::string why = OutputFolderRefusal(target_); !why.empty()) {
    throw FilesystemError(target_, why);
  }
  // Nothing there yet: a plain rename that never replaces.
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_NOREPLACE) == 0) {
    committed_ = true;
    created_parents_.clear();
    Unregister(staging_);
    return;
  }
  if (errno != EEXIST && errno != ENOTEMPTY) {
    throw FilesystemError(target_,
                          fmt::format("cannot move the new folder into place ({})", Errno()));
  }
  // An armctl folder (or an empty one) is there: swap atomically, then remove what came out,
  // after checking once more that it is armctl's. From the swap on, the staging path holds
  // the folder that was at the target: the signal thread must not remove it.
  Unregister(staging_);
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
    const std::string reason = Errno();
    Register(staging_);  // still our staging folder
    throw FilesystemError(target_, fmt::format("cannot replace it ({})", reason));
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
    Register(staging_);  // ours again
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
  const fs::file_type type = fs::symlink_status(path, ec).type();
  if (ec && ec != std::errc::no_such_file_or_directory) {
    return fmt::format("cannot be written ({})", ec.message());  // too long, a loop, a file
  }
  if (type != fs::file_type::not_found) {
    return "exists; armctl writes a new file and never replaces one";
  }
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    return ec && ec != std::errc::no_such_file_or_directory
               ? fmt::format("its folder {} cannot be used ({})", parent.string(), ec.message())
               : fmt::format("its folder {} does not exist", parent.string());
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
