# kinetune::models: robot kinematics, integrators, reference paths, controllers and the
# closed-loop rollout. Knows nothing of optimisation.
add_library(kinetune_models
  src/batch_rollout.cc
  src/sincos_table.cc
  src/circle_trajectory.cc
  src/diff_drive.cc
  src/lemniscate_trajectory.cc
  src/libm_sincos.cc
  src/mlp_derivatives.cc
  src/mlp_forward.cc
  src/mlp_structure.cc
  src/receding_horizon.cc
  src/reference_series.cc
  src/sampled_trajectory.cc
  src/twist_profile_trajectory.cc
  src/vector_sigmoid.cc
)
add_library(kinetune::models ALIAS kinetune_models)
set_target_properties(kinetune_models PROPERTIES EXPORT_NAME models)
target_include_directories(kinetune_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_models PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:kinetune_warnings>)
# The batched rollout: Google Highway's vectors and run-time dispatch. foreach_target.h
# re-includes batch_rollout.cc by name, so src/ is on the include path.
find_package(hwy REQUIRED)
target_link_libraries(kinetune_models PRIVATE hwy::hwy)
target_include_directories(kinetune_models PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The fuzzing build (scripts/fuzz: clang with ASan, UBSan and coverage) parses configs and never
# runs the kernel; instrumented for every instruction set, clang took over 6 CPU-minutes on it
# (one instruction set: still over 2). There it is built plain, for one instruction set; the
# ASan and TSan builds (scripts/sanitize) instrument it whole and run its tests.
if(KINETUNE_FUZZ)
  set_source_files_properties(src/batch_rollout.cc PROPERTIES
    COMPILE_DEFINITIONS HWY_COMPILE_ONLY_STATIC=1 COMPILE_OPTIONS -fno-sanitize=all)
endif()
# Lets GCC turn the clamps of the exp kernel into vector selects; IEEE results are unchanged
# (no trap is ever enabled), only the assumption that comparisons may trap is dropped.
set_source_files_properties(src/vector_sigmoid.cc src/mlp_forward.cc PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

# The continuous-time integrator "cvode" (SUNDIALS CVODE/CVODES). SUNDIALS stays a private
# dependency (the header hides it behind a pimpl); the compile definition is public because
# integrator_registry.h, compiled in every consumer, lists "cvode" only when it is built.
if(KINETUNE_WITH_CVODE)
  target_sources(kinetune_models PRIVATE src/cvode_integrator.cc)
  # CVODES, not CVODE: the same solver plus forward sensitivities (the two libraries export the
  # same symbols and must never be linked together).
  target_link_libraries(kinetune_models PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared
                        SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared
                        SUNDIALS::sunnonlinsolfixedpoint_shared)
  target_compile_definitions(kinetune_models PUBLIC KINETUNE_WITH_CVODE)
endif()
