# Every *_test.cc here joins the toolbox test binary.
file(GLOB toolbox_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
kinetune_add_test_binary(toolbox_test ${toolbox_test_sources})
# The optional solver adapters register themselves when linked, so that the shipped designs and
# studies that name them are checked whole when they were built.
foreach(adapter ceres ipopt pagmo)
  if(TARGET kinetune::solvers_${adapter})
    target_link_libraries(toolbox_test PRIVATE kinetune::solvers_${adapter})
  endif()
endforeach()
