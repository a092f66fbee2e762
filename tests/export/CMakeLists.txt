# The exported controller (`kinetune export`). Per controller kind, export_check.cmake exports a
# controller in C and C++, double and float, compiles each export with gcc and clang in strict
# C99 / C++17, runs the paper's closed loop around it and compares its wheel speeds with
# `kinetune simulate`'s: within 1e-12 relative in double; in float the largest deviation is
# printed, not asserted (in a loop as sensitive as a 300-evaluation design's it reaches O(1)).
# export_test checks the command's errors and the files' promises.
find_program(KINETUNE_EXPORT_GCC gcc)
find_program(KINETUNE_EXPORT_GXX g++)
find_program(KINETUNE_EXPORT_CLANG clang)
find_program(KINETUNE_EXPORT_CLANGXX clang++)
set(c_compilers)
set(cxx_compilers)
foreach(pair "GCC;GXX" "CLANG;CLANGXX")
  list(GET pair 0 c)
  list(GET pair 1 cxx)
  if(KINETUNE_EXPORT_${c} AND KINETUNE_EXPORT_${cxx})
    list(APPEND c_compilers ${KINETUNE_EXPORT_${c}})
    list(APPEND cxx_compilers ${KINETUNE_EXPORT_${cxx}})
  else()
    message(WARNING "kinetune: ${c} not found; the export tests compile without it")
  endif()
endforeach()

# kind -> how its controller is made: a design on 300 evaluations, or shipped weights + case.
set(export_kinds mlp-paper mlp-feedforward mlp-logistic mlp-preview linear linear-preview kanayama
    kanayama-residual mlp-horizon kanayama-horizon linear-horizon kanayama-residual-horizon
    mlp-error-ahead kanayama-residual-error-ahead linear-error-ahead-horizon
    mlp-horizon-servo-lag)
set(export_mlp-paper DESIGN=${PROJECT_SOURCE_DIR}/examples/designs/paper-circle.json)
set(export_mlp-feedforward DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-feedforward.json)
set(export_mlp-logistic DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-logistic.json)
set(export_mlp-preview DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-preview.json)
set(export_linear DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/linear.json)
set(export_linear-preview DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/linear-preview.json)
set(export_kanayama-residual DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/kanayama-residual.json)
# The error to the reference ahead as inputs (ex_ahead, ey_ahead, eth_ahead): a network's, the
# correcting network's, and a linear law's under a receding horizon.
set(export_mlp-error-ahead DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-error-ahead.json)
set(export_kanayama-residual-error-ahead
    DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/kanayama-residual-error-ahead.json)
set(export_linear-error-ahead-horizon
    DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/linear-error-ahead-horizon.json)
set(export_kanayama WEIGHTS=${PROJECT_SOURCE_DIR}/examples/weights/kanayama-gains.txt
    CASE=${PROJECT_SOURCE_DIR}/examples/cases/paper-lemniscate-kanayama.json)
# Under a receding horizon, each a 300-evaluation design: the `general` recipe's
# network (feedforward twist, wheel limit, 20 steps ahead) on the circle, and Kanayama's law on
# the lemniscate, which also runs its export with a lower iteration cap given at run time, and a
# linear law that reads its previous wheel speeds and previews the reference, and Kanayama's law
# with a network's correction.
set(export_mlp-horizon DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-horizon.json)
set(export_linear-horizon DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/linear-horizon.json)
set(export_kanayama-residual-horizon
    DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/kanayama-residual-horizon.json)
# A horizon that predicts the robot's lagging servos (the `general` recipe's): the driver's
# robot lags as the model does.
set(export_mlp-horizon-servo-lag
    DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/mlp-horizon-servo-lag.json)
set(export_kanayama-horizon DESIGN=${CMAKE_CURRENT_SOURCE_DIR}/designs/kanayama-horizon.json
    CAPPED_CASE=${CMAKE_CURRENT_SOURCE_DIR}/designs/kanayama-horizon-3-iterations-case.json
    ITERATION_CAP=3)
foreach(kind ${export_kinds})
  set(definitions)
  foreach(d ${export_${kind}})
    list(APPEND definitions -D${d})
  endforeach()
  add_test(NAME export.closed_loop.${kind}
           COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${kind}
                   -DDRIVER=${CMAKE_CURRENT_SOURCE_DIR}/closed_loop_driver.c
                   -DHORIZON_DRIVER=${CMAKE_CURRENT_SOURCE_DIR}/horizon_driver.c
                   "-DCOMPILERS_C=${c_compilers}" "-DCOMPILERS_CXX=${cxx_compilers}"
                   -DFLOAT_TOLERANCE=inf ${definitions}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/export_check.cmake)
  set_tests_properties(export.closed_loop.${kind} PROPERTIES TIMEOUT 300)
endforeach()

kinetune_add_test_binary(export_test export_test.cc)
# export_test checks that every registered controller kind has an end-to-end check above.
string(REPLACE ";" "," export_kinds_joined "${export_kinds}")
target_compile_definitions(export_test PRIVATE "KINETUNE_EXPORT_KINDS=\"${export_kinds_joined}\"")
