# Example programs users copy; each is also a ctest smoke test so it cannot rot.
foreach(example design_paper_circle design_paper_lemniscate)
  add_executable(${example} ${example}.cc)
  target_link_libraries(${example} PRIVATE kinetune::toolbox kinetune_warnings)
endforeach()

if(BUILD_TESTING)
  # Smoke tests on a tiny budget: run the program (or `kinetune design`), then check that the
  # output folder is complete and that `kinetune evaluate` reproduces the recorded J exactly.
  set(smoke ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.cmake)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  foreach(example design_paper_circle design_paper_lemniscate)
    add_test(NAME example.${example}
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:${example}>;${out}/${example};300"
                     -DOUTPUT=${out}/${example} -P ${smoke})
  endforeach()
  foreach(design paper-circle paper-lemniscate paper-circle-kinetune paper-lemniscate-kinetune)
    add_test(NAME example.kinetune_design.${design}
             COMMAND ${CMAKE_COMMAND} -DKINETUNE=$<TARGET_FILE:kinetune>
                     "-DRUN=$<TARGET_FILE:kinetune>;design;${CMAKE_CURRENT_SOURCE_DIR}/designs/${design}.json;--output;${out}/${design};--force;--budget;300;--quiet"
                     -DOUTPUT=${out}/${design} -P ${smoke})
  endforeach()
endif()
