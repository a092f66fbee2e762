# kinetune::solvers_ipopt: the "ipopt" solver (and "cfa_abc_then_ipopt"). Ipopt stays a private
# dependency: only ipopt_solver.cc includes its headers.
add_library(kinetune_solvers_ipopt src/ipopt_solver.cc src/deterministic_blas.cc)
add_library(kinetune::solvers_ipopt ALIAS kinetune_solvers_ipopt)
set_target_properties(kinetune_solvers_ipopt PROPERTIES EXPORT_NAME solvers_ipopt)
target_include_directories(kinetune_solvers_ipopt PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_solvers_ipopt PUBLIC kinetune::solvers
                      PRIVATE PkgConfig::IPOPT ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:kinetune_warnings>)
# Self-registration from a static library: make every consumer's link pull the object file
# that registers the solvers.
target_link_options(kinetune_solvers_ipopt INTERFACE "LINKER:-u,kinetune_solvers_ipopt_registered")
