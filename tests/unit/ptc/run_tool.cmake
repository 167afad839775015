# Runs CMD (a ;-list), checks its exit code is CODE and that stdout+stderr
# match REGEX.
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                WORKING_DIRECTORY ${WORK})
set(all "${out}${err}")
string(REPLACE "\n" " " flat "${all}")
if(NOT "${rc}" STREQUAL "${CODE}")
  message(FATAL_ERROR "exit code ${rc}, expected ${CODE}\n${all}")
endif()
if(NOT flat MATCHES "${REGEX}")
  message(FATAL_ERROR "output does not match '${REGEX}':\n${all}")
endif()
message(STATUS "ok: ${all}")
