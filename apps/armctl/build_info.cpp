// The one source that reads armctl_build_info.hpp, which the build rewrites at every new commit:
// kept out of the unity files (apps/CMakeLists.txt), so that a commit recompiles only this file.

#include "armctl_build_info.hpp"
#include "cli_common.hpp"

namespace armctl::cli {

const BuildInfo& TheBuildInfo() {
  static const BuildInfo info{ARMCTL_VERSION, ARMCTL_GIT_COMMIT, ARMCTL_CSDP_VERSION,
                              ARMCTL_DSDP_VERSION};
  return info;
}

std::string ArmctlVersionText() {
  const BuildInfo& b = TheBuildInfo();
  return fmt::format("armctl {}{}", b.version,
                     b.git_commit.empty() ? "" : fmt::format(" (git {})", b.git_commit));
}

}  // namespace armctl::cli
