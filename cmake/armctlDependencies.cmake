# The libraries armctl needs that Debian ships without a CMake package: found by name (never by
# a path written into armctl's package) and wrapped as imported targets. Included by the build
# and, installed beside armctlConfig.cmake, by every project that uses an installed armctl.
#
# kainjow's mustache (libkainjow-mustache-dev, the templates of the exported C) is header-only.
#
# LAPACKE, CSDP, DSDP and MuJoCo are not linked: armctl opens them on first use by their soname
# (include/armctl/platform/shared_library.hpp), so that a command that needs none of them does
# not pay for loading them (BENCHMARKS.md: start-up). Each target gives its headers and, as
# ARMCTL_<NAME>_SONAME, the soname to open.

# The soname of `library` (its SONAME entry; the file's own name when objdump cannot say).
function(armctl_soname library out)
  get_filename_component(real "${library}" REALPATH)
  get_filename_component(name "${real}" NAME)
  if(CMAKE_OBJDUMP)
    execute_process(COMMAND "${CMAKE_OBJDUMP}" -p "${real}" OUTPUT_VARIABLE dump
                    ERROR_QUIET RESULT_VARIABLE rc)
    if(rc EQUAL 0 AND dump MATCHES "SONAME +([^\n ]+)")
      set(name "${CMAKE_MATCH_1}")
    endif()
  endif()
  set(${out} "${name}" PARENT_SCOPE)
endfunction()

# armctl_opened_library(TARGET NAME HEADER LIBRARY): the imported target armctl::<TARGET> with
# the folder of HEADER and the definition ARMCTL_<NAME>_SONAME of LIBRARY.
function(armctl_opened_library target name header library)
  find_path(ARMCTL_${name}_INCLUDE_DIR ${header} REQUIRED)
  find_library(ARMCTL_${name}_LIBRARY ${library} REQUIRED)
  armctl_soname("${ARMCTL_${name}_LIBRARY}" soname)
  if(NOT TARGET armctl::${target})
    add_library(armctl::${target} INTERFACE IMPORTED)
  endif()
  set_property(TARGET armctl::${target} APPEND PROPERTY
    INTERFACE_INCLUDE_DIRECTORIES "${ARMCTL_${name}_INCLUDE_DIR}")
  set_property(TARGET armctl::${target} APPEND PROPERTY
    INTERFACE_COMPILE_DEFINITIONS "ARMCTL_${name}_SONAME=\"${soname}\"")
endfunction()

if(NOT TARGET armctl::dep_lapacke)
  # LAPACKE (ordered real Schur forms), over Debian's LAPACK and BLAS (OpenBLAS, serial).
  armctl_opened_library(dep_lapacke LAPACKE lapacke.h lapacke)
  # The SDP backends: CSDP (libsdp-dev) and DSDP (libdsdp-dev).
  armctl_opened_library(dep_sdp CSDP csdp/declarations.h sdp)
  armctl_opened_library(dep_sdp DSDP dsdp/dsdp5.h dsdp)
  # MuJoCo (libmujoco-dev): by header and library, since the Debian package's CMake config
  # names /usr/include/libqhull_r/, which it does not install.
  armctl_opened_library(dep_mujoco MUJOCO mujoco/mujoco.h mujoco)
endif()

if(NOT TARGET armctl::dep_mustache)
  find_path(ARMCTL_MUSTACHE_INCLUDE_DIR kainjow/mustache.hpp REQUIRED)
  add_library(armctl::dep_mustache INTERFACE IMPORTED)
  set_property(TARGET armctl::dep_mustache PROPERTY
    INTERFACE_INCLUDE_DIRECTORIES "${ARMCTL_MUSTACHE_INCLUDE_DIR}")
endif()
