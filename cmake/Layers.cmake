# The library's layers and what each may include, in one place: the build makes one static
# library per layer (lib/CMakeLists.txt: atshift_<layer>, atshift::<layer>) linked PUBLIC to
# the layers listed here, and cmake/CheckLayers.cmake fails the build on an #include that the
# list does not allow. Included by both (and usable in script mode: only variables).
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
#   reporting     -> everything       reports and plots (the apps' layer; not in atshift::atshift)
# A layer never includes one of its own level or above that is not listed: formats (files)
# and optimization (solvers) are siblings, so neither can reach the other.

# In an order that lists every layer after the ones it may include.
set(ATSHIFT_LAYERS core numerics io gearbox powertrain simulation formats ocp optimization maps reporting)

set(ATSHIFT_LAYER_INCLUDES_core core)
set(ATSHIFT_LAYER_INCLUDES_numerics core numerics)
set(ATSHIFT_LAYER_INCLUDES_io core io)
set(ATSHIFT_LAYER_INCLUDES_gearbox core numerics gearbox)
set(ATSHIFT_LAYER_INCLUDES_powertrain core numerics gearbox powertrain)
set(ATSHIFT_LAYER_INCLUDES_simulation core numerics gearbox powertrain simulation)
set(ATSHIFT_LAYER_INCLUDES_formats core numerics io gearbox powertrain simulation formats)
set(ATSHIFT_LAYER_INCLUDES_ocp core numerics ocp)
set(ATSHIFT_LAYER_INCLUDES_optimization core numerics gearbox powertrain simulation ocp optimization)
set(ATSHIFT_LAYER_INCLUDES_maps core numerics io gearbox powertrain simulation ocp optimization maps)
set(ATSHIFT_LAYER_INCLUDES_reporting core numerics io gearbox powertrain simulation formats ocp optimization maps reporting)
