find_package(GTest REQUIRED)
include(GoogleTest)

# armctl_add_test(NAME SOURCES... [ONE_ENTRY SUITE...]): one gtest executable, each test case its
# own ctest entry, except the suites after ONE_ENTRY: each of those is one entry (named as the
# suite), so that the expensive run its SetUpTestSuite makes (reproduce --quick: minutes under
# the sanitizers) is made once, not once per test case.
function(armctl_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "ONE_ENTRY")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  armctl_unity(${name})
  target_link_libraries(${name} PRIVATE armctl armctl_test_support GTest::gtest_main fmt::fmt)
  # The tests find the CLI and the source tree at run time (support/test_support.hpp: beside the
  # test program, and in the build's CMakeCache.txt), not as compiled-in paths: an object file
  # that names no folder of the clone is served from the compiler cache to every clone.
  set(discovered "*")
  if(arg_ONE_ENTRY)
    list(TRANSFORM arg_ONE_ENTRY APPEND ".*" OUTPUT_VARIABLE patterns)
    list(JOIN patterns ":" joined)
    set(discovered "-${joined}")
    foreach(suite IN LISTS arg_ONE_ENTRY)
      add_test(NAME ${suite} COMMAND ${name} --gtest_filter=${suite}.*)
      set_tests_properties(${suite} PROPERTIES TIMEOUT 900)
    endforeach()
  endif()
  gtest_discover_tests(${name} NO_PRETTY_VALUES DISCOVERY_TIMEOUT 60 TEST_FILTER "${discovered}"
                       PROPERTIES TIMEOUT 300)
endfunction()

add_library(armctl_test_support STATIC support/test_support.cpp)
target_include_directories(armctl_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armctl_test_support PUBLIC armctl GTest::gtest fmt::fmt)

armctl_add_test(model_test
  model/arm_parameters_test.cpp
  model/arm_dynamics_test.cpp
  model/base_parameters_test.cpp
  model/serial_chain_test.cpp
  model/chain_dynamics_test.cpp
  model/urdf_test.cpp)
armctl_add_test(ident_test
  ident/excitation_test.cpp ident/identification_test.cpp ident/chain_base_parameters_test.cpp
  ident/chain_identification_test.cpp)
armctl_add_test(linear_test
  linear/linearization_test.cpp
  linear/analysis_test.cpp
  linear/equilibria_test.cpp
  linear/discretization_test.cpp
  linear/sampled_loop_test.cpp
  linear/chain_linearization_test.cpp)
armctl_add_test(scenario_test
  scenario/scenario_test.cpp
  scenario/scenario_hostile_test.cpp
  scenario/scenario_reference_test.cpp
  scenario/robot_scenario_test.cpp)
armctl_add_test(io_test
  io/output_folder_test.cpp)
armctl_add_test(study_test
  study/closed_loop_test.cpp
  study/sampling_test.cpp
  study/discrete_design_test.cpp
  study/identification_test.cpp
  study/pd_gravity_strategy_test.cpp
  study/robustness_test.cpp
  study/robot_study_test.cpp
  study/robot_robustness_test.cpp
  study/robot_sampling_test.cpp
  study/tracking_strategy_test.cpp
  study/mpc_strategy_test.cpp
  study/mpc_tracking_test.cpp)
armctl_add_test(roa_test
  roa/certified_region_test.cpp
  roa/robust_region_test.cpp)
armctl_add_test(platform_test
  platform/shared_library_test.cpp)
add_dependencies(platform_test armctl_cli)
target_link_options(platform_test PRIVATE "LINKER:--export-dynamic-symbol=armctl_test_exported_hook")
armctl_add_test(cluster_test
  cluster/cluster_test.cpp)
