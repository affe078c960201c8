# The compiler cache: every C and C++ compilation goes through ccache (Debian's ccache, installed
# by scripts/install-deps) when it is installed, so that a second build of the same sources, in
# this folder or in another clone, takes its objects from the cache instead of the compiler.
#
# A clone in another folder hits the cache because the paths ccache hashes are relative to the
# clone (CCACHE_BASEDIR: the source tree, which holds the build folders) and the working folder
# is not hashed (CCACHE_NOHASHDIR: it is only in the debug information, as DW_AT_comp_dir).
# Nothing else here names a folder of the clone in a compile command: the unity files include
# their sources by relative paths (cmake/Unity.cmake) and the tests find their paths at run time.
# Each build folder logs its own hits and misses (ccache-stats.log; .ci/run prints them with
# `ccache --show-log-stats`). The cache itself is ccache's (~/.cache/ccache, 5 GB by default).

# ARMCTL_SOURCE_TOP: the armctl tree (the fuzz harness, a project of its own in fuzz/, sets it).
if(NOT DEFINED ARMCTL_SOURCE_TOP)
  set(ARMCTL_SOURCE_TOP ${PROJECT_SOURCE_DIR})
endif()
option(ARMCTL_CCACHE "Compile through ccache when it is installed" ON)
find_program(ARMCTL_CCACHE_PROGRAM ccache)
set(ARMCTL_COMPILER_LAUNCHER)
if(ARMCTL_CCACHE AND ARMCTL_CCACHE_PROGRAM)
  set(ARMCTL_COMPILER_LAUNCHER
      env "CCACHE_BASEDIR=${ARMCTL_SOURCE_TOP}" CCACHE_NOHASHDIR=1
      "CCACHE_STATSLOG=${PROJECT_BINARY_DIR}/ccache-stats.log" ${ARMCTL_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${ARMCTL_COMPILER_LAUNCHER})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${ARMCTL_COMPILER_LAUNCHER})
  message(STATUS "armctl: compiling through ${ARMCTL_CCACHE_PROGRAM}")
elseif(ARMCTL_CCACHE)
  message(STATUS "armctl: ccache not found, compiling without a cache "
                 "(scripts/install-deps installs it)")
endif()
