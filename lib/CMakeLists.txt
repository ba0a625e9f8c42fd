# Two targets: atshift (every layer from core to optimization) and atshift_reporting (reports and
# plots, lib/atshift/reporting/, which shells out to gnuplot): the library does not need it, the
# apps do. The layers within atshift are enforced by the check below.
file(GLOB_RECURSE ATSHIFT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/atshift/*.cpp)
file(GLOB_RECURSE ATSHIFT_REPORTING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/atshift/reporting/*.cpp)
list(REMOVE_ITEM ATSHIFT_SOURCES ${ATSHIFT_REPORTING_SOURCES})
add_library(atshift ${ATSHIFT_SOURCES})
add_library(atshift::atshift ALIAS atshift)
target_include_directories(atshift PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(atshift PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(atshift
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp SuiteSparse::ldl SuiteSparse::camd SuiteSparse::cholmod SuiteSparse::suitesparseconfig
          PkgConfig::IPOPT)
set_target_properties(atshift PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(atshift_reporting ${ATSHIFT_REPORTING_SOURCES})
add_library(atshift::reporting ALIAS atshift_reporting)
target_compile_options(atshift_reporting PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(atshift_reporting PUBLIC atshift)
set_target_properties(atshift_reporting PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME reporting)

# The layers are enforced before the library compiles (cmake/CheckLayers.cmake): an include of a
# higher layer (the OCP layer including a gearbox header, say) fails the build. The check runs
# again whenever a source or header of the library changes.
file(GLOB_RECURSE ATSHIFT_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/atshift/*.hpp)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/atshift -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake
  DEPENDS ${ATSHIFT_SOURCES} ${ATSHIFT_HEADERS} ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake
  COMMENT "Checking the library's layers (cmake/CheckLayers.cmake)"
  VERBATIM)
add_custom_target(atshift_layer_check DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp)
add_dependencies(atshift atshift_layer_check)
add_dependencies(atshift_reporting atshift_layer_check)

