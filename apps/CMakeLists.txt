add_executable(armctl_cli
  armctl/main.cpp
  armctl/command_design.cpp
  armctl/command_model.cpp
  armctl/command_simulate.cpp
  armctl/command_sweep.cpp
  armctl/command_validate.cpp
)
set_target_properties(armctl_cli PROPERTIES OUTPUT_NAME armctl)
target_link_libraries(armctl_cli PRIVATE armctl fmt::fmt CLI11::CLI11)