# The CLI under mpirun (two ranks on this machine), where the build has MPI.
if(ARMCTL_MPI)
  armctl_add_test(cli_mpi_test
    cli/cli_mpi_test.cpp)
  target_compile_definitions(cli_mpi_test PRIVATE ARMCTL_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(cli_mpi_test armctl_cli)
endif()
# Exported C compiled by the C compilers a controller board's build would use, and for an ARM
# Cortex-M where the cross compiler and qemu-user are installed (the test says when skipped).
armctl_add_test(codegen_test
  codegen/c_export_test.cpp
  codegen/export_plan_test.cpp
  codegen/robot_export_test.cpp
  codegen/tracking_export_test.cpp
  codegen/compiled_unit.cpp)
find_program(ARMCTL_TEST_GCC gcc REQUIRED)
find_program(ARMCTL_TEST_CLANG clang REQUIRED)
find_program(ARMCTL_ARM_GCC arm-none-eabi-gcc)
find_program(ARMCTL_QEMU_ARM qemu-arm)
target_compile_definitions(codegen_test PRIVATE
  ARMCTL_TEST_GCC="${ARMCTL_TEST_GCC}" ARMCTL_TEST_CLANG="${ARMCTL_TEST_CLANG}"
  ARMCTL_ARM_GCC="$<$<BOOL:${ARMCTL_ARM_GCC}>:${ARMCTL_ARM_GCC}>"
  ARMCTL_QEMU_ARM="$<$<BOOL:${ARMCTL_QEMU_ARM}>:${ARMCTL_QEMU_ARM}>")
armctl_add_test(cli_test
  cli/cli_design_test.cpp
  cli/cli_export_test.cpp
  cli/cli_hardening_test.cpp
  cli/cli_identify_test.cpp
  cli/cli_model_test.cpp
  cli/cli_simulate_test.cpp
  cli/cli_sweep_test.cpp
  cli/cli_output_safety_test.cpp
  cli/cli_sampling_test.cpp
  cli/cli_roa_test.cpp
  cli/cli_robustness_test.cpp
  cli/cli_robot_scenario_test.cpp)
add_dependencies(cli_test armctl_cli)
target_compile_definitions(cli_test PRIVATE ARMCTL_TEST_GCC="${ARMCTL_TEST_GCC}")

# report.html in a real browser: Debian's Chromium driven by playwright-core (npm ci in
# tests/browser by scripts/install-deps). Not under the sanitizers: it tests the page.
if(NOT ARMCTL_SANITIZE)
  add_test(NAME browser.report_page
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/run_report_page_test.sh
                   $<TARGET_FILE:armctl_cli> ${CMAKE_CURRENT_BINARY_DIR}/browser ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/reports/thesis)
  set_tests_properties(browser.report_page PROPERTIES TIMEOUT 600)
endif()

# The installed package works for another project (not under sanitizers: the consumer is a
# plain build).
if(NOT ARMCTL_SANITIZE)
  add_test(NAME install.find_package_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
  set_tests_properties(install.find_package_consumer PROPERTIES TIMEOUT 300)
endif()

# Peers: scipy (Debian python3-scipy, installed by scripts/install-deps) run against the system
# interpreter explicitly (PATH may put a python3 without numpy first).
set(ARMCTL_SYSTEM_PYTHON /usr/bin/python3)
execute_process(COMMAND ${ARMCTL_SYSTEM_PYTHON} -c "import numpy, scipy"
                RESULT_VARIABLE armctl_no_scipy OUTPUT_QUIET ERROR_QUIET)
if(armctl_no_scipy)
  message(WARNING "${ARMCTL_SYSTEM_PYTHON} cannot import numpy and scipy: the peer.*_scipy "
                  "tests are not built (scripts/install-deps installs python3-numpy and "
                  "python3-scipy)")
else()
  add_test(NAME peer.roa_scipy
           COMMAND ${CMAKE_COMMAND} -DARMCTL=$<TARGET_FILE:armctl_cli>
                   -DPYTHON=${ARMCTL_SYSTEM_PYTHON} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/peer_roa_scipy
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/peer/roa_scipy_peer.cmake)
  set_tests_properties(peer.roa_scipy PROPERTIES TIMEOUT 300)
  add_test(NAME peer.robustness_scipy
           COMMAND ${CMAKE_COMMAND} -DARMCTL=$<TARGET_FILE:armctl_cli>
                   -DPYTHON=${ARMCTL_SYSTEM_PYTHON} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/peer_robustness_scipy
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/peer/robustness_scipy_peer.cmake)
  set_tests_properties(peer.robustness_scipy PROPERTIES TIMEOUT 300)
endif()

# The libFuzzer harness (fuzz/): a project of its own, built with clang by this build (so that
# the test suite only runs it) and run for 60 s on the scenario corpus. Not under the sanitizer
# build (the harness carries its own sanitizers).
if(NOT ARMCTL_SANITIZE)
  find_program(ARMCTL_CLANGXX NAMES clang++ clang++-14)
  if(ARMCTL_CLANGXX)
    set(fuzz_build ${PROJECT_BINARY_DIR}/fuzz/build)
    add_custom_target(armctl_fuzz_harness ALL
      COMMAND ${CMAKE_COMMAND} --log-level=WARNING -S ${PROJECT_SOURCE_DIR}/fuzz -B ${fuzz_build}
              -G Ninja -DCMAKE_CXX_COMPILER=${ARMCTL_CLANGXX} -DCMAKE_C_COMPILER=${ARMCTL_TEST_CLANG}
              -DCMAKE_BUILD_TYPE=RelWithDebInfo
              -DARMCTL_CCACHE=${ARMCTL_CCACHE} -DARMCTL_UNITY_BUILD=${ARMCTL_UNITY_BUILD}
      COMMAND ${CMAKE_COMMAND} --build ${fuzz_build} --parallel 2
      COMMENT "fuzz/: the libFuzzer harness, built with clang"
      VERBATIM)
    add_test(NAME fuzz.scenario
             COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${PROJECT_BINARY_DIR}/fuzz -DHARNESS=${fuzz_build}/scenario_fuzzer
                     -DDICT=fuzz/scenario.dict
                     "-DSEEDS=scenarios/*.toml;tests/data/regressions/scenarios/*;tests/data/regressions/roundtrip/*;tests/data/regressions/newer-commands/*.toml;tests/data/regressions/mpc/*.toml"
                     -DSECONDS=60 -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
    # COST: the two 60 s runs start first, beside the rest of the suite, not after it.
    set_tests_properties(fuzz.scenario PROPERTIES TIMEOUT 900 COST 1000)
    # identify's motion files (the regressions' CSVs as seeds; libFuzzer reads their first 64 KiB).
    add_test(NAME fuzz.motion_csv
             COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${PROJECT_BINARY_DIR}/fuzz-motion
                     -DHARNESS=${fuzz_build}/motion_csv_fuzzer -DDICT=fuzz/motion_csv.dict
                     "-DSEEDS=tests/data/regressions/newer-commands/*.csv"
                     -DSECONDS=60 -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
    set_tests_properties(fuzz.motion_csv PROPERTIES TIMEOUT 900 COST 1000)
    # The arms' URDF files (the shipped arms and the refusals' cases as seeds).
    add_test(NAME fuzz.urdf
             COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -DWORK_DIR=${PROJECT_BINARY_DIR}/fuzz-urdf
                     -DHARNESS=${fuzz_build}/urdf_fuzzer -DDICT=fuzz/urdf.dict
                     "-DSEEDS=scenarios/arms/*.urdf;tests/data/urdf/*.urdf"
                     -DLSAN_SUPPRESSIONS=fuzz/urdf.lsan
                     -DSECONDS=60 -P ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.cmake)
    set_tests_properties(fuzz.urdf PROPERTIES TIMEOUT 900 COST 1000)
  else()
    message(WARNING "clang++ not found: the fuzz.scenario test is not built (scripts/install-deps "
                    "installs clang and libclang-rt-dev)")
  endif()
endif()

armctl_add_test(control_test
  control/lqr_test.cpp
  control/pd_gravity_test.cpp
  control/riccati_benchmarks_test.cpp
  control/pole_placement_test.cpp
  control/placement_benchmarks_test.cpp
  control/observer_design_test.cpp
  control/reference_test.cpp
  control/tracking_law_test.cpp
  control/mpc_test.cpp
  control/mpc_terminal_set_test.cpp)

armctl_add_test(sim_test
  sim/simulator_test.cpp
  sim/metrics_test.cpp
  sim/sampling_test.cpp
  sim/chain_simulator_test.cpp)

armctl_add_test(lmi_test
  lmi/lmi_test.cpp)

armctl_add_test(fuzzy_test
  fuzzy/fuzzy_test.cpp
  fuzzy/sampled_pdc_test.cpp
  fuzzy/uncertain_model_test.cpp)

armctl_add_test(mujoco_test
  mujoco/mujoco_plant_test.cpp
  mujoco/mujoco_chain_test.cpp)
add_dependencies(mujoco_test armctl_cli)

armctl_add_test(report_test
  report/brief_report_test.cpp
  report/reproduce_test.cpp
  report/robot_report_test.cpp
  report/robot_verdict_test.cpp
  report/behaviour_reference_test.cpp
  report/document_test.cpp
  report/verdict_test.cpp
  ONE_ENTRY ReproduceTest ReproduceRobustnessTest)
add_dependencies(report_test armctl_cli)

# One `reproduce --quick` of the thesis for every test that reads its report (ReproduceTest,
# browser.report_page), instead of one each.
set(ARMCTL_THESIS_REPORT ${CMAKE_CURRENT_BINARY_DIR}/reports/thesis)
add_test(NAME reproduce.thesis_report
         COMMAND ${CMAKE_COMMAND} -DARMCTL=$<TARGET_FILE:armctl_cli>
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/reports -DNAME=thesis
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/report/write_report.cmake)
set_tests_properties(reproduce.thesis_report PROPERTIES FIXTURES_SETUP thesis_report TIMEOUT 900)
set_tests_properties(ReproduceTest PROPERTIES FIXTURES_REQUIRED thesis_report
                     ENVIRONMENT "ARMCTL_THESIS_REPORT=${ARMCTL_THESIS_REPORT}")
if(TEST browser.report_page)
  set_tests_properties(browser.report_page PROPERTIES FIXTURES_REQUIRED thesis_report)
endif()
