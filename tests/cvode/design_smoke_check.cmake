# Smoke test of a design on the continuous robot (integrator cvode) with a gradient solver:
#   cmake -DKINETUNE=<cli> -DCONFIG=<design.json> -DOUTPUT=<folder> -DBUDGET=<n> -P this
# Like examples/smoke_check.cmake, except for the budget: a local solver checks it after each of
# its iterations (so it may end a few evaluations past it) and may converge well before it.
# Checks: the design runs, the folder is complete, the case recorded is on cvode, the design is
# no worse than its start, and `kinetune evaluate` reproduces the recorded J exactly.
execute_process(COMMAND ${KINETUNE} design ${CONFIG} --output ${OUTPUT} --force --budget ${BUDGET}
                        --quiet --no-figures
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "design failed (${status}):\n${out}\n${err}")
endif()
foreach(file controller.json timeseries.csv history.csv report.md)
  if(NOT EXISTS ${OUTPUT}/${file})
    message(FATAL_ERROR "${OUTPUT}/${file} is missing")
  endif()
endforeach()
file(READ ${OUTPUT}/controller.json controller)
string(JSON integrator GET "${controller}" case integrator)
if(NOT integrator STREQUAL "cvode")
  message(FATAL_ERROR "the design's case uses integrator '${integrator}', not cvode")
endif()
string(JSON recorded_j GET "${controller}" J)
string(JSON initial_j GET "${controller}" initial_J)
string(JSON evaluations GET "${controller}" evaluations)
if(evaluations LESS 1)
  message(FATAL_ERROR "controller.json records ${evaluations} evaluations")
endif()
if(recorded_j GREATER initial_j)
  message(FATAL_ERROR "J = ${recorded_j} is worse than the start's ${initial_j}")
endif()
execute_process(COMMAND ${KINETUNE} evaluate --weights ${OUTPUT}/controller.json
                RESULT_VARIABLE status OUTPUT_VARIABLE evaluated ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "kinetune evaluate failed (${status}): ${err}")
endif()
string(JSON evaluated_j GET "${evaluated}" J)
if(NOT recorded_j STREQUAL evaluated_j)
  message(FATAL_ERROR "J recorded ${recorded_j}, re-evaluated ${evaluated_j}")
endif()
message(STATUS "J = ${recorded_j} (start ${initial_j}, ${evaluations} evaluations) reproduced")
