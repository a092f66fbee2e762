# kinetune::toolbox: the glue and the user's layer (TrackingProblem, configs, I/O, the CLI).
configure_file(include/kinetune/toolbox/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/kinetune/toolbox/version.h @ONLY)

add_library(kinetune_toolbox
  src/atomic_file.cc
  src/case_builder.cc
  src/case_config.cc
  src/design.cc
  src/design_config.cc
  src/design_output.cc
  src/json_reader.cc
  src/open_loop_bound.cc
  src/plots.cc
  src/statistics.cc
  src/study_config.cc
  src/study_report.cc
  src/study_results.cc
  src/study_runner.cc
  src/time_series.cc
  src/tracking_gradient.cc
  src/tracking_metrics.cc
  src/tracking_problem.cc
  src/weights_io.cc
)
add_library(kinetune::toolbox ALIAS kinetune_toolbox)
set_target_properties(kinetune_toolbox PROPERTIES EXPORT_NAME toolbox)
target_include_directories(kinetune_toolbox PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_toolbox
  PUBLIC kinetune::models kinetune::solvers nlohmann_json::nlohmann_json
  PRIVATE $<BUILD_INTERFACE:kinetune_warnings>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/kinetune/toolbox/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kinetune/toolbox)

add_executable(kinetune cli/main.cc cli/stop_signal.cc cli/study_commands.cc)
target_link_libraries(kinetune PRIVATE kinetune::toolbox CLI11::CLI11 kinetune_warnings)
# The binary sits at the top of the build tree, where the README's commands expect it.
set_target_properties(kinetune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The gradient-based solvers join the CLI's registry when they were built.
foreach(adapter ceres ipopt pagmo)
  if(TARGET kinetune::solvers_${adapter})
    string(TOUPPER ${adapter} adapter_upper)
    target_link_libraries(kinetune PRIVATE kinetune::solvers_${adapter})
    target_compile_definitions(kinetune PRIVATE KINETUNE_CLI_WITH_${adapter_upper})
  endif()
endforeach()
install(TARGETS kinetune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(KINETUNE_WITH_MPI)
  target_sources(kinetune_toolbox PRIVATE src/study_mpi.cc)
  target_link_libraries(kinetune_toolbox PRIVATE MPI::MPI_CXX)
  target_compile_definitions(kinetune_toolbox PUBLIC KINETUNE_WITH_MPI)
endif()
