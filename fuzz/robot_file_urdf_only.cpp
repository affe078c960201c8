// The fuzz harness's reader of a [robot]'s file (src/scenario/robot_file.hpp): URDF as the
// library reads it; MJCF, which needs MuJoCo, refused as a bad file would be.

#include <stdexcept>

#include "armctl/model/urdf.hpp"
#include "scenario/robot_file.hpp"

namespace armctl::scenario::internal {

model::SerialChain ReadRobotFile(std::string_view format, const std::filesystem::path& path) {
  if (format != "urdf") throw std::invalid_argument("the fuzz harness reads URDF files only");
  return model::LoadUrdf(path);
}

}  // namespace armctl::scenario::internal
