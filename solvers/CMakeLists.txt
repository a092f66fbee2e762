# kinetune::solvers: optimisation over a flat decision vector. Knows nothing of robots.
add_library(kinetune_solvers
  src/abc.cc
  src/benchmarks.cc
  src/bound_handling.cc
  src/cfa_abc.cc
  src/composite.cc
  src/firefly.cc
  src/gradient_check.cc
  src/local_solver.cc
  src/observers.cc
  src/option_table.cc
  src/problem.cc
  src/random.cc
  src/registry.cc
  src/solver.cc
  src/solver_context.cc
  src/summary.cc
  src/thread_pool.cc
)
add_library(kinetune::solvers ALIAS kinetune_solvers)
set_target_properties(kinetune_solvers PROPERTIES EXPORT_NAME solvers)
target_include_directories(kinetune_solvers PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_solvers PUBLIC Eigen3::Eigen Threads::Threads ${CMAKE_DL_LIBS}
                      PRIVATE $<BUILD_INTERFACE:kinetune_warnings>)
# Linked into solver plugins (AddSolverPlugin) as well as into programs.
set_target_properties(kinetune_solvers PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Optional gradient-based adapters, each its own library registering itself by name.
foreach(adapter ceres ipopt pagmo)
  string(TOUPPER ${adapter} adapter_upper)
  if(KINETUNE_WITH_${adapter_upper} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${adapter}/CMakeLists.txt)
    add_subdirectory(${adapter})
  endif()
endforeach()
