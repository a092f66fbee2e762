# kinetune::solvers_pagmo: pagmo2's population methods as the pagmo_* solvers. pagmo stays a
# private dependency: only src/ includes its headers. Never add -march=native here (see
# src/pagmo_solver.cc): the Debian libpagmo is built without it.
# The adapter's objects, compiled once for the library and the plugin.
add_library(kinetune_solvers_pagmo_objects OBJECT
  src/pagmo_bridge.cc
  src/pagmo_options.cc
  src/pagmo_solver.cc)
set_target_properties(kinetune_solvers_pagmo_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(kinetune_solvers_pagmo_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(kinetune_solvers_pagmo_objects PUBLIC kinetune::solvers
                      PRIVATE Pagmo::pagmo kinetune_warnings)

add_library(kinetune_solvers_pagmo $<TARGET_OBJECTS:kinetune_solvers_pagmo_objects>)
add_library(kinetune::solvers_pagmo ALIAS kinetune_solvers_pagmo)
set_target_properties(kinetune_solvers_pagmo PROPERTIES EXPORT_NAME solvers_pagmo)
target_include_directories(kinetune_solvers_pagmo PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kinetune_solvers_pagmo PUBLIC kinetune::solvers
                      PRIVATE Pagmo::pagmo $<BUILD_INTERFACE:kinetune_warnings>)
# Self-registration from a static library: make every consumer's link pull the object file
# that registers the solvers.
target_link_options(kinetune_solvers_pagmo INTERFACE "LINKER:-u,kinetune_solvers_pagmo_registered")

# The same adapter as a plugin, which the CLI loads only when a pagmo solver is asked for
# (solvers::AddSolverPlugin): libpagmo's static initialisers take about 60 ms, which every
# kinetune command paid while the CLI linked it in. It registers into the program's own
# registry: the plugin holds the adapter only, and the kinetune::solvers it calls are the CLI's
# own, which the CLI exports (ENABLE_EXPORTS). A copy of kinetune::solvers in the plugin would
# define its globals twice (ASan reports that as an ODR violation).
add_library(kinetune_pagmo_plugin MODULE $<TARGET_OBJECTS:kinetune_solvers_pagmo_objects>)
target_link_libraries(kinetune_pagmo_plugin PRIVATE Pagmo::pagmo)
set_target_properties(kinetune_pagmo_plugin PROPERTIES PREFIX "" OUTPUT_NAME kinetune_pagmo
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS kinetune_pagmo_plugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/kinetune)
