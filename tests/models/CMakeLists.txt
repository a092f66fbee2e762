# Every *_test.cc here joins the models test binary.
file(GLOB models_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
kinetune_add_test_binary(models_test ${models_test_sources})
# libm_sincos_test forces each instruction set in turn (hwy::SetSupportedTargetsForTest).
find_package(hwy REQUIRED)
target_link_libraries(models_test PRIVATE hwy::hwy)
