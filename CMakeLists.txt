cmake_minimum_required(VERSION 3.25)
project(armctl VERSION 0.1.0 DESCRIPTION "Modelling, control design and simulation of a 2-DOF arm"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# C99 for the sources the exported units compile too (control/box_qp.c).
set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARMCTL_BUILD_TESTS "Build the unit and CLI tests" ON)
option(ARMCTL_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(ARMCTL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ARMCTL_WERROR "Treat compiler warnings as errors (the CI's release build)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

add_compile_options(-Wall -Wextra -Wpedantic)
if(ARMCTL_WERROR)
  add_compile_options(-Werror)
endif()
if(ARMCTL_SANITIZE)
  # RelWithDebInfo of the sanitizer build (make asan-test): -O1 with line tables, which is all a
  # sanitizer report's stack trace needs (docs/development.md: what -O2 -g cost, and -O1 saved).
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # The sanitizer build also checks the assertions (internal invariants) that Release drops.
  add_compile_options(-UNDEBUG)
endif()

include(cmake/CompilerCache.cmake)
include(cmake/Dependencies.cmake)
include(cmake/Unity.cmake)

# MPI for the studies beyond one machine (robustness, roa, sweep under mpirun or srun): on by
# default when Open MPI's development package is installed, except in the sanitizer build (an
# instrumented process cannot load the uninstrumented libmpi's components cleanly; the studies'
# split is tested there in one process). Only the CLI uses it, opening libmpi at run time.
find_package(MPI COMPONENTS C QUIET)
if(MPI_C_FOUND AND NOT ARMCTL_SANITIZE)
  set(ARMCTL_MPI_DEFAULT ON)
else()
  set(ARMCTL_MPI_DEFAULT OFF)
endif()
option(ARMCTL_MPI "Run robustness, roa and sweep over MPI ranks (Open MPI)" ${ARMCTL_MPI_DEFAULT})
if(ARMCTL_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "ARMCTL_MPI=ON needs Open MPI (Debian: libopenmpi-dev openmpi-bin)")
endif()

add_subdirectory(src)
add_subdirectory(apps)

if(ARMCTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module (python/: build/python/armctl), after the tests so that its tests register.
add_subdirectory(python)
if(ARMCTL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(cmake/Install.cmake)
