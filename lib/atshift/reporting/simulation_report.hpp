#pragma once
// Writing simulation results for users (`atshift simulate`): the trajectory CSV of a
// SimulationResult (every sample: speeds, controls, element torques, slips and powers,
// converter, wheel and energy outputs) and its summary JSON (run description, phases,
// stick-slip events, energy account, jerk integral, dissipation, peak and locked torques).
// Every file is written to a temporary name and renamed (io/atomic_file.hpp). Nothing here
// knows about command-line options: the caller passes the values the summary records.

#include <string>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/powertrain/powertrain.hpp"
#include "atshift/simulation/control_history.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

/// Thrown by writeSimulationTrajectoryCsv when interruptRequested() is seen while it writes
/// (polled every 4096 rows); the temporary file is removed and `path` is left as it was.
struct SimulationWriteInterrupted {};

/// How the run was asked for, as the summary records it (the values as given, not derived).
struct SimulationRunDescription {
  std::string shift;          ///< the shift as named, e.g. "1-2"
  double speed_kmh = 0.0;     ///< vehicle speed of the initial point [km/h]
  double grade_percent = 0.0; ///< road grade [%]
  std::string integrator;     ///< "rk4" or "adaptive"
  double step = 0.0;          ///< RK4 step / adaptive initial step [s]
  double duration = 0.0;      ///< simulated time [s]
  std::string profile;        ///< the built-in profile ("upshift", "downshift-flare", ...); "" for a history file
  bool pedal_given = false;   ///< the run started from the quasi-steady point of `pedal`
  double pedal = 0.0;         ///< pedal position in [0, 1] (when pedal_given)
  bool pressure_commands = false;  ///< the history's element columns are pressure commands (docs/model.md §19)
};

/// <path> (CSV): one row per sample of `result`, columns t, phase, w_e, w_<body>..., x_flex,
/// w_w, u_f, u_<element> (the columns of `history`), T_/slip_/P_<element> (every element),
/// T_t, T_p, phi, T_w, a, da_dt, E_stored, u_f_applied (the rev limiter's fuel where it holds the
/// engine), rev_limited (0 or 1); numbers as "%.10g". Throws
/// SimulationWriteInterrupted on an interrupt (see above).
void writeSimulationTrajectoryCsv(const std::string& path, const Powertrain& powertrain, const ControlHistory& history,
                                  const SimulationResult& result);

/// <path> (JSON): the summary of a complete run of `shift` (result with at least one sample
/// and one phase): the run description (with `profile` and `pedal`, null when not used), friction law, steps, synchronisation and sync times
/// of the on-coming elements, final phase, phases, friction events, energy account and
/// balance residual, jerk integral (trapezoidal), per slipped element its dissipated and
/// negative dissipation, peak element torques, locked reactions against capacity, and the
/// elements whose capacity was exceeded.
void writeSimulationSummary(const std::string& path, const SimulationRunDescription& run, const Powertrain& powertrain,
                            const Shift& shift, const SimulationResult& result);

}  // namespace atshift
