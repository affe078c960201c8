# The libraries armctl needs that Debian ships without a CMake package: found by name (never by
# a path written into armctl's package) and wrapped as imported targets. Included by the build
# and, installed beside armctlConfig.cmake, by every project that uses an installed armctl.
if(NOT TARGET armctl::dep_lapacke)
  # LAPACKE (ordered real Schur forms) over LAPACK.
  find_package(LAPACK REQUIRED)
  find_path(ARMCTL_LAPACKE_INCLUDE_DIR lapacke.h REQUIRED)
  find_library(ARMCTL_LAPACKE_LIBRARY lapacke REQUIRED)
  add_library(armctl::dep_lapacke INTERFACE IMPORTED)
  set_target_properties(armctl::dep_lapacke PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${ARMCTL_LAPACKE_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${ARMCTL_LAPACKE_LIBRARY};LAPACK::LAPACK")

  # The SDP backends: CSDP (libsdp-dev) and DSDP (libdsdp-dev).
  find_path(ARMCTL_CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
  find_library(ARMCTL_CSDP_LIBRARY sdp REQUIRED)
  find_path(ARMCTL_DSDP_INCLUDE_DIR dsdp/dsdp5.h REQUIRED)
  find_library(ARMCTL_DSDP_LIBRARY dsdp REQUIRED)
  add_library(armctl::dep_sdp INTERFACE IMPORTED)
  set_target_properties(armctl::dep_sdp PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${ARMCTL_CSDP_INCLUDE_DIR};${ARMCTL_DSDP_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${ARMCTL_CSDP_LIBRARY};${ARMCTL_DSDP_LIBRARY};LAPACK::LAPACK")

  # MuJoCo (libmujoco-dev): by header and library, since the Debian package's CMake config
  # names /usr/include/libqhull_r/, which it does not install.
  find_path(ARMCTL_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  find_library(ARMCTL_MUJOCO_LIBRARY mujoco REQUIRED)
  add_library(armctl::dep_mujoco INTERFACE IMPORTED)
  set_target_properties(armctl::dep_mujoco PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${ARMCTL_MUJOCO_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${ARMCTL_MUJOCO_LIBRARY}")
endif()
