# The continuous-time validation (validation/cvode/README.md). Added by
# validation/CMakeLists.txt with add_subdirectory(cvode); works as well from any project that
# has the kinetune targets (it looks CLI11 up itself when the caller has not).
if(NOT TARGET kinetune::toolbox)
  message(FATAL_ERROR "validation/cvode needs the kinetune targets")
endif()
get_target_property(_kinetune_models_defs kinetune_models INTERFACE_COMPILE_DEFINITIONS)
if(NOT "KINETUNE_WITH_CVODE" IN_LIST _kinetune_models_defs)
  message(STATUS "kinetune: built without CVODE; validation/cvode (cvode_study) is skipped")
  return()
endif()
if(NOT TARGET CLI11::CLI11)
  find_package(CLI11 REQUIRED)
endif()

add_executable(cvode_study cvode_study.cc)
target_link_libraries(cvode_study PRIVATE kinetune::toolbox CLI11::CLI11 kinetune_warnings)
# The gradient designs (cfa_abc_then_ceres, on euler and on cvode) need the Ceres adapter;
# without it the study runs the derivative-free designs only and says so.
if(TARGET kinetune::solvers_ceres)
  target_link_libraries(cvode_study PRIVATE kinetune::solvers_ceres)
  target_compile_definitions(cvode_study PRIVATE KINETUNE_CVODE_STUDY_WITH_CERES)
endif()
# C++20 stated here too: a parent project that adds this folder may not set CMAKE_CXX_STANDARD.
target_compile_features(cvode_study PRIVATE cxx_std_20)
get_filename_component(_kinetune_results_dir "${CMAKE_CURRENT_SOURCE_DIR}/../results" ABSOLUTE)
target_compile_definitions(cvode_study PRIVATE
  KINETUNE_CVODE_RESULTS_DIR="${_kinetune_results_dir}")
