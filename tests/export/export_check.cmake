# One controller kind through `kinetune export`, end to end:
#   cmake -DKINETUNE=<cli> -DWORK=<folder> -DDRIVER=<closed_loop_driver.c>
#         -DCOMPILERS_C=<gcc;clang> -DCOMPILERS_CXX=<g++;clang++> -DFLOAT_TOLERANCE=<t>
#         (-DDESIGN=<design.json> | -DWEIGHTS=<weights file> -DCASE=<case>) -P export_check.cmake
# Gets a controller (a `kinetune design` on a budget of 300 evaluations, or shipped weights with
# their case), writes its closed loop with `kinetune simulate`, then, for c and cpp in double
# and float: exports it, compiles the export with the closed-loop driver under every compiler
# (-std=c99 or -std=c++17, -Wall -Wextra -Werror -pedantic), and runs the driver, which drives
# the robot with the export and compares its wheel speeds with the simulation's at every step:
# within 1e-12 relative in double, FLOAT_TOLERANCE in float ("inf": printed, not asserted).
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
    # A previewing controller declares how far it looks; the driver then passes the twist ahead.
    set(preview "")
    file(GLOB header ${folder}/kt_controller.h ${folder}/kt_controller.hpp)
    file(STRINGS ${header} preview_line REGEX "KT_PREVIEW_STEPS [0-9]+|kPreviewSteps = [0-9]+")
    if(preview_line)
      string(REGEX MATCH "[0-9]+" preview_steps "${preview_line}")
      set(preview -DPREVIEW_STEPS=${preview_steps})
    endif()
    foreach(compiler ${compilers})
      get_filename_component(name ${compiler} NAME)
      set(program ${WORK}/drive-${language}-${precision}-${name})
      if(language STREQUAL "c")
        run(${compiler} ${flags_c} ${preview} -I${folder} ${folder}/kt_controller.c ${DRIVER} -lm
            -o ${program})
      else()
        run(${compiler} ${flags_cxx} ${preview} -I${folder} -x c++ ${DRIVER} -o ${program})
      endif()
      run(${program} ${WORK}/simulate.csv ${tolerance})
      string(STRIP "${run_output}" result)
      message(STATUS "${language} ${precision} (${name}): ${result}")
    endforeach()
  endforeach()
endforeach()
