include(GoogleTest)

# One test binary per room keeps link times short on small machines.
function(kinetune_add_test_binary name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE kinetune::toolbox GTest::gtest_main kinetune_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    KINETUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    KINETUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KINETUNE_CLI="$<TARGET_FILE:kinetune>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(models)
add_subdirectory(toolbox)
add_subdirectory(solvers)
# Rooms of optional components add their own test folders.
foreach(optional gradients cvode pagmo plant)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${optional}/CMakeLists.txt)
    add_subdirectory(${optional})
  endif()
endforeach()
# Fault injection (bad numbers, bad files, failing solvers, SIGINT) and replays of fuzz finds.
add_subdirectory(faults)
# The exported controller (`kinetune export`) compiled by gcc and clang and run in closed loop.
add_subdirectory(export)
# libFuzzer targets: scripts/fuzz builds them (clang) with -DKINETUNE_FUZZ=ON.
option(KINETUNE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(KINETUNE_FUZZ)
  add_subdirectory(fuzz)
endif()

# No source line over .clang-format's ColumnLimit (the tree is formatted by hand, file by file).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME format.LineLength
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/format/check_line_length.py
                   ${PROJECT_SOURCE_DIR})
else()
  # Enforced all the same: a build that cannot run the check says so as a failing test.
  add_test(NAME format.LineLength
           COMMAND ${CMAKE_COMMAND} -E echo "format.LineLength needs a Python 3 interpreter")
  set_tests_properties(format.LineLength PROPERTIES FAIL_REGULAR_EXPRESSION "needs a Python")
endif()

# find_package(kinetune) from another project, against an install of this build.
add_test(NAME package.FindPackageConsumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-check
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.cmake)
set_tests_properties(package.FindPackageConsumer PROPERTIES TIMEOUT 300)
