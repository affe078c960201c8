find_package(benchmark REQUIRED)
add_executable(armctl_bench
  codegen_bench.cpp
  control_bench.cpp
  fuzzy_bench.cpp
  lmi_bench.cpp
  model_bench.cpp
  mpc_bench.cpp
  sim_bench.cpp
)
target_link_libraries(armctl_bench PRIVATE armctl benchmark::benchmark_main)
armctl_unity(armctl_bench)

# The units BM_ExportedStep* time, exported by the CLI at build time and compiled as C (the way a
# controller board's build would take them). Exported beside and copied only when they differ,
# so that relinking the CLI does not recompile the benchmark (ninja restats custom commands).
set(ARMCTL_EXPORTED ${CMAKE_CURRENT_BINARY_DIR}/exported)
add_custom_command(
  OUTPUT ${ARMCTL_EXPORTED}/pdc16/pdc16_tso16.c ${ARMCTL_EXPORTED}/pdc16/pdc16_tso16.h
  COMMAND armctl_cli --scenario ${PROJECT_SOURCE_DIR}/tests/data/scenarios/export.toml export
          --only pdc16+tso16 --out ${ARMCTL_EXPORTED}/staging/pdc16
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${ARMCTL_EXPORTED}/staging/pdc16/pdc16_tso16.c
          ${ARMCTL_EXPORTED}/staging/pdc16/pdc16_tso16.h ${ARMCTL_EXPORTED}/pdc16/
  DEPENDS armctl_cli ${PROJECT_SOURCE_DIR}/tests/data/scenarios/export.toml
  COMMENT "armctl export: the 16-rule PDC and fuzzy observer of the benchmark")
add_custom_command(
  OUTPUT ${ARMCTL_EXPORTED}/thesis/ts_tso.c ${ARMCTL_EXPORTED}/thesis/ts_tso.h
  COMMAND armctl_cli export --only ts+tso --out ${ARMCTL_EXPORTED}/staging/thesis
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${ARMCTL_EXPORTED}/staging/thesis/ts_tso.c
          ${ARMCTL_EXPORTED}/staging/thesis/ts_tso.h ${ARMCTL_EXPORTED}/thesis/
  DEPENDS armctl_cli
  COMMENT "armctl export: the thesis's 32-rule PDC and fuzzy observer")
# The model-based tracking laws, with the arm's dynamics generated into each unit: on the thesis
# arm (scenarios/manipulators.toml) and on the 7-axis Panda (tests/data/scenarios).
set(ARMCTL_TRACKING_UNITS ct smc passivity adaptive)
set(ARMCTL_TRACKING_SOURCES)
foreach(arm thesis_arm panda)
  if(arm STREQUAL "panda")
    set(scenario ${PROJECT_SOURCE_DIR}/tests/data/scenarios/panda_tracking.toml)
    set(prefix panda_)
  else()
    set(scenario ${PROJECT_SOURCE_DIR}/scenarios/manipulators.toml)
    set(prefix "")
  endif()
  set(outputs)
  set(only)
  set(staged)
  foreach(unit ${ARMCTL_TRACKING_UNITS})
    list(APPEND outputs ${ARMCTL_EXPORTED}/${arm}/${prefix}${unit}.c
                        ${ARMCTL_EXPORTED}/${arm}/${prefix}${unit}.h)
    list(APPEND staged ${ARMCTL_EXPORTED}/staging/${arm}/${prefix}${unit}.c
                       ${ARMCTL_EXPORTED}/staging/${arm}/${prefix}${unit}.h)
    list(APPEND only --only ${prefix}${unit})
    list(APPEND ARMCTL_TRACKING_SOURCES ${ARMCTL_EXPORTED}/${arm}/${prefix}${unit}.c)
  endforeach()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND armctl_cli --scenario ${scenario} export ${only} --out ${ARMCTL_EXPORTED}/staging/${arm}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${staged} ${ARMCTL_EXPORTED}/${arm}/
    DEPENDS armctl_cli ${scenario}
    COMMENT "armctl export: the tracking laws on ${arm}")
endforeach()
# The linear MPC of scenarios/mpc.toml, as the board would build it (BM_MpcStep*).
add_custom_command(
  OUTPUT ${ARMCTL_EXPORTED}/mpc/mpc_100hz.c ${ARMCTL_EXPORTED}/mpc/mpc_100hz.h
  COMMAND armctl_cli --scenario ${PROJECT_SOURCE_DIR}/scenarios/mpc.toml export --only mpc_100hz
          --out ${ARMCTL_EXPORTED}/staging/mpc
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${ARMCTL_EXPORTED}/staging/mpc/mpc_100hz.c
          ${ARMCTL_EXPORTED}/staging/mpc/mpc_100hz.h ${ARMCTL_EXPORTED}/mpc/
  DEPENDS armctl_cli ${PROJECT_SOURCE_DIR}/scenarios/mpc.toml
  COMMENT "armctl export: the linear MPC of the benchmark")
target_sources(armctl_bench PRIVATE ${ARMCTL_EXPORTED}/mpc/mpc_100hz.c)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/mpc.toml)
file(READ ${PROJECT_SOURCE_DIR}/scenarios/mpc.toml ARMCTL_MPC_TOML)
configure_file(mpc_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/mpc_scenario.hpp @ONLY)
target_include_directories(armctl_bench PRIVATE ${ARMCTL_EXPORTED}/mpc)
# dlib's linear MPC, the peer (header-only; scripts/install-deps installs libdlib-dev).
find_path(ARMCTL_DLIB_INCLUDE dlib/control.h)
if(ARMCTL_DLIB_INCLUDE)
  target_compile_definitions(armctl_bench PRIVATE ARMCTL_HAVE_DLIB=1)
  set_source_files_properties(mpc_bench.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
else()
  message(WARNING "dlib/control.h not found: the MPC benchmark runs without its dlib peer")
endif()
target_sources(armctl_bench PRIVATE ${ARMCTL_EXPORTED}/pdc16/pdc16_tso16.c
                                    ${ARMCTL_EXPORTED}/thesis/ts_tso.c ${ARMCTL_TRACKING_SOURCES})
target_include_directories(armctl_bench PRIVATE ${ARMCTL_EXPORTED}/pdc16 ${ARMCTL_EXPORTED}/thesis
                                                ${ARMCTL_EXPORTED}/thesis_arm ${ARMCTL_EXPORTED}/panda)
# The scenario of the library-side peers, compiled in as text (export_scenario.hpp.in).
set(ARMCTL_EXPORT_SCENARIO ${PROJECT_SOURCE_DIR}/tests/data/scenarios/export.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARMCTL_EXPORT_SCENARIO})
file(READ ${ARMCTL_EXPORT_SCENARIO} ARMCTL_EXPORT_TOML)
configure_file(export_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/export_scenario.hpp
               @ONLY)
target_include_directories(armctl_bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The 7-axis arm of the chain benchmarks (scenarios/arms/panda.urdf), compiled in as text.
set(ARMCTL_PANDA_URDF_FILE ${PROJECT_SOURCE_DIR}/scenarios/arms/panda.urdf)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARMCTL_PANDA_URDF_FILE})
file(READ ${ARMCTL_PANDA_URDF_FILE} ARMCTL_PANDA_URDF)
configure_file(panda_urdf.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/panda_urdf.hpp @ONLY)
