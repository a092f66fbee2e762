# kinetune::toolbox: the glue and the user's layer, in rooms that depend one way:
#   io  <-  config  <-  problem  <-  design  <-  study  <-  cli
#                                              <-  export  <-  cli
# io: files in and out (atomic writes, JSON, weights, figures); config: case, design and study
# configs and the models they build; problem: a rollout seen as a solvers::Problem, its
# derivatives, metrics and the open-loop bound; design: the design pipeline and its folder;
# study: the grid engine (solver variants x problems x seeds on threads) and studies on it,
# their results, statistics and reports; export: a designed controller as plain C or C++.
# Each room is a library whose headers only the rooms above it see, so an include that runs
# the wrong way does not compile. kinetune::toolbox is all of them.

# kinetune_toolbox_room(NAME SOURCES... DEPENDS rooms-or-targets...)
function(kinetune_toolbox_room name)
  cmake_parse_arguments(ROOM "" "" "SOURCES;DEPENDS" ${ARGN})
  set(target kinetune_toolbox_${name})
  list(TRANSFORM ROOM_SOURCES PREPEND ${name}/src/)
  add_library(${target} ${ROOM_SOURCES})
  add_library(kinetune::toolbox_${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME toolbox_${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${name}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${ROOM_DEPENDS} PRIVATE $<BUILD_INTERFACE:kinetune_warnings>)
  set_property(GLOBAL APPEND PROPERTY KINETUNE_TOOLBOX_ROOMS ${target})
endfunction()

kinetune_toolbox_room(io
  SOURCES atomic_file.cc json_reader.cc plots.cc staged_folder.cc weights_io.cc
  DEPENDS nlohmann_json::nlohmann_json)
configure_file(io/include/kinetune/toolbox/io/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/kinetune/toolbox/io/version.h @ONLY)
target_include_directories(kinetune_toolbox_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/kinetune/toolbox/io/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kinetune/toolbox/io)

kinetune_toolbox_room(config
  SOURCES case_builder.cc case_config.cc design_config.cc perturbation_sizes.cc study_config.cc
    suite_config.cc trajectory_config.cc general_design.cc design_overrides.cc controllers/controller_kinds.cc
    controllers/kanayama_kind.cc controllers/kanayama_residual_kind.cc controllers/linear_kind.cc
    controllers/mlp_kind.cc
  DEPENDS kinetune::toolbox_io kinetune::models kinetune::solvers)

kinetune_toolbox_room(problem
  SOURCES case_perturbation.cc open_loop_bound.cc perturbation_sampler.cc rollout_derivatives.cc
    rollout_speed.cc tracking_metrics.cc tracking_problem.cc
  DEPENDS kinetune::toolbox_config)

kinetune_toolbox_room(design
  SOURCES controller_record.cc design.cc design_output.cc time_series.cc
  DEPENDS kinetune::toolbox_problem)

# export: a designed controller as self-contained C99 or C++17 code (`kinetune export`).
kinetune_toolbox_room(export
  SOURCES code_dialect.cc control_law_code.cc controller_files.cc export_folder.cc
          export_options.cc export_source.cc horizon_code.cc kanayama_law_code.cc
          kanayama_residual_law_code.cc
          linear_law_code.cc mlp_law_code.cc
  DEPENDS kinetune::toolbox_design)

kinetune_toolbox_room(study
  SOURCES grid.cc grid_output.cc machine.cc profiles.cc statistics.cc study_report.cc study_results.cc
          study_runner.cc
  DEPENDS kinetune::toolbox_design)
if(KINETUNE_WITH_MPI)
  target_sources(kinetune_toolbox_study PRIVATE study/src/study_mpi.cc)
  target_link_libraries(kinetune_toolbox_study PRIVATE MPI::MPI_CXX)
  target_compile_definitions(kinetune_toolbox_study PUBLIC KINETUNE_WITH_MPI)
endif()

# robustness: Monte Carlo evaluation of a designed controller on a perturbed real robot
# (`kinetune robustness`); its statistics are the study room's order statistics.
kinetune_toolbox_room(robustness
  SOURCES robustness_evaluation.cc robustness_options.cc
          robustness_output.cc robustness_statistics.cc
  DEPENDS kinetune::toolbox_study)

# plant: the robot as a MuJoCo physics plant in the closed loop (models/plant.h is
# the interface). Optional, and like the optional solver adapters a build-tree library, not part
# of the installed package; MuJoCo is private to it (only mujoco_plant.cc includes it).
if(KINETUNE_WITH_MUJOCO)
  add_library(kinetune_toolbox_plant plant/src/case_plant.cc plant/src/mujoco_plant.cc
              plant/src/plant_config.cc plant/src/plant_rollout.cc plant/src/robot_mjcf.cc)
  add_library(kinetune::toolbox_plant ALIAS kinetune_toolbox_plant)
  target_include_directories(kinetune_toolbox_plant PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/plant/include>)
  target_link_libraries(kinetune_toolbox_plant PUBLIC kinetune::toolbox_design
                        PRIVATE mujoco::mujoco kinetune_warnings)
  target_compile_definitions(kinetune_toolbox_plant PUBLIC KINETUNE_WITH_MUJOCO)
endif()

add_library(kinetune_toolbox INTERFACE)
add_library(kinetune::toolbox ALIAS kinetune_toolbox)
set_target_properties(kinetune_toolbox PROPERTIES EXPORT_NAME toolbox)
target_link_libraries(kinetune_toolbox INTERFACE kinetune::toolbox_study kinetune::toolbox_export
  kinetune::toolbox_robustness)
set_property(GLOBAL APPEND PROPERTY KINETUNE_TOOLBOX_ROOMS kinetune_toolbox)

add_executable(kinetune cli/main.cc cli/stop_signal.cc cli/study_commands.cc
  cli/suite_command.cc cli/robustness_command.cc cli/bench_command.cc cli/plant_command.cc)
target_link_libraries(kinetune PRIVATE kinetune::toolbox CLI11::CLI11 kinetune_warnings)
# The binary sits at the top of the build tree, where the README's commands expect it.
set_target_properties(kinetune PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(TARGET kinetune::toolbox_plant)
  target_link_libraries(kinetune PRIVATE kinetune::toolbox_plant)
endif()
# The gradient-based solvers join the CLI's registry when they were built.
foreach(adapter ceres ipopt)
  if(TARGET kinetune::solvers_${adapter})
    target_link_libraries(kinetune PRIVATE kinetune::solvers_${adapter})
  endif()
endforeach()
# pagmo's solvers come as a plugin, loaded when one is asked for (cli/main.cc): from beside
# the binary in the build tree, else from the install tree relative to the binary (wherever
# the tree was installed). The plugin binds to the CLI's registry, so the CLI exports its
# symbols.
if(TARGET kinetune_pagmo_plugin)
  add_dependencies(kinetune kinetune_pagmo_plugin)
  set_target_properties(kinetune PROPERTIES ENABLE_EXPORTS ON)
  file(RELATIVE_PATH plugin_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
       ${CMAKE_INSTALL_FULL_LIBDIR}/kinetune)
  target_compile_definitions(kinetune PRIVATE KINETUNE_PLUGIN_DIR_FROM_BIN="${plugin_dir_from_bin}")
endif()
install(TARGETS kinetune RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
