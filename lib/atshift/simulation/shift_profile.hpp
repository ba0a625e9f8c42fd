#pragma once
// Built-in control profiles for simulating an upshift from a steady operating point:
// the off-going elements hold their steady reaction torque until `release_at`, then ramp to
// zero over `release_time`; the on-coming elements ramp from zero at `release_at` to
// `oncoming_torque` over `ramp_time`, with the sign that opposes their initial slip (a
// friction element can only brake its slip); the fuel holds its steady value, or is cut to
// zero at `release_at`. Under FrictionLaw::Coulomb (simulator.hpp) the torques are the
// elements' capacities and only their magnitudes count: the off-going elements start stuck
// (their capacity is their holding torque) and break away once the release has brought it
// below what they must hold. The signs matter under FrictionLaw::Prescribed.

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/simulation/control_history.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/powertrain/powertrain.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

struct ShiftProfileOptions {
  double release_at = 0.0;       ///< [s]
  double release_time = 0.01;    ///< [s], > 0
  double oncoming_torque = 0.0;  ///< magnitude [N·m]; 0 means half the element's capacity
  double ramp_time = 0.05;       ///< [s], > 0
  bool cut_fuel = false;
};

/// The history (columns: u_f, off-going, on-coming) and the simulation setup of the shift.
/// Throws InputError (naming the option) for negative times or a torque above capacity.
ControlHistory shiftProfile(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                            const ShiftProfileOptions& options);
SimulationSetup shiftSetup(const Shift& shift, const OperatingPoint& start);

}  // namespace atshift
