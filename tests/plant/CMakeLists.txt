# The MuJoCo physics plant: its config, its physics against the exact arc and the
# pitfalls, the stiff limit, determinism and the CLI. Built only when MuJoCo was found.
if(NOT TARGET kinetune::toolbox_plant)
  message(STATUS "kinetune: plant tests skipped (built without MuJoCo)")
  return()
endif()
file(GLOB plant_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
kinetune_add_test_binary(plant_test ${plant_test_sources})
target_link_libraries(plant_test PRIVATE kinetune::toolbox_plant)
