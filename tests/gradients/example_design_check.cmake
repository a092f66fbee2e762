# A shipped example design reaches the J its documentation claims:
#   cmake -DKINETUNE=<cli> -DCONFIG=<design.json> -DOUTPUT=<folder> -DMAX_J=<j> -P this
# and `kinetune evaluate` reproduces the recorded J exactly.
execute_process(COMMAND ${KINETUNE} design ${CONFIG} --output ${OUTPUT} --force --quiet
                        --no-figures
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "design failed (${status}):\n${out}\n${err}")
endif()
message(STATUS "${out}")
file(READ ${OUTPUT}/controller.json controller)
string(JSON j GET "${controller}" J)
string(JSON bound GET "${controller}" open_loop_bound)
if(j GREATER MAX_J)
  message(FATAL_ERROR "J = ${j}, documented as at most ${MAX_J}")
endif()
if(NOT bound STREQUAL "null" AND j LESS bound)
  message(FATAL_ERROR "J = ${j} is below the open-loop bound ${bound}: one of them is wrong")
endif()
execute_process(COMMAND ${KINETUNE} evaluate --weights ${OUTPUT}/controller.json
                RESULT_VARIABLE status OUTPUT_VARIABLE evaluated ERROR_VARIABLE err)
string(JSON evaluated_j GET "${evaluated}" J)
if(NOT status EQUAL 0 OR NOT j STREQUAL evaluated_j)
  message(FATAL_ERROR "J recorded ${j}, re-evaluated ${evaluated_j} (${status}: ${err})")
endif()
