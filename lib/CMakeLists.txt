# One static library per layer (cmake/Layers.cmake): lib/atshift/<layer>/**.cpp -> atshift_<layer>,
# alias atshift::<layer>, linked PUBLIC to the layers it may include, so that a layer's link
# line shows what it may use, and PRIVATE to the third-party libraries only its sources use.
# atshift::atshift is the umbrella of every layer but reporting (reports and plots, which shells
# out to gnuplot: the library does not need it, the apps do; atshift::reporting).
# A file added under a layer's folder is picked up without an edit here (CONFIGURE_DEPENDS).

# Third-party libraries per layer: PUBLIC where the layer's headers include them.
set(ATSHIFT_PUBLIC_LIBRARIES_numerics Eigen3::Eigen)
set(ATSHIFT_PRIVATE_LIBRARIES_numerics SuiteSparse::ldl SuiteSparse::camd SuiteSparse::suitesparseconfig)
set(ATSHIFT_PUBLIC_LIBRARIES_io yaml-cpp)
set(ATSHIFT_PRIVATE_LIBRARIES_ocp PkgConfig::IPOPT SuiteSparse::ldl SuiteSparse::camd SuiteSparse::suitesparseconfig)

foreach(layer IN LISTS ATSHIFT_LAYERS)
  set(target atshift_${layer})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/atshift/${layer}/*.cpp)
  add_library(${target} STATIC ${sources})
  add_library(atshift::${layer} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  set(below ${ATSHIFT_LAYER_INCLUDES_${layer}})
  list(REMOVE_ITEM below ${layer})
  list(TRANSFORM below PREPEND atshift_)
  target_link_libraries(${target}
    PUBLIC ${below} ${ATSHIFT_PUBLIC_LIBRARIES_${layer}}
    PRIVATE ${ATSHIFT_PRIVATE_LIBRARIES_${layer}})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${layer})
  add_dependencies(${target} atshift_layer_check)
  list(APPEND ATSHIFT_LAYER_TARGETS ${target})
endforeach()
set(ATSHIFT_LAYER_TARGETS ${ATSHIFT_LAYER_TARGETS} PARENT_SCOPE)  # installed by the top level

add_library(atshift INTERFACE)
add_library(atshift::atshift ALIAS atshift)
set(umbrella ${ATSHIFT_LAYER_TARGETS})
list(REMOVE_ITEM umbrella atshift_reporting)
target_link_libraries(atshift INTERFACE ${umbrella})

# The layers are enforced before any layer compiles (cmake/CheckLayers.cmake): an include of a
# higher layer (the OCP layer including a gearbox header, say) fails the build. The check runs
# again whenever a source or header of the library changes; a folder under lib/atshift without
# a rule in cmake/Layers.cmake fails it too.
file(GLOB_RECURSE ATSHIFT_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/atshift/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/atshift/*.hpp)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/atshift -DSTAMP=${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake
  DEPENDS ${ATSHIFT_FILES} ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake ${PROJECT_SOURCE_DIR}/cmake/Layers.cmake
  COMMENT "Checking the library's layers (cmake/CheckLayers.cmake)"
  VERBATIM)
add_custom_target(atshift_layer_check DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/layer_check.stamp)
