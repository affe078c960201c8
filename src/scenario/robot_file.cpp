#include "scenario/robot_file.hpp"

#include "armctl/model/urdf.hpp"
#include "armctl/mujoco/mujoco_chain.hpp"

namespace armctl::scenario::internal {

model::SerialChain ReadRobotFile(std::string_view format, const std::filesystem::path& path) {
  return format == "urdf" ? model::LoadUrdf(path) : mujoco::LoadMjcf(path);
}

}  // namespace armctl::scenario::internal
