# The library's layers, enforced: every #include "atshift/<layer>/..." in lib/atshift/<layer>/
# must name a layer below it (or itself). Run by the build before the library compiles
# (lib/CMakeLists.txt), so that a forbidden include fails the build, and by CTest on a seeded
# violation (tests/CMakeLists.txt) to show that it would.
#
#   cmake -DROOT=<dir with one folder per layer> [-DSTAMP=<file to touch on success>] -P CheckLayers.cmake
#
#   core          -> nothing          errors, debug checks, interruption
#   numerics      -> core             sparse LDL', splines, derivative types, units, RK4
#   io            -> core             YAML and JSON primitives, atomic files
#   gearbox       -> core, numerics   topology, K and kappa, kinematics, reduced gearboxes
#   powertrain    -> + gearbox        components/ (engine, converter, driveline, vehicle)
#                                     and the powertrain's dynamics per locked set
#   simulation    -> + powertrain     the simulator, control histories, built-in profiles
#   formats       -> + io, simulation the gearbox and powertrain files, the control CSV
#   ocp           -> core, numerics   the optimal-control layer: it knows no gearbox
#   optimization  -> + ocp            the shift's optimal control problems and their solution
#   maps          -> + io             shift maps: grids of shifts, their chains and tables
#   reporting     -> everything       reports and plots (the apps' layer; a separate target)
# A layer never includes one of its own level or above that is not listed: formats (files)
# and optimization (solvers) are siblings, so neither can reach the other.
cmake_minimum_required(VERSION 3.20)

set(allowed_core core)
set(allowed_numerics core numerics)
set(allowed_io core io)
set(allowed_gearbox core numerics gearbox)
set(allowed_powertrain core numerics gearbox powertrain)
set(allowed_simulation core numerics gearbox powertrain simulation)
set(allowed_formats core numerics io gearbox powertrain simulation formats)
set(allowed_ocp core numerics ocp)
set(allowed_optimization core numerics gearbox powertrain simulation ocp optimization)
set(allowed_maps core numerics io gearbox powertrain simulation ocp optimization maps)
set(allowed_reporting core numerics io gearbox powertrain simulation formats ocp optimization maps reporting)

if(NOT ROOT OR NOT IS_DIRECTORY "${ROOT}")
  message(FATAL_ERROR "CheckLayers: -DROOT=<lib/atshift> expected, got '${ROOT}'")
endif()
file(GLOB layers RELATIVE "${ROOT}" "${ROOT}/*")
set(errors "")
foreach(layer IN LISTS layers)
  if(NOT IS_DIRECTORY "${ROOT}/${layer}")
    continue()
  endif()
  if(NOT DEFINED allowed_${layer})
    list(APPEND errors "lib/atshift/${layer}/: a layer without a rule in cmake/CheckLayers.cmake")
    continue()
  endif()
  file(GLOB_RECURSE files "${ROOT}/${layer}/*.hpp" "${ROOT}/${layer}/*.cpp")
  foreach(file IN LISTS files)
    file(STRINGS "${file}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*\"atshift/")
    foreach(line IN LISTS includes)
      string(REGEX REPLACE "^[^\"]*\"atshift/([A-Za-z0-9_]+)/.*$" "\\1" included "${line}")
      if(NOT included IN_LIST allowed_${layer})
        file(RELATIVE_PATH where "${ROOT}" "${file}")
        string(REPLACE ";" ", " may "${allowed_${layer}}")  # no ";" in a list item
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
