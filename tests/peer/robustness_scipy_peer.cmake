# A second implementation of `armctl robustness`: the sampled arms (payload included) rebuilt
# in numpy and integrated by scipy's solve_ivp (bench/python/robustness_scipy_peer.py) must end
# where armctl's runs end. Arguments: ARMCTL, PYTHON, SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE ${WORK_DIR})
set(scenario ${SOURCE_DIR}/scenarios/robustness.toml)
execute_process(COMMAND ${ARMCTL} --scenario ${scenario} robustness --only pp1_run --only lqr_run
                        --samples 30 --seed 9 --out ${WORK_DIR}/robust
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "armctl robustness failed (exit ${rc})")
endif()
foreach(simulation pp1_run lqr_run)
  execute_process(COMMAND ${PYTHON} ${SOURCE_DIR}/bench/python/robustness_scipy_peer.py ${ARMCTL}
                          ${scenario} ${simulation} ${WORK_DIR}/robust/samples.csv --check
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(rc)
    message(FATAL_ERROR "scipy disagrees with armctl on ${simulation}: ${out}${err}")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
