# One static library per module, armctl_<module>, linked the way the layers depend on each
# other (README: architecture), and the umbrella armctl::armctl. The layering is enforced at
# configure time: a source or header of a module that includes a module outside its declared
# dependencies stops the build (armctl_check_layers below); the link lines mirror the same
# dependencies, so a call into an undeclared module does not link either.

# The thesis scenario is compiled into the library so every command works without a file.
set(ARMCTL_THESIS_SCENARIO ${PROJECT_SOURCE_DIR}/scenarios/thesis.toml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARMCTL_THESIS_SCENARIO})
file(READ ${ARMCTL_THESIS_SCENARIO} ARMCTL_THESIS_TOML)
configure_file(scenario/embedded_scenarios.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp @ONLY)

# The strategy kinds' registration: the list of their folders.
include(strategies/kinds.cmake)

# armctl_module(NAME SOURCES ... MODULES <armctl modules it uses> PUBLIC ... PRIVATE ...
#               [UNITY_BATCH N]): UNITY_BATCH, sources per unity file (cmake/Unity.cmake).
function(armctl_module name)
  cmake_parse_arguments(M "" "UNITY_BATCH" "SOURCES;MODULES;PUBLIC;PRIVATE" ${ARGN})
  # The module's files of the strategy kinds.
  armctl_strategy_files(${name} ${CMAKE_CURRENT_SOURCE_DIR} kind_files)
  list(APPEND M_SOURCES ${kind_files})
  add_library(armctl_${name} STATIC ${M_SOURCES})
  if(M_UNITY_BATCH)
    set_target_properties(armctl_${name} PROPERTIES ARMCTL_UNITY_BATCH ${M_UNITY_BATCH})
  endif()
  add_library(armctl::armctl_${name} ALIAS armctl_${name})
  target_include_directories(armctl_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  # A module's private headers by their folder: "scenario/table_reader.hpp", and the kinds'
  # declarations of one layer, "strategies/scenario.hpp" (checked by armctl_check_layers too).
  target_include_directories(armctl_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(modules)
  foreach(m IN LISTS M_MODULES)
    list(APPEND modules armctl_${m})
  endforeach()
  target_link_libraries(armctl_${name} PUBLIC ${modules} ${M_PUBLIC} PRIVATE ${M_PRIVATE})
  set_target_properties(armctl_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  armctl_unity(armctl_${name})
  set_property(GLOBAL APPEND PROPERTY ARMCTL_MODULE_TARGETS armctl_${name})
  set_property(GLOBAL PROPERTY ARMCTL_MODULE_DEPS_${name} ${M_MODULES})
endfunction()

armctl_module(cluster
  SOURCES cluster/cluster.cpp
  PUBLIC Eigen3::Eigen)
armctl_module(platform
  SOURCES platform/blas_lock.cpp platform/shared_library.cpp
  PRIVATE ${CMAKE_DL_LIBS})
# Eigen's dense decompositions compiled once (include/armctl/linalg/decompositions.hpp).
armctl_module(linalg
  SOURCES linalg/decompositions.cpp
  PUBLIC Eigen3::Eigen)
armctl_module(io
  SOURCES io/csv.cpp io/json.cpp io/markup.cpp io/output_folder.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
armctl_module(model
  SOURCES model/arm_parameters.cpp model/arm_dynamics.cpp model/base_parameters.cpp
          model/serial_chain.cpp model/chain_dynamics.cpp model/urdf.cpp
  MODULES linalg PUBLIC Eigen3::Eigen PRIVATE fmt::fmt urdfdom::urdfdom_model)
armctl_module(ident
  SOURCES ident/excitation.cpp ident/identification.cpp ident/motion_data.cpp
          ident/chain_base_parameters.cpp
  MODULES io linalg model PRIVATE fmt::fmt)
armctl_module(linear
  SOURCES linear/analysis.cpp linear/discretization.cpp linear/equilibria.cpp
          linear/linearization.cpp linear/sampled_loop.cpp linear/chain_linearization.cpp
  MODULES linalg model PRIVATE fmt::fmt)
# The heaviest sources of the tree, two per unity file: an edit to lqr.cpp recompiles it with
# ordered_qz.cpp only (docs/development.md: the edit-build loop).
armctl_module(control
  SOURCES control/lqr.cpp control/ordered_qz.cpp control/observer_design.cpp
          control/pd_gravity.cpp control/pole_placement.cpp control/tracking_law.cpp
          control/chain_pd_gravity.cpp control/computed_torque.cpp control/sliding_mode.cpp
          control/slotine_li.cpp control/reference.cpp control/mpc.cpp control/mpc_terminal_set.cpp control/nmpc.cpp control/box_qp.c
  MODULES ident linalg linear model platform PRIVATE fmt::fmt armctl::dep_lapacke
  UNITY_BATCH 2)
armctl_module(lmi
  SOURCES lmi/csdp_backend.cpp lmi/dsdp_backend.cpp lmi/expression.cpp lmi/problem.cpp
  MODULES linalg platform PUBLIC Eigen3::Eigen PRIVATE fmt::fmt armctl::dep_sdp Threads::Threads)
# CSDP, opened at run time, finds armctl's user_exit hook by name in the global scope: every
# executable that links armctl_lmi exports it.
target_link_options(armctl_lmi INTERFACE "LINKER:--export-dynamic-symbol=user_exit")
armctl_module(sim
  SOURCES sim/controller.cpp sim/metrics.cpp sim/observer.cpp sim/plant.cpp sim/sampling.cpp
          sim/simulator.cpp sim/chain_simulator.cpp
  MODULES linear model PRIVATE fmt::fmt Boost::headers)
armctl_module(fuzzy
  SOURCES fuzzy/fuzzy_loop.cpp fuzzy/names.cpp fuzzy/pdc_design.cpp fuzzy/sampled_pdc.cpp
          fuzzy/ts_model.cpp fuzzy/uncertain_model.cpp
  MODULES lmi model sim PRIVATE fmt::fmt)
armctl_module(mujoco
  SOURCES mujoco/mujoco_plant.cpp mujoco/mujoco_chain.cpp
  MODULES io linalg model platform sim PRIVATE fmt::fmt armctl::dep_mujoco)
armctl_module(roa
  SOURCES roa/certified_region.cpp
  MODULES fuzzy lmi linear model PRIVATE fmt::fmt)
armctl_module(scenario
  SOURCES scenario/scenario.cpp scenario/scenario_error.cpp scenario/scenario_toml.cpp
          scenario/robot_file.cpp scenario/reference_file.cpp
          scenario/table_reader.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp
  MODULES control fuzzy ident io model mujoco sim PRIVATE fmt::fmt tomlplusplus::tomlplusplus)
armctl_module(study
  SOURCES study/closed_loop.cpp study/design.cpp study/identification.cpp study/roa.cpp
          study/robot_regions.cpp study/robot_runs.cpp study/robustness.cpp
          study/sampling.cpp study/simulate.cpp study/strategies.cpp study/sweep.cpp
          study/mpc_chain_controller.cpp study/tracking_controller.cpp
          study/validate.cpp
  MODULES cluster control fuzzy ident linear mujoco roa scenario sim PRIVATE fmt::fmt Threads::Threads)
# The C templates of armctl export, src/codegen/templates/*.mustache and each kind's
# src/strategies/<kind>/*.mustache, compiled into armctl_codegen as text (codegen/c_text.hpp:
# CTemplate), each named by its path without ".mustache": "unit.h", "linear/feedback.c".
file(GLOB ARMCTL_C_TEMPLATES ${CMAKE_CURRENT_SOURCE_DIR}/codegen/templates/*.mustache)
foreach(kind IN LISTS ARMCTL_STRATEGY_KINDS)
  file(GLOB kind_templates ${CMAKE_CURRENT_SOURCE_DIR}/strategies/${kind}/*.mustache)
  list(APPEND ARMCTL_C_TEMPLATES ${kind_templates})
endforeach()
# The MPC's QP solver, which the exported units copy as the library compiles it: "control/box_qp.c"
# and "control/box_qp.h".
list(APPEND ARMCTL_C_TEMPLATES ${CMAKE_CURRENT_SOURCE_DIR}/control/box_qp.c
     ${PROJECT_SOURCE_DIR}/include/armctl/control/box_qp.h)
set(entries "")
foreach(t IN LISTS ARMCTL_C_TEMPLATES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${t})
  file(READ ${t} text)
  file(RELATIVE_PATH name ${CMAKE_CURRENT_SOURCE_DIR} ${t})
  string(REGEX REPLACE "^(codegen/templates|strategies|\\.\\./include/armctl)/" "" name "${name}")
  string(REGEX REPLACE "\\.mustache$" "" name "${name}")
  string(APPEND entries "    {\"${name}\", R\"armctl_template(${text})armctl_template\"},\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/c_templates.cpp.new
     "// Generated by src/CMakeLists.txt from the .mustache files: do not edit.\n"
     "#include <map>\n#include <string_view>\n\n#include \"armctl/demand.hpp\"\n"
     "#include \"codegen/c_text.hpp\"\n\n"
     "namespace armctl::codegen::internal {\n\n"
     "std::string_view CTemplate(std::string_view name) {\n"
     "  static const std::map<std::string_view, std::string_view> templates = {\n"
     "${entries}  };\n"
     "  const auto found = templates.find(name);\n"
     "  ARMCTL_DEMAND(found != templates.end(), \"no C template named \" + std::string(name));\n"
     "  return found->second;\n}\n\n}  // namespace armctl::codegen::internal\n")
file(COPY_FILE ${CMAKE_CURRENT_BINARY_DIR}/c_templates.cpp.new
     ${CMAKE_CURRENT_BINARY_DIR}/c_templates.cpp ONLY_IF_DIFFERENT)
armctl_module(codegen
  SOURCES codegen/c_text.cpp codegen/c_writer.cpp codegen/export_plan.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/c_templates.cpp
  MODULES fuzzy linear model scenario study PRIVATE fmt::fmt armctl::dep_mustache)
armctl_module(report
  SOURCES report/arm_player.cpp report/brief_report.cpp report/chain_player.cpp
          report/comparison_section.cpp report/player_common.cpp report/robot_report.cpp
          report/study_sections.cpp
          report/document.cpp
          report/figures.cpp report/json_export.cpp report/reproduce.cpp
          report/recommendation.cpp report/thesis_comparison.cpp report/verdict.cpp
  MODULES io linear mujoco scenario sim study PRIVATE fmt::fmt)

# The umbrella: every module.
add_library(armctl INTERFACE)
add_library(armctl::armctl ALIAS armctl)
get_property(ARMCTL_MODULE_TARGETS GLOBAL PROPERTY ARMCTL_MODULE_TARGETS)
target_link_libraries(armctl INTERFACE ${ARMCTL_MODULE_TARGETS})

# The layering check: every `#include "armctl/<m>/..."` or private `#include "<m>/..."` of a
# module's files names the module itself or one of its declared dependencies (transitively); a
# kind's file strategies/<kind>/<m>.cpp and the declarations strategies/<m>.hpp are the module
# <m>'s.
function(armctl_check_layers)
  get_property(targets GLOBAL PROPERTY ARMCTL_MODULE_TARGETS)
  foreach(target IN LISTS targets)
    string(REPLACE "armctl_" "" module ${target})
    # The allowed modules: the closure of the declared dependencies.
    set(allowed ${module})
    set(queue ${module})
    while(queue)
      list(POP_FRONT queue current)
      get_property(deps GLOBAL PROPERTY ARMCTL_MODULE_DEPS_${current})
      foreach(d IN LISTS deps)
        if(NOT d IN_LIST allowed)
          list(APPEND allowed ${d})
          list(APPEND queue ${d})
        endif()
      endforeach()
    endwhile()
    file(GLOB_RECURSE files ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp
         ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.hpp ${PROJECT_SOURCE_DIR}/include/armctl/${module}/*.hpp
         ${CMAKE_CURRENT_SOURCE_DIR}/strategies/*/${module}.cpp
         ${CMAKE_CURRENT_SOURCE_DIR}/strategies/${module}.hpp)
    foreach(f IN LISTS files)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
      file(STRINGS ${f} includes REGEX "^#include \"(armctl/)?[a-z_]+/")
      foreach(line IN LISTS includes)
        if(line MATCHES "^#include \"strategies/([a-z_]+)\\.hpp\"")
          set(used ${CMAKE_MATCH_1})
        elseif(line MATCHES "^#include \"armctl/([a-z_]+)/")
          set(used ${CMAKE_MATCH_1})
        elseif(line MATCHES "^#include \"([a-z_]+)/" AND NOT CMAKE_MATCH_1 STREQUAL "armctl")
          set(used ${CMAKE_MATCH_1})
        else()
          continue()  # armctl/demand.hpp and the like: below every module
        endif()
        if(NOT used IN_LIST allowed)
          message(FATAL_ERROR "layering: ${f} includes ${used}/, but module '${module}' "
                              "may use only: ${allowed}")
        endif()
      endforeach()
    endforeach()
  endforeach()
endfunction()
armctl_check_layers()

# Eigen's decompositions come through armctl/linalg/decompositions.hpp, which declares the
# instances compiled once in src/linalg: a file that includes Eigen's own headers for them
# compiles its own copy of each (correct, but the cost the header removes).
function(armctl_check_decomposition_includes)
  file(GLOB_RECURSE files LIST_DIRECTORIES false
       ${PROJECT_SOURCE_DIR}/src/*.[ch]pp ${PROJECT_SOURCE_DIR}/include/*.hpp
       ${PROJECT_SOURCE_DIR}/apps/*.[ch]pp ${PROJECT_SOURCE_DIR}/tests/*.[ch]pp
       ${PROJECT_SOURCE_DIR}/python/*.[ch]pp ${PROJECT_SOURCE_DIR}/bench/*.[ch]pp
       ${PROJECT_SOURCE_DIR}/fuzz/*.[ch]pp)
  foreach(f IN LISTS files)
    if(f MATCHES "/linalg/decompositions\\.hpp$")
      continue()
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
    file(STRINGS ${f} direct REGEX "^#include <Eigen/(Dense|Eigenvalues|LU|QR|SVD|Cholesky)>")
    if(direct)
      message(FATAL_ERROR "${f}: ${direct}: include \"armctl/linalg/decompositions.hpp\" instead "
                          "(it declares the decompositions compiled once in src/linalg)")
    endif()
  endforeach()
endfunction()
armctl_check_decomposition_includes()

set(ARMCTL_MODULE_TARGETS ${ARMCTL_MODULE_TARGETS} PARENT_SCOPE)
