# kinetune::solvers_ceres: the "ceres" solver (and "cfa_abc_then_ceres"). Ceres stays a private
# dependency: only ceres_solver.cc includes its headers.
add_library(kinetune_solvers_ceres src/ceres_solver.cc)
add_library(kinetune::solvers_ceres ALIAS kinetune_solvers_ceres)
set_target_properties(kinetune_solvers_ceres PROPERTIES EXPORT_NAME solvers_ceres)
target_include_directories(kinetune_solvers_ceres PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_solvers_ceres PUBLIC kinetune::solvers
                      PRIVATE Ceres::ceres $<BUILD_INTERFACE:kinetune_warnings>)
# Self-registration from a static library: make every consumer's link pull the object file
# that registers the solvers.
target_link_options(kinetune_solvers_ceres INTERFACE "LINKER:-u,kinetune_solvers_ceres_registered")
