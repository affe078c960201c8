# The strategy kinds, one folder each under src/strategies/ (docs/adding-a-strategy.md): this
# list is their registration. A file of a kind's folder is compiled into the armctl module it
# is named after (scenario.cpp into armctl_scenario, study.cpp into armctl_study) and checked
# against that module's layer. "linear" holds what the lqr and place kinds share, "tracking" what the model-based tracking
# kinds (computed_torque, sliding_mode, adaptive, passivity) share.
set(ARMCTL_STRATEGY_KINDS linear lqr place ts_pdc pd_gravity tracking computed_torque sliding_mode
    adaptive passivity mpc nmpc)

# armctl_strategy_files(MODULE ROOT OUT): the kinds' files of MODULE under ROOT (src/), in OUT.
function(armctl_strategy_files module root out)
  set(files)
  foreach(kind IN LISTS ARMCTL_STRATEGY_KINDS)
    if(EXISTS ${root}/strategies/${kind}/${module}.cpp)
      list(APPEND files ${root}/strategies/${kind}/${module}.cpp)
    endif()
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()
