# One GoogleTest executable per library layer: tests/<layer>/test_*.cpp -> atshift_test_<layer>
# (and tests/cli/ for the program). Not tests/data, tests/support (shared helpers) nor tests/fuzz
# (libFuzzer targets, built with ATSHIFT_FUZZ from the top-level CMakeLists.txt).
find_package(GTest REQUIRED)
include(GoogleTest)

set(ATSHIFT_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(ATSHIFT_GEARBOX_DIR ${PROJECT_SOURCE_DIR}/gearboxes)

# Suites, per layer, that share one costly fixture and so run in one process (see below).
set(ATSHIFT_SHARED_FIXTURE_SUITES_optimization TwoStages StagedNineFive)

# What every test compiles with, identical for all of them: that is what lets one precompiled
# header serve every test executable. -Winvalid-pch makes a header that cannot be used a
# warning (an error under ATSHIFT_WERROR), so that different flags cannot slip in unnoticed.
add_library(atshift_test_settings INTERFACE)
target_compile_options(atshift_test_settings INTERFACE -Wall -Wextra -Wpedantic -Winvalid-pch)
target_include_directories(atshift_test_settings INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(atshift_test_settings INTERFACE atshift yaml-cpp GTest::gtest)
target_compile_definitions(atshift_test_settings INTERFACE
  ATSHIFT_TEST_DATA_DIR="${ATSHIFT_TEST_DATA_DIR}"
  ATSHIFT_GEARBOX_DIR="${ATSHIFT_GEARBOX_DIR}"
  ATSHIFT_CLI_PATH="$<TARGET_FILE:atshift_cli>")

# The shared helpers of tests/support, compiled once for every executable (an object library:
# the allocation counter's malloc and operator new must be linked even though nothing calls
# them by name). It owns the precompiled header that every test file uses, GoogleTest and
# Eigen, compiled once instead of once per executable, in both CI builds (docs/development.md
# has the build times).
file(GLOB ATSHIFT_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(atshift_test_support OBJECT ${ATSHIFT_TEST_SUPPORT_SOURCES})
target_link_libraries(atshift_test_support PUBLIC atshift_test_settings)
target_precompile_headers(atshift_test_support PRIVATE <gtest/gtest.h> <Eigen/Dense> <string> <vector>)

file(GLOB ATSHIFT_TEST_LAYERS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(layer ${ATSHIFT_TEST_LAYERS})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${layer} OR layer STREQUAL "data" OR layer STREQUAL "support"
     OR layer STREQUAL "fuzz")
    continue()
  endif()
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(NOT layer_sources)
    continue()
  endif()
  set(target atshift_test_${layer})
  add_executable(${target} ${layer_sources})
  target_link_libraries(${target} PRIVATE atshift_test_support atshift_test_settings GTest::gtest_main)
  if(layer IN_LIST ATSHIFT_LAYERS)
    target_link_libraries(${target} PRIVATE atshift_${layer})  # the layer under test (reporting is not in atshift)
  endif()
  target_precompile_headers(${target} REUSE_FROM atshift_test_support)
  add_dependencies(${target} atshift_cli)
  # A suite whose tests share one costly fixture (SetUpTestSuite) runs in one process: CTest
  # starts a process per test, and each would solve the fixture again (TwoStages: the 9-5 in two
  # stages, 8.7 s in Release and about a minute under the sanitizers, five times over).
  set(filter)
  if(DEFINED ATSHIFT_SHARED_FIXTURE_SUITES_${layer})
    set(excluded)
    foreach(suite ${ATSHIFT_SHARED_FIXTURE_SUITES_${layer}})
      list(APPEND excluded "${suite}.*")
      add_test(NAME ${suite}.EveryTestInOneProcess COMMAND ${target} --gtest_filter=${suite}.*)
      set_tests_properties(${suite}.EveryTestInOneProcess PROPERTIES TIMEOUT 600)
    endforeach()
    list(JOIN excluded ":" excluded)
    set(filter TEST_FILTER "-${excluded}")
  endif()
  gtest_discover_tests(${target} ${filter} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The build's layer check (cmake/CheckLayers.cmake) passes on the tree and fails on a copy of it
# with one seeded violation (the OCP layer including a gearbox header).
add_test(NAME LayerCheckRejectsAnUpwardInclude
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data/layer_check/check.sh ${PROJECT_SOURCE_DIR})

# No library file over 600 lines and no function over 120 (scripts/check_sizes.py), and the check
# bites: it finds the excess in a file made to exceed both.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME LibrarySizesWithinBounds COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_sizes.py
                                                 ${PROJECT_SOURCE_DIR}/lib)
  add_test(NAME LibrarySizeCheckFindsAnExcess
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data/size_check/check.sh ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR})
endif()

# atshift map under mpirun gives the table of one worker (where CMake found Open MPI and mpirun).
if(ATSHIFT_MPI_LIBRARY AND ATSHIFT_MPIRUN)
  add_test(NAME MapUnderMpirunGivesTheTableOfOneWorker
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi/check.sh $<TARGET_FILE:atshift_cli> ${ATSHIFT_MPIRUN}
                   ${ATSHIFT_GEARBOX_DIR}/a40g-hauler.yaml)
  set_tests_properties(MapUnderMpirunGivesTheTableOfOneWorker PROPERTIES TIMEOUT 900)
  if(ATSHIFT_SANITIZE)
    # Open MPI's own allocations live to the end of the process: not this code's leaks.
    set_tests_properties(MapUnderMpirunGivesTheTableOfOneWorker PROPERTIES ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# The library installs and works through find_package(atshift) (not in sanitizer builds: the
# consumer would link an instrumented library without the sanitizer runtime).
if(NOT ATSHIFT_SANITIZE)
  add_test(NAME InstallAndFindPackage
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data/install_consumer/check.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(InstallAndFindPackage PROPERTIES TIMEOUT 300)
endif()
