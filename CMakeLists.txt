cmake_minimum_required(VERSION 3.20)
project(atshift VERSION 0.1.0 LANGUAGES C CXX)

# atshift: modelling of planetary automatic transmissions and optimal gearshifts.
# Layers (each a folder under lib/atshift and a static library atshift::<layer>): cmake/Layers.cmake.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ATSHIFT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ATSHIFT_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(ATSHIFT_LDL_KKT "Factorise Ipopt's KKT systems with atshift's LDL' by default (ocp/ldl_kkt_solver.hpp) instead of MUMPS" OFF)
option(ATSHIFT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ATSHIFT_MPI "atshift map under mpirun/srun where CMake finds Open MPI (loaded at run time, apps/mpi_runtime.hpp)" ON)
option(ATSHIFT_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; ASan+UBSan; see scripts/fuzz.sh)" OFF)
option(ATSHIFT_WERROR "Treat compiler warnings as errors (scripts/test.sh turns it on: CI builds warning-free)" OFF)
# Debug checks: atshift's own contracts (sizes, data objects used with the model that made them;
# core/debug_check.hpp), and assert() and Eigen's size and index checks, which need NDEBUG
# undefined. On by default when a build tree is first configured as Debug (the option is cached
# then: a tree reconfigured to another type keeps its value); scripts/test.sh turns them on in
# the sanitizer build.
if(CMAKE_BUILD_TYPE STREQUAL "Debug")
  set(ATSHIFT_DEBUG_CHECKS_DEFAULT ON)
else()
  set(ATSHIFT_DEBUG_CHECKS_DEFAULT OFF)
endif()
option(ATSHIFT_DEBUG_CHECKS "Keep debug checks (ATSHIFT_DEBUG_CHECK, assert, Eigen's checks) on" ${ATSHIFT_DEBUG_CHECKS_DEFAULT})
if(ATSHIFT_DEBUG_CHECKS)
  add_compile_definitions(ATSHIFT_DEBUG_CHECKS)
  foreach(flags CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_MINSIZEREL)
    string(REGEX REPLACE "(^| )[-/]DNDEBUG( |$)" " " ${flags} "${${flags}}")
  endforeach()
endif()

if(ATSHIFT_LDL_KKT)
  add_compile_definitions(ATSHIFT_LDL_KKT)  # ocp::IpoptOptions::linear_solver
endif()
if(ATSHIFT_SANITIZE)
  # -g1 (after the build type's -g, so it wins): line tables for the sanitizers' stack traces, no
  # variable information. It compiles a third faster (shift_problem.cpp: 50 s against 74 s), and
  # the sanitizer build was the longest part of .ci/run.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(ATSHIFT_SANITIZED)  # ocp::IpoptOptions::mumps_mem_percent
endif()
if(ATSHIFT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ATSHIFT_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage instrumentation everywhere (the targets link libFuzzer's main with
  # -fsanitize=fuzzer); asserts stay on; -O1 keeps Eigen fast enough to fuzz.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ATSHIFT_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(CLI11 REQUIRED)
# Open MPI is optional: without it `atshift map` runs on one machine only. It is found here for
# its header and the path of libmpi, which the CLI loads at run time (not linked: see
# apps/mpi_runtime.hpp for the clash with sequential MUMPS's MPI stubs).
set(ATSHIFT_MPI_LIBRARY "")
if(ATSHIFT_MPI)
  find_package(MPI COMPONENTS C QUIET)
  if(MPI_C_FOUND)
    foreach(library ${MPI_C_LIBRARIES})
      if(library MATCHES "libmpi\\.so")
        get_filename_component(ATSHIFT_MPI_LIBRARY "${library}" REALPATH)
      endif()
    endforeach()
  endif()
  if(ATSHIFT_MPI_LIBRARY)
    find_program(ATSHIFT_MPIRUN NAMES mpirun mpiexec HINTS ${MPI_C_COMPILER_DIR})
    message(STATUS "atshift map: MPI from ${ATSHIFT_MPI_LIBRARY} (mpirun: ${ATSHIFT_MPIRUN})")
  else()
    message(STATUS "atshift map: no Open MPI found, map runs on one machine only")
  endif()
endif()
include(cmake/SuiteSparse.cmake)
include(cmake/Layers.cmake)
include(GNUInstallDirs)

add_subdirectory(lib)
add_subdirectory(apps)

if(ATSHIFT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ATSHIFT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(ATSHIFT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# Installation and find_package(atshift) support: every layer's library and the umbrella.
include(CMakePackageConfigHelpers)
install(TARGETS atshift ${ATSHIFT_LAYER_TARGETS} EXPORT atshiftTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Not the *_internal.hpp headers: they include private dependencies (Ipopt) that an installed
# consumer does not get.
install(DIRECTORY lib/atshift DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp"
        PATTERN "*_internal.hpp" EXCLUDE)
install(EXPORT atshiftTargets NAMESPACE atshift:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/atshift)
install(FILES cmake/SuiteSparse.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/atshift)
configure_package_config_file(cmake/atshiftConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/atshiftConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/atshift)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/atshiftConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/atshiftConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/atshiftConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/atshift)
