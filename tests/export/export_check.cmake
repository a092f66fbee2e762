# One controller kind through `kinetune export`, end to end:
#   cmake -DKINETUNE=<cli> -DWORK=<folder> -DDRIVER=<closed_loop_driver.c>
#         -DHORIZON_DRIVER=<horizon_driver.c>
#         -DCOMPILERS_C=<gcc;clang> -DCOMPILERS_CXX=<g++;clang++> -DFLOAT_TOLERANCE=<t>
#         (-DDESIGN=<design.json> | -DWEIGHTS=<weights file> -DCASE=<case>)
#         [-DCAPPED_CASE=<case> -DITERATION_CAP=<n>] -P export_check.cmake
# Gets a controller (a `kinetune design` on a budget of 300 evaluations, or shipped weights with
# their case), writes its closed loop with `kinetune simulate`, then, for c and cpp in double
# and float: exports it, compiles the export with the closed-loop driver under every compiler
# (-std=c99 or -std=c++17, -Wall -Wextra -Werror -pedantic), and runs the driver, which drives
# the robot with the export and compares its wheel speeds with the simulation's at every step:
# within 1e-12 relative in double, FLOAT_TOLERANCE in float ("inf": printed, not asserted).
# A case with a receding horizon exports kt_horizon.* too: its closed loop is
# horizon_driver.c's, which runs the robot under kt_horizon_step, computes its own J and
# compares it with `kinetune evaluate`'s (1e-12 relative) and the wheel speeds with the
# simulation's (bit for bit: tolerance 0) in double; in float both are printed, not asserted.
# With CAPPED_CASE (CASE with receding_horizon.max_iterations = ITERATION_CAP), the double
# exports run again with ITERATION_CAP given at run time, against the capped case's simulation.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    string(REPLACE ";" " " command "${ARGN}")
    message(FATAL_ERROR "failed (${status}): ${command}\n${out}\n${err}")
  endif()
  set(run_output "${out}" PARENT_SCOPE)
endfunction()

if(DEFINED DESIGN)
  run(${KINETUNE} design ${DESIGN} --output ${WORK}/design --budget 300 --quiet --no-figures
      --no-bound)
  set(controller ${WORK}/design/controller.json)
  set(case_args "")
else()
  set(controller ${WEIGHTS})
  set(case_args --case ${CASE})
endif()
run(${KINETUNE} simulate --weights ${controller} ${case_args} --output ${WORK}/simulate.csv)
run(${KINETUNE} evaluate --weights ${controller} ${case_args})
string(REGEX MATCH "\"J\": ([^,\n]+)" j_line "${run_output}")
set(evaluated_j ${CMAKE_MATCH_1})

set(flags_c -std=c99 -Wall -Wextra -Werror -pedantic -O2)
set(flags_cxx -std=c++17 -Wall -Wextra -Werror -pedantic -O2)
foreach(language c cpp)
  foreach(precision double float)
    set(folder ${WORK}/${language}-${precision})
    run(${KINETUNE} export ${controller} ${case_args} --language ${language}
        --precision ${precision} --output ${folder})
    if(precision STREQUAL "double")
      set(tolerance 1e-12)
    else()
      set(tolerance ${FLOAT_TOLERANCE})
    endif()
    if(language STREQUAL "c")
      set(compilers ${COMPILERS_C})
    else()
      set(compilers ${COMPILERS_CXX})
    endif()
    # A previewing controller declares how far it looks; the driver then passes the twist ahead
    # and the error ahead, each if the step takes it.
    set(preview "")
    file(GLOB header ${folder}/kt_controller.h ${folder}/kt_controller.hpp)
    file(STRINGS ${header} preview_line REGEX "KT_PREVIEW_STEPS [0-9]+|kPreviewSteps = [0-9]+")
    if(preview_line)
      string(REGEX MATCH "[0-9]+" preview_steps "${preview_line}")
      set(preview -DPREVIEW_STEPS=${preview_steps})
      file(STRINGS ${header} twist_line REGEX "double v_ref_ahead")
      file(STRINGS ${header} error_line REGEX "double ex_ahead")
      if(twist_line)
        list(APPEND preview -DTWIST_AHEAD)
      endif()
      if(error_line)
        list(APPEND preview -DERROR_AHEAD)
      endif()
    endif()
    # With a receding horizon: the horizon's driver, the horizon's source, its tolerances.
    set(driver ${DRIVER})
    set(sources ${folder}/kt_controller.c)
    set(arguments ${tolerance})
    if(EXISTS ${folder}/kt_horizon.h OR EXISTS ${folder}/kt_horizon.hpp)
      set(driver ${HORIZON_DRIVER})
      list(APPEND sources ${folder}/kt_horizon.c)
      if(precision STREQUAL "double")
        set(arguments ${evaluated_j} 0 1e-12)
      else()
        set(arguments ${evaluated_j} inf inf)
      endif()
    endif()
    foreach(compiler ${compilers})
      get_filename_component(name ${compiler} NAME)
      set(program ${WORK}/drive-${language}-${precision}-${name})
      if(language STREQUAL "c")
        run(${compiler} ${flags_c} ${preview} -I${folder} ${sources} ${driver} -lm -o ${program})
      else()
        run(${compiler} ${flags_cxx} ${preview} -I${folder} -x c++ ${driver} -o ${program})
      endif()
      run(${program} ${WORK}/simulate.csv ${arguments})
      if(precision STREQUAL "double")
        list(APPEND capped_programs ${program})
      endif()
      string(STRIP "${run_output}" result)
      message(STATUS "${language} ${precision} (${name}): ${result}")
    endforeach()
  endforeach()
endforeach()

if(DEFINED CAPPED_CASE)
  # The run-time cap is the design's max_iterations: the same commands bit for bit.
  run(${KINETUNE} simulate --weights ${controller} --case ${CAPPED_CASE}
      --output ${WORK}/simulate-capped.csv)
  run(${KINETUNE} evaluate --weights ${controller} --case ${CAPPED_CASE})
  string(REGEX MATCH "\"J\": ([^,\n]+)" j_line "${run_output}")
  foreach(program_path IN LISTS capped_programs)
    run(${program_path} ${WORK}/simulate-capped.csv ${CMAKE_MATCH_1} 0 1e-12 ${ITERATION_CAP})
    string(STRIP "${run_output}" result)
    get_filename_component(name ${program_path} NAME)
    message(STATUS "${name}, cap ${ITERATION_CAP} at run time: ${result}")
  endforeach()
endif()
