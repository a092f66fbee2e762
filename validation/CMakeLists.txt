# The paper's numbers reproduced: one program per study, each writing Markdown tables and the
# CSV of every run to validation/results/ (see validation/README.md).
add_library(kinetune_validation_study STATIC study.cc baselines.cc)
target_link_libraries(kinetune_validation_study PUBLIC kinetune::toolbox
                      PRIVATE kinetune_warnings)
target_include_directories(kinetune_validation_study PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(kinetune_validation_study PRIVATE
  KINETUNE_VALIDATION_RESULTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/results")

foreach(program explore case_studies equal_evaluations floor)
  add_executable(${program} ${program}.cc)
  target_link_libraries(${program} PRIVATE kinetune_validation_study CLI11::CLI11
                        kinetune_warnings)
endforeach()

# Studies of the optional components, each in its own folder.
if(KINETUNE_WITH_CVODE AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cvode/CMakeLists.txt)
  add_subdirectory(cvode)
endif()
if(KINETUNE_WITH_CERES AND KINETUNE_WITH_IPOPT AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bound/CMakeLists.txt)
  add_subdirectory(bound)
endif()
