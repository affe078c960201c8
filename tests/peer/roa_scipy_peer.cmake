# A second implementation of `armctl roa`'s measured estimate: the arm's dynamics written again
# in numpy and integrated by scipy's solve_ivp (bench/python/roa_scipy_peer.py) must classify
# every sampled run as armctl does. Arguments: ARMCTL, PYTHON, SOURCE_DIR, WORK_DIR.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${ARMCTL} roa --only pp1 --only lqr2 --samples 30 --grid 0 --seed 7
                        --out ${WORK_DIR}/roa
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "armctl roa failed (exit ${rc})")
endif()
foreach(controller pp1 lqr2)
  execute_process(COMMAND ${PYTHON} ${SOURCE_DIR}/bench/python/roa_scipy_peer.py ${ARMCTL}
                          ${controller} ${WORK_DIR}/roa/samples.csv --check
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${out}")
  if(rc)
    message(FATAL_ERROR "scipy disagrees with armctl on ${controller}: ${out}${err}")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
