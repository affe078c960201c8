# ctest fixture setup reproduce.thesis_report: one `armctl reproduce --quick` of the thesis whose
# report every test that needs it reads (ReproduceTest, browser.report_page), instead of each
# running the job again. The run's exit code, stdout and stderr are kept beside the report
# (NAME.exit, NAME.out, NAME.err) for those tests to check: this entry fails only when the
# program could not be started. Inputs: ARMCTL, WORK_DIR, NAME.
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${ARMCTL} reproduce --quick --out ${WORK_DIR}/${NAME}
                WORKING_DIRECTORY ${WORK_DIR}
                OUTPUT_FILE ${WORK_DIR}/${NAME}.out
                ERROR_FILE ${WORK_DIR}/${NAME}.err
                RESULT_VARIABLE rc)
file(WRITE ${WORK_DIR}/${NAME}.exit "${rc}\n")
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "reproduce: ${ARMCTL} could not be run: ${rc}")
endif()
