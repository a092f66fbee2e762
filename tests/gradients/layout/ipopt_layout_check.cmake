# The same Ipopt design under four heap layouts gives the same controller, bit for bit:
#   cmake -DKINETUNE=<cli> -DPRELOAD=<offset_malloc.so> -DCONFIG=<design.json> -DOUTPUT=<dir> -P this
# offset_malloc.so makes every block start 0, 16, 32 or 48 bytes past a 64-byte boundary. Before
# kinetune defined its own ddot_/dasum_/dnrm2_, ATLAS's alignment-dependent sums made this
# design (paper-lemniscate, seed 4, 900 iterations) end at J 0.858835 under offsets 0 and 32 and
# at 0.148501 under 16 and 48 (validation/ERRATA.md, section 1, item 16).
set(first "")
foreach(offset 0 16 32 48)
  set(folder ${OUTPUT}/offset-${offset})
  execute_process(COMMAND ${CMAKE_COMMAND} -E env LD_PRELOAD=${PRELOAD}
                          KINETUNE_MALLOC_OFFSET=${offset}
                          ${KINETUNE} design ${CONFIG} --output ${folder} --force --quiet
                          --no-figures --no-bound
                  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "design at offset ${offset} failed (${status}):\n${out}\n${err}")
  endif()
  file(READ ${folder}/controller.json controller)
  string(JSON weights GET "${controller}" weights)
  string(JSON j GET "${controller}" J)
  string(JSON evaluations GET "${controller}" evaluations)
  string(JSON blas GET "${controller}" termination_message)
  if(blas MATCHES "resolve to another BLAS")
    message(FATAL_ERROR "kinetune's BLAS reductions are not in use: ${blas}")
  endif()
  message(STATUS "offset ${offset}: J ${j}, ${evaluations} evaluations")
  if(first STREQUAL "")
    set(first "${weights}")
    set(first_j "${j}")
  elseif(NOT weights STREQUAL first)
    message(FATAL_ERROR "offset ${offset} gives J ${j}, offset 0 gave ${first_j}: the run depends on the heap layout")
  endif()
endforeach()
