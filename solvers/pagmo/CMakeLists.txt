# kinetune::solvers_pagmo: pagmo2's population methods as the pagmo_* solvers. pagmo stays a
# private dependency: only src/ includes its headers. Never add -march=native here (see
# src/pagmo_solver.cc): the Debian libpagmo is built without it.
add_library(kinetune_solvers_pagmo
  src/pagmo_bridge.cc
  src/pagmo_options.cc
  src/pagmo_solver.cc)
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
