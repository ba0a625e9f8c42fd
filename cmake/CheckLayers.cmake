# The library's layers, enforced: every #include "atshift/<layer>/..." in lib/atshift/<layer>/
# must name a layer below it (or itself). Run by the build before the library compiles
# (lib/CMakeLists.txt), so that a forbidden include fails the build, and by CTest on a seeded
# violation (tests/CMakeLists.txt) to show that it would.
#
#   cmake -DROOT=<dir with one folder per layer> [-DSTAMP=<file to touch on success>] -P CheckLayers.cmake
#
# The rules are in cmake/Layers.cmake (which also gives each layer its CMake target).
cmake_minimum_required(VERSION 3.20)
include(${CMAKE_CURRENT_LIST_DIR}/Layers.cmake)

if(NOT ROOT OR NOT IS_DIRECTORY "${ROOT}")
  message(FATAL_ERROR "CheckLayers: -DROOT=<lib/atshift> expected, got '${ROOT}'")
endif()
file(GLOB layers RELATIVE "${ROOT}" "${ROOT}/*")
set(errors "")
foreach(layer IN LISTS layers)
  if(NOT IS_DIRECTORY "${ROOT}/${layer}")
    continue()
  endif()
  if(NOT DEFINED ATSHIFT_LAYER_INCLUDES_${layer})
    list(APPEND errors "lib/atshift/${layer}/: a layer without a rule in cmake/Layers.cmake")
    continue()
  endif()
  file(GLOB_RECURSE files "${ROOT}/${layer}/*.hpp" "${ROOT}/${layer}/*.cpp")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"atshift/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^[^\"]*\"atshift/([A-Za-z0-9_]+)/.*$" "\\1" included "${line}")
      if(NOT included IN_LIST ATSHIFT_LAYER_INCLUDES_${layer})
        file(RELATIVE_PATH where "${ROOT}" "${file}")
        string(REPLACE ";" ", " may "${ATSHIFT_LAYER_INCLUDES_${layer}}")  # no ";" in a list item
        list(APPEND errors "lib/atshift/${where}: the ${layer} layer includes ${included} (${line}), but ${layer} may include only ${may}")
      endif()
    endforeach()
  endforeach()
endforeach()
if(errors)
  list(JOIN errors "\n  " text)
  message(FATAL_ERROR "layer violations:\n  ${text}")
endif()
if(STAMP)
  file(TOUCH "${STAMP}")
endif()
