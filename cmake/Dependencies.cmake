# Every dependency is a Debian package installed by scripts/install-deps.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Odeint
find_package(Threads REQUIRED)
# MuJoCo (libmujoco-dev): the multibody plant of chapter 5. Found by header and library: the
# Debian package's CMake config names /usr/include/libqhull_r/, which it does not install.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY mujoco REQUIRED)
add_library(armctl_mujoco INTERFACE)
target_include_directories(armctl_mujoco INTERFACE ${MUJOCO_INCLUDE_DIR})
target_link_libraries(armctl_mujoco INTERFACE ${MUJOCO_LIBRARY})

# LAPACKE (ordered real Schur forms) has no CMake package on Debian.
find_path(LAPACKE_INCLUDE_DIR lapacke.h REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
find_package(LAPACK REQUIRED)
add_library(armctl_lapacke INTERFACE)
target_include_directories(armctl_lapacke INTERFACE ${LAPACKE_INCLUDE_DIR})
target_link_libraries(armctl_lapacke INTERFACE ${LAPACKE_LIBRARY} LAPACK::LAPACK)

# SDP backends: CSDP (libsdp-dev) and DSDP (libdsdp-dev), no CMake packages on Debian.
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
find_library(CSDP_LIBRARY sdp REQUIRED)
find_path(DSDP_INCLUDE_DIR dsdp/dsdp5.h REQUIRED)
find_library(DSDP_LIBRARY dsdp REQUIRED)
add_library(armctl_sdp INTERFACE)
target_include_directories(armctl_sdp INTERFACE ${CSDP_INCLUDE_DIR} ${DSDP_INCLUDE_DIR})
target_link_libraries(armctl_sdp INTERFACE ${CSDP_LIBRARY} ${DSDP_LIBRARY} LAPACK::LAPACK)
