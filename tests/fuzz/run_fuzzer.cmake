# ctest entry fuzz.scenario: builds the libFuzzer harness with clang (fuzz/CMakeLists.txt) and
# runs it for SECONDS on a corpus seeded from scenarios/ and the regression inputs. A crash, a
# sanitizer report, a timeout or a round-trip failure fails the test (libFuzzer exits non-zero
# and leaves the input as crash-* in WORK_DIR). New corpus entries stay in WORK_DIR/corpus.
# Inputs: SOURCE_DIR, WORK_DIR, SECONDS, CLANGXX.
set(build ${WORK_DIR}/build)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/fuzz -B ${build} -G Ninja
                        -DCMAKE_CXX_COMPILER=${CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz: configuring the harness failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${build} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz: building the harness failed")
endif()
set(corpus ${WORK_DIR}/corpus)
file(MAKE_DIRECTORY ${corpus})
file(GLOB seeds ${SOURCE_DIR}/scenarios/*.toml ${SOURCE_DIR}/tests/data/regressions/scenarios/*
     ${SOURCE_DIR}/tests/data/regressions/roundtrip/*)
file(COPY ${seeds} DESTINATION ${corpus})
execute_process(COMMAND ${build}/scenario_fuzzer -max_total_time=${SECONDS} -timeout=10
                        -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1
                        -dict=${SOURCE_DIR}/fuzz/scenario.dict -artifact_prefix=${WORK_DIR}/
                        ${corpus}
                WORKING_DIRECTORY ${WORK_DIR}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz: the harness found a failure (exit ${rc}); the input is in ${WORK_DIR}")
endif()
