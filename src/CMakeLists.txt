# The thesis scenario is compiled into the library so every command works without a file.
set(ARMCTL_THESIS_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/thesis.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARMCTL_THESIS_SCENARIO})
file(READ ${ARMCTL_THESIS_SCENARIO} ARMCTL_THESIS_TOML)
configure_file(scenario/embedded_scenarios.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp @ONLY)

add_library(armctl
  model/arm_parameters.cpp
  model/arm_dynamics.cpp
  control/lqr.cpp
  control/observer_design.cpp
  control/ordered_qz.cpp
  control/pole_placement.cpp
  lmi/csdp_backend.cpp
  lmi/dsdp_backend.cpp
  lmi/expression.cpp
  lmi/problem.cpp
  linear/analysis.cpp
  linear/discretization.cpp
  linear/equilibria.cpp
  linear/linearization.cpp
  report/document.cpp
  report/figures.cpp
  report/json_export.cpp
  report/reproduce.cpp
  report/thesis_comparison.cpp
  scenario/scenario.cpp
  scenario/scenario_error.cpp
  scenario/scenario_toml.cpp
  scenario/table_reader.cpp
  fuzzy/fuzzy_loop.cpp
  fuzzy/pdc_design.cpp
  fuzzy/ts_model.cpp
  mujoco/mujoco_plant.cpp
  sim/controller.cpp
  sim/metrics.cpp
  sim/observer.cpp
  sim/plant.cpp
  sim/simulator.cpp
  study/design.cpp
  study/simulate.cpp
  study/sweep.cpp
  study/closed_loop.cpp
  study/validate.cpp
  io/json.cpp
  io/atomic_file.cpp
  io/output_folder.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp
)
add_library(armctl::armctl ALIAS armctl)
target_include_directories(armctl PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(armctl
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus armctl_lapacke armctl_sdp armctl_mujoco Threads::Threads)
set_target_properties(armctl PROPERTIES POSITION_INDEPENDENT_CODE ON)
