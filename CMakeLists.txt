cmake_minimum_required(VERSION 3.20)
project(kinetune VERSION 0.1.0 DESCRIPTION "Kinematic neural controller design toolbox" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(CTest)  # defines BUILD_TESTING (ON by default)
include(GNUInstallDirs)  # before the rooms: their install rules use CMAKE_INSTALL_*DIR
option(KINETUNE_BUILD_EXAMPLES "Build the example design programs" ON)
option(KINETUNE_BUILD_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(KINETUNE_WERROR "Treat warnings as errors" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The continuous-time integrator (SUNDIALS CVODE) and the gradient-based solvers (Ceres,
# Ipopt) are optional components: the rest of the toolbox builds and works without them.
option(KINETUNE_WITH_CVODE "Build the CVODE integrator (SUNDIALS)" ON)
option(KINETUNE_WITH_CERES "Build the Ceres Solver adapter" ON)
option(KINETUNE_WITH_IPOPT "Build the Ipopt adapter" ON)
option(KINETUNE_WITH_PAGMO "Build the pagmo2 adapter (standard population methods)" ON)
if(KINETUNE_WITH_CVODE)
  find_package(SUNDIALS 6 CONFIG QUIET)
  if(NOT SUNDIALS_FOUND)
    message(STATUS "kinetune: SUNDIALS not found; the cvode integrator is not built")
    set(KINETUNE_WITH_CVODE OFF)
  endif()
endif()
if(KINETUNE_WITH_CERES)
  find_package(Ceres 2.1 QUIET)
  if(NOT Ceres_FOUND)
    message(STATUS "kinetune: Ceres not found; the ceres solver is not built")
    set(KINETUNE_WITH_CERES OFF)
  endif()
endif()
if(KINETUNE_WITH_IPOPT)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
  endif()
  if(NOT IPOPT_FOUND)
    message(STATUS "kinetune: Ipopt not found; the ipopt solver is not built")
    set(KINETUNE_WITH_IPOPT OFF)
  endif()
endif()
if(KINETUNE_WITH_PAGMO)
  find_package(Pagmo QUIET)
  if(NOT Pagmo_FOUND)
    message(STATUS "kinetune: pagmo not found; the pagmo_* solvers are not built")
    set(KINETUNE_WITH_PAGMO OFF)
  endif()
endif()
# The robot as a physics plant (toolbox/plant): Debian's libmujoco-dev (MuJoCo 2.2).
option(KINETUNE_WITH_MUJOCO "Build the MuJoCo physics plant (kinetune evaluate --plant)" ON)
if(KINETUNE_WITH_MUJOCO)
  find_package(mujoco QUIET)
  if(NOT mujoco_FOUND)
    message(STATUS "kinetune: MuJoCo not found; the physics plant (--plant) is not built")
    set(KINETUNE_WITH_MUJOCO OFF)
  else()
    # Debian's mujoco config names /usr/include/libqhull_r/, which only libqhull-dev installs,
    # and CMake refuses a missing include folder; MuJoCo's own headers do not need it.
    get_target_property(mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
    set(mujoco_existing_includes)
    foreach(dir IN LISTS mujoco_includes)
      if(EXISTS ${dir})
        list(APPEND mujoco_existing_includes ${dir})
      endif()
    endforeach()
    set_target_properties(mujoco::mujoco PROPERTIES
                          INTERFACE_INCLUDE_DIRECTORIES "${mujoco_existing_includes}")
  endif()
endif()
# Studies across machines: `mpirun -n P kinetune study STUDY` (OpenMPI from Debian).
option(KINETUNE_WITH_MPI "Spread studies over MPI ranks" ON)
if(KINETUNE_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "kinetune: MPI not found; studies run on threads only")
    set(KINETUNE_WITH_MPI OFF)
  endif()
endif()
message(STATUS "kinetune: cvode=${KINETUNE_WITH_CVODE} ceres=${KINETUNE_WITH_CERES} "
               "ipopt=${KINETUNE_WITH_IPOPT} pagmo=${KINETUNE_WITH_PAGMO} mpi=${KINETUNE_WITH_MPI} "
               "mujoco=${KINETUNE_WITH_MUJOCO}")

# Compile options of our own targets only, never of the consumers of the package: warnings,
# and no FMA contraction, so that a result does not depend on which instruction set the
# compiler or a run-time dispatch picked (bit-identical results are a promise of the toolbox).
add_library(kinetune_warnings INTERFACE)
target_compile_options(kinetune_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -ffp-contract=off $<$<BOOL:${KINETUNE_WERROR}>:-Werror>)

add_subdirectory(models)
add_subdirectory(solvers)
add_subdirectory(toolbox)
if(KINETUNE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The Python module (python/, pybind11 + NumPy); skipped with a message when they are missing.
option(KINETUNE_WITH_PYTHON "Build the kinetune Python module (pybind11, NumPy)" ON)
if(KINETUNE_WITH_PYTHON)
  add_subdirectory(python)
endif()
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
option(KINETUNE_BUILD_VALIDATION "Build the programs that reproduce the paper's results" ON)
if(KINETUNE_BUILD_VALIDATION AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/validation/CMakeLists.txt)
  add_subdirectory(validation)
endif()
if(KINETUNE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "kinetune: Google Benchmark not found; benchmarks are not built")
  endif()
endif()

# Package config so that another project can find_package(kinetune).
include(CMakePackageConfigHelpers)
get_property(toolbox_rooms GLOBAL PROPERTY KINETUNE_TOOLBOX_ROOMS)
install(TARGETS kinetune_models kinetune_solvers ${toolbox_rooms}
        EXPORT kinetuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(room models solvers toolbox/io toolbox/config toolbox/problem toolbox/design toolbox/study
             toolbox/export)
  install(DIRECTORY ${room}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN "*.in" EXCLUDE)
endforeach()
install(EXPORT kinetuneTargets NAMESPACE kinetune:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinetune)
configure_package_config_file(cmake/kinetuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/kinetuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinetune)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kinetuneConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinetuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/kinetuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/kinetune)
