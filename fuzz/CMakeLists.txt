# The libFuzzer harnesses (clang only): scenario loading and linear design (scenario_fuzzer),
# the motion files of armctl identify with their identification (motion_csv_fuzzer), and an
# arm's URDF with the chain's algorithms (urdf_fuzzer). It compiles just
# the modules it exercises, instrumented with -fsanitize=fuzzer,address,undefined. Built by the
# main build (target armctl_fuzz_harness, tests/CMakeLists.txt) through the same compiler cache
# and unity files, run by the ctest entry fuzz.scenario (tests/fuzz/run_fuzzer.cmake); see
# docs/development.md to run it longer.
cmake_minimum_required(VERSION 3.25)
project(armctl_fuzz LANGUAGES C CXX)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzzer needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
cmake_path(GET CMAKE_CURRENT_SOURCE_DIR PARENT_PATH top)
set(ARMCTL_SOURCE_TOP ${top})
include(${top}/cmake/CompilerCache.cmake)
include(${top}/cmake/Unity.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(urdfdom REQUIRED)
include(${top}/cmake/armctlDependencies.cmake)  # LAPACKE, opened at run time

file(READ ${top}/scenarios/thesis.toml ARMCTL_THESIS_TOML)
configure_file(${top}/src/scenario/embedded_scenarios.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp @ONLY)

# Line tables are all a finding's stack trace needs; full debug information costs build time.
set(flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          -fno-omit-frame-pointer -gline-tables-only -O1)

# What every harness shares: unity files, armctl's headers, the instrumentation.
function(armctl_fuzz_harness target)
  armctl_unity(${target})
  target_include_directories(${target} PRIVATE ${top}/include ${top}/src)
  target_compile_options(${target} PRIVATE ${flags})
  target_link_options(${target} PRIVATE ${flags})
endfunction()
include(${top}/src/strategies/kinds.cmake)
armctl_strategy_files(scenario ${top}/src kind_scenario_files)
add_executable(scenario_fuzzer
  scenario_fuzzer.cpp
  ${kind_scenario_files}
  ${top}/src/linalg/decompositions.cpp
  ${top}/src/io/csv.cpp
  ${top}/src/model/arm_parameters.cpp
  ${top}/src/model/arm_dynamics.cpp
  ${top}/src/model/base_parameters.cpp
  ${top}/src/model/serial_chain.cpp
  ${top}/src/model/chain_dynamics.cpp
  ${top}/src/model/urdf.cpp
  robot_file_urdf_only.cpp
  ${top}/src/ident/excitation.cpp
  ${top}/src/ident/identification.cpp
  ${top}/src/ident/motion_data.cpp
  ${top}/src/ident/chain_base_parameters.cpp
  ${top}/src/linear/analysis.cpp
  ${top}/src/linear/discretization.cpp
  ${top}/src/linear/linearization.cpp
  ${top}/src/platform/blas_lock.cpp
  ${top}/src/platform/shared_library.cpp
  ${top}/src/control/lqr.cpp
  ${top}/src/control/ordered_qz.cpp
  ${top}/src/control/pole_placement.cpp
  ${top}/src/control/pd_gravity.cpp
  ${top}/src/control/observer_design.cpp
  ${top}/src/control/tracking_law.cpp
  ${top}/src/control/chain_pd_gravity.cpp
  ${top}/src/control/computed_torque.cpp
  ${top}/src/control/sliding_mode.cpp
  ${top}/src/control/slotine_li.cpp
  ${top}/src/control/reference.cpp
  ${top}/src/control/mpc.cpp
  ${top}/src/control/nmpc.cpp
  ${top}/src/control/box_qp.c
  ${top}/src/fuzzy/names.cpp
  ${top}/src/fuzzy/ts_model.cpp
  ${top}/src/fuzzy/uncertain_model.cpp
  ${top}/src/scenario/scenario.cpp
  ${top}/src/scenario/scenario_error.cpp
  ${top}/src/scenario/scenario_toml.cpp
  ${top}/src/scenario/reference_file.cpp
  ${top}/src/scenario/table_reader.cpp
  ${top}/src/sim/plant.cpp
  ${top}/src/sim/sampling.cpp
  ${top}/src/sim/simulator.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp)
# Four sources per unity file: an edit to one recompiles a quarter of the harness's sources at
# most (the edit-build loop, docs/development.md).
set_target_properties(scenario_fuzzer PROPERTIES ARMCTL_UNITY_BATCH 4)
armctl_fuzz_harness(scenario_fuzzer)
target_link_libraries(scenario_fuzzer PRIVATE Eigen3::Eigen fmt::fmt tomlplusplus::tomlplusplus
                      Boost::headers armctl::dep_lapacke urdfdom::urdfdom_model ${CMAKE_DL_LIBS})

# The motion files armctl identify reads, and their identification; the same text as a
# simulation's sampled reference (reference = { type = "csv" }) and its spline.
add_executable(motion_csv_fuzzer
  motion_csv_fuzzer.cpp
  ${top}/src/linalg/decompositions.cpp
  ${top}/src/io/csv.cpp
  ${top}/src/model/arm_parameters.cpp
  ${top}/src/model/arm_dynamics.cpp
  ${top}/src/model/base_parameters.cpp
  ${top}/src/ident/identification.cpp
  ${top}/src/ident/motion_data.cpp
  ${top}/src/model/serial_chain.cpp
  ${top}/src/model/chain_dynamics.cpp
  ${top}/src/control/tracking_law.cpp
  ${top}/src/control/reference.cpp
  ${top}/src/scenario/reference_file.cpp)
armctl_fuzz_harness(motion_csv_fuzzer)
target_include_directories(motion_csv_fuzzer PRIVATE ${top}/src)
target_link_libraries(motion_csv_fuzzer PRIVATE Eigen3::Eigen fmt::fmt)

# An arm's URDF (urdfdom, not instrumented: the harness covers armctl's reading of its tree) and
# the chain's algorithms on what loads.
add_executable(urdf_fuzzer
  urdf_fuzzer.cpp
  ${top}/src/linalg/decompositions.cpp
  ${top}/src/model/serial_chain.cpp
  ${top}/src/model/chain_dynamics.cpp
  ${top}/src/model/urdf.cpp)
armctl_fuzz_harness(urdf_fuzzer)
target_link_libraries(urdf_fuzzer PRIVATE Eigen3::Eigen fmt::fmt urdfdom::urdfdom_model)
