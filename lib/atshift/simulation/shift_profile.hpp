#pragma once
// Built-in control profiles for simulating a shift from an operating point `start` (the steady
// point of the `from` gear, or a quasi-steady point with a pedal: the profiles read its fuel,
// body speeds and reaction torques, whichever it is). shiftProfileKind chooses the profile
// from the shift and the start (docs/model.md §13):
//
//   upshift (|ratio(to)| < |ratio(from)|), any fuel:
//     the off-going elements hold their start reaction torque until `release_at`, then ramp
//     to zero over `release_time`; the on-coming elements ramp from zero at `release_at` to
//     `oncoming_torque` over `ramp_time`, with the sign that opposes their initial slip (a
//     friction element can only brake its slip): they pull the input down to the new gear's
//     speed. The fuel holds its start value, or is cut to zero at `release_at`.
//   downshift-flare: a power-on single-swap downshift: the fuel held, the start fuel > 0 and
//   the engine driving the turbine, T_t > 0 (what power-on means in shift_problem.hpp too),
//   and able to flare: its indicated torque at the held fuel above its friction at the target
//   gear's input speed (ratio(to)·w_out), the least speed it must reach; one off-going and
//   one on-coming element (an inertia phase of 2 degrees of freedom):
//     the off-going element releases as in the upshift; the on-coming element stays open
//     (its column is zero) while the engine, under its held fuel, flares the input up to the
//     target gear's speed; at synchronisation (the first zero of the on-coming slip) it
//     engages with `oncoming_torque` (SimulationSetup::engage_at_sync, a sync-triggered
//     control, simulator.hpp). Under FrictionLaw::Coulomb that is its capacity from then on:
//     it sticks there when its holding torque in the target gear fits, and otherwise slips on
//     through zero (a reversal) and brakes the flare back. Under FrictionLaw::Prescribed it
//     locks at synchronisation like any lock_on_sync element: an ideal engagement, whose
//     locked reaction is checked against the element's file capacity instead. `ramp_time` is
//     not used: nothing is applied before the sync, and at the sync the element closes at once.
//   downshift-pull-up: every other downshift. Power off (the fuel cut, a zero start fuel, the
//   vehicle driving the engine, T_t <= 0, or too little fuel to overcome the engine's friction
//   at the target speed): the engine cannot flare, so the on-coming elements must pull the
//   input up. A power-on double swap (or any swap of more elements):
//   with every swapped element open the gearbox keeps internal degrees of freedom that nothing
//   steers, so the on-coming slips need not close (they may open further: docs/model.md §13).
//   Both take the upshift's columns: the on-coming friction torques, opposing
//   their slips, drive the input to the sync.
//
// Under FrictionLaw::Coulomb (simulator.hpp) the torques are the elements' capacities and
// only their magnitudes count: the off-going elements start stuck (their capacity is their
// holding torque) and break away once the release has brought it below what they must hold.
// The signs matter under FrictionLaw::Prescribed. The fuel is the start's (a quasi-steady
// point's is already capped at the full-load curve at the start's engine speed); the profile
// does not cap it again as the engine speeds up, so a full-load flare may run above the curve.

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
  double ramp_time = 0.05;       ///< [s], > 0 (not used by the downshift-flare profile)
  bool cut_fuel = false;
};

enum class ShiftProfileKind {
  Upshift,            ///< on-coming ramps, pulling the input down
  DownshiftFlare,     ///< power-on downshift: on-coming open, engine flares, engaged at sync
  DownshiftPullUp,    ///< power-off (or multi-swap) downshift: on-coming ramps, pulling the input up
};
const char* toString(ShiftProfileKind kind);  ///< "upshift", "downshift-flare", "downshift-pull-up"

/// The profile for `shift` from `start` (see above).
ShiftProfileKind shiftProfileKind(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                                  const ShiftProfileOptions& options);

/// The history (columns: u_f, off-going, on-coming) of the chosen profile.
/// Throws DomainError (naming the option) for negative times or a torque above capacity.
/// For downshift-flare the on-coming columns are zero throughout: their engagement is in the
/// setup (builtInShift), without which the run never synchronises.
ControlHistory shiftProfile(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                            const ShiftProfileOptions& options);
/// The simulation setup of the shift from `start` without sync-triggered engagements (for the
/// upshift and power-off profiles, and for a history of one's own).
SimulationSetup shiftSetup(const Shift& shift, const OperatingPoint& start);

/// shiftSetup under pressure control (simulator.hpp, "Pressure control"; the actuated shift
/// problem's start, docs/model.md §19): the off-going elements at p_max (line pressure, stuck in
/// gear `from`), the on-coming ones vented and filling for the longest of their fill times.
/// Throws std::invalid_argument naming an off-going or on-coming element without an actuator.
SimulationSetup pressureControlSetup(const Gearbox& gearbox, const Shift& shift, const OperatingPoint& start);

/// A built-in profile with everything it needs: its kind, its history, and its setup (with the
/// on-coming engagements at sync for downshift-flare).
struct BuiltInShift {
  ShiftProfileKind kind = ShiftProfileKind::Upshift;
  ControlHistory history;
  SimulationSetup setup;
};
BuiltInShift builtInShift(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                          const ShiftProfileOptions& options);

/// The upshift and downshift-pull-up profiles under pressure control (simulator.hpp, "Pressure
/// control"; docs/model.md §13), for a shift whose off-going and on-coming elements have
/// actuators, from pressureControlSetup's start. With t_f the end of the fill:
///   on-coming  the command at the kiss point p_ret through the fill, then from t_f a ramp over
///              `ramp_time` to the pressure whose static capacity is `oncoming_torque` (default
///              half the element's capacity), at most p_max;
///   off-going  the command at p_max until t_f + `release_at` (release_at counts from the fill's
///              end here), then a ramp to zero over `release_time`;
///   fuel       as in shiftProfile (held, or cut from the release).
/// The downshift-flare profile engages at synchronisation, which a history of pressure commands
/// cannot express: DomainError naming it, as for the options' own checks.
BuiltInShift builtInPressureShift(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                                  const ShiftProfileOptions& options);

}  // namespace atshift
