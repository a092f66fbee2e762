# Every *_test.cc here joins the toolbox test binary.
file(GLOB toolbox_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
kinetune_add_test_binary(toolbox_test ${toolbox_test_sources})
