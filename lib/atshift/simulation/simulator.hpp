#pragma once
// Simulation of the powertrain for a given control history (docs/model.md §13), phase by phase.
//
// A phase (SimulationPhase) is a time segment with one set of locked elements; the others of
// the setup slip and carry torques. In each phase the simulation integrates the dynamics of
// that locked set (PowertrainDynamics), dx/dt = f(x, u), with
//   * a fixed-step classical Runge–Kutta method (RK4), or
//   * an adaptive, error-controlled Dormand–Prince 5(4) method (to check RK4 and for tight
//     energy balances),
// and moves from phase to phase at events located by bisection on the step, from the same
// body speeds (no speed jump: a locking element's slip is zero there, an unlocking one's
// starts at zero).
//
// Friction law (SimulationOptions::friction)
// ------------------------------------------
// Sign convention (docs/model.md §1): an element carries tau on its first body and −tau on its
// second, so the power it puts into the bodies is tau·slip with slip = w_first − w_second
// (w_body for a brake), and it dissipates P = −tau·slip. Friction must have P >= 0. The
// holding torque `hold` of a locked element is its reaction torque in the dynamics with it
// locked: applied as tau, it would keep the slip's rate at zero, and a smaller magnitude lets
// the slip run in the direction −sign(hold).
//
// FrictionLaw::Coulomb (the default) is a stick-slip law in the manner of Karnopp (1985).
// The elements of the setup fall into three classes:
//   * always locked: `SimulationSetup::locked` (engaged in both gears of a shift). Never
//     released; their peak reaction is compared with their file capacity
//     (SimulationResult::capacity_exceeded).
//   * controlled: slipping elements with a history column. The column gives the element's
//     instantaneous capacity C(t) = |history(t)|, the clamping force the controller
//     commands; its sign is ignored (the direction of a friction torque is not a control).
//   * open: slipping elements without a column: C = 0, they never carry torque.
// A controlled element is either
//   slipping:  tau = −sigma·C(t), sigma = ±1 its slip direction, so P = sigma·slip·C >= 0:
//              negative dissipation is impossible by construction;
//   stuck:     locked in the phase; it transmits its holding torque, |hold| <= C(t).
// Events:
//   stick      the slip of a slipping element reaches zero (the crossing of sigma·slip
//              through zero, located by bisection). In the dynamics with it locked, if
//              |hold| <= C·(1 + eps) + eps·capacity it sticks; otherwise it slips on
//              through zero with sigma reversed, so its torque reverses with the slip (a
//              `reversal` event).
//   breakaway  a stuck element's |hold| exceeds C·(1 + eps) + eps·capacity (located by
//              bisection): it unlocks and slips with tau = sign(hold)·C, sigma = −sign(hold).
//              sigma is stored at this instant, while the slip is still exactly zero.
// Start: a controlled element with zero slip (|slip| <= 1e-10 of the largest body speed)
// starts stuck when its holding torque fits C(0) (the off-going element of a steady gear);
// otherwise it breaks away at t = 0 (an event; with several, the one with the largest excess
// first, then the others are tested again in the phase that leaves). Elements with nonzero
// slip start slipping with sigma = sign(slip).
//
// What Karnopp means here: his model treats a friction contact as stuck while its relative
// velocity is within a small dead band and gives it there the force that keeps it stuck (the
// sum of the other forces on it), saturated at the static limit; outside the band it is
// Coulomb friction. In a multibody gearbox "the force that keeps it stuck" is the reaction
// torque of the element in the dynamics with it locked, which PowertrainDynamics already
// computes, so here the band is replaced by exact switching: a stuck element is a kinematic
// constraint (its slip is exactly zero, it does not creep) and a slipping one is Coulomb,
// with the switching times found by bisection. That keeps the integration non-stiff (no
// steep friction curve through zero slip, no tiny steps), and keeps the stick/slip state of
// every element explicit in the result.
//
// Tolerance and chattering: eps = SimulationOptions::stick_tolerance (relative, default
// 1e-9) widens the stick test by a band far below any physical torque (1.2e-5 N·m on a
// 12000 N·m brake). Without it an element released from the steady state of a gear, whose
// C(0) is its holding torque, would stick or break away at t = 0 by round-off. The same
// threshold decides stick and breakaway, so a stick never triggers a breakaway at once; and
// at a breakaway |hold| − C = eps·(C + capacity) > 0, so the slip leaves zero in the
// direction sigma instead of crossing back at once. A run with more than
// `max_events_per_step` events within one step length (`step`) throws std::runtime_error
// naming the elements and the time (an event loop, or chattering the step cannot resolve).
//
// Samples around an event: one at the last point of the bisection short of it (where the
// law holds exactly: sigma·slip >= 0, |hold| within the threshold) and one at the event's
// time after everything it entails; a phase that an immediate breakaway ends at the same
// instant is listed in `phases` but has no sample. So at every sample a stuck element's
// |reaction| is within C·(1 + eps) + eps·capacity and a slipping one's torque opposes its
// slip, also when a zero-order-hold history jumps.
//
// Stick-slip may return to the same locked sets many times. Each set's reduced gearbox is
// reduced and factorised once and cached in the GearboxModel (gearbox_model.hpp), shared by
// every run; within a run the simulator keeps one PowertrainDynamics per locked set it enters.
//
// Pressure control (ControlHistory::pressure_commands, docs/model.md §19)
// ------------------------------------------------------------------------
// The history's element columns are pressure commands c(t) [bar] to the elements' actuators
// (ClutchActuatorModel, powertrain/components/clutch_actuator.hpp), under the Coulomb law only.
// Each controlled element's pressure p is a state, integrated with the rest,
//     dp/dt = (c − p) / tau_p,          p(0) = SimulationSetup::pressures[e],
// and C(t) above is no longer the column but the actuator's capacity at that pressure: a
// slipping element transmits tau = −sigma·C(p, |slip|) (mu at its slip speed), a stuck one holds
// while |hold| <= C(p, 0) (the static coefficient), with the same stick, breakaway and reversal
// events. Before SimulationSetup::fill_until[e] the element fills: its piston strokes, its plates
// do not touch and C = 0 whatever its pressure (the optimiser's fill phase; a step never
// straddles the end of a fill). The positive part's width is SimulationOptions::
// actuator_width_fraction, the optimiser's default unless it is changed to replay a solve at
// another width. The element's slip speed must stay within its friction table (a
// std::domain_error otherwise, like any table). There is no engage_at_sync under pressure control.
//
// FrictionLaw::Prescribed keeps the torques of the history as given, sign included, for
// every slipping element; only the `lock_on_sync` elements lock, when their slip changes
// sign, and never unlock. This replays an optimiser's controls as they are: its negative
// dissipation (SimulationResult::element_negative_dissipation, negativeDissipation()) shows
// whether they would use an element as a motor.
//
// Engagement at synchronisation (SimulationSetup::engage_at_sync, the built-in downshift
// profile's, shift_profile.hpp): a sync-triggered control. Such an element's history column
// applies until the first instant its slip reaches zero (located by the same bisection as any
// crossing); from that instant on the column reads the engagement's `torque` instead, under
// either law. Under Coulomb the element is then tested for sticking with C = |torque| (the
// element engages with its capacity at synchronisation) and follows the law from there on;
// under Prescribed it locks there anyway (it is a lock_on_sync element) and never unlocks.
// The samples' `controls` are the columns as applied, the engagement's value included, so a
// sample's element torque is always consistent with its control. An element that starts at
// zero slip is engaged from t = 0.
//
// Energy account: alongside the state, the energy flows are integrated as quadratures, so that
//   W_engine − (W_friction + W_converter + W_elements + W_damping + W_road) = ΔE_stored
// can be checked: W_engine = ∫T_i·w_e, friction ∫T_fr·w_e, converter ∫(T_p·w_e − T_t·w_t),
// elements ∫Σ−tau·slip, shaft damping ∫c·(w_out/gamma_fd − w_w)², road ∫T_load·w_w; and per
// element ∫−tau·slip and ∫min(0, −tau·slip). Table lookups are checked (TableBounds::Check):
// leaving a table is an error, reported as a std::domain_error naming the table and the time.
//
// Rev limiter (docs/model.md §13): the engine's governor at the top of its speed range. A real
// engine cuts fuel at its limit speed and so never runs past it under its own power; here the
// limiter is ideal (isochronous): when w_e reaches w_max (an event located by bisection, like a
// stick) the fuel applied becomes the one that holds dw_e/dt = 0,
//     u_f = (T_fr(w_max) + T_p(w_max, w_t)) / (dT_i/du_f),
// clamped to [0, the history's fuel], so the engine turns at exactly w_max (the average of a real
// limiter's cut-and-resume about it). It lets go when that fuel would exceed the command (the
// load pulls the engine below its limit) and the run stops with a std::domain_error when it
// would fall below zero: the driveline drives the engine past its limit with the fuel cut off
// (an over-rev no governor prevents). The samples hold the fuel as applied (`fuel`) beside the
// history's (`controls`), and SimulationResult::rev_limited lists the intervals at the limit.
// The energy account integrates the applied fuel's work. The replays of an optimiser's solutions
// turn it off (SimulationOptions::rev_limiter): they show what the controls do as they are.
//
// Tables' ends: the simulation never extrapolates a table. The engine's speed is held below
// w_max by the limiter (the full-load table covers the speed range, checked on load); below the
// table's start the engine has stalled, and that query, like one outside the converter's or a
// friction table, ends the run with a std::domain_error naming the table, the query, its range
// and the time. The stage points of the one step in which the engine reaches its limit may lie
// just past w_max before the event is located: the full-load curve (an output the simulation does
// not use) is read from its end cubic there.
//
// Interruption (core/interrupt.hpp): with `stop_on_interrupt`, the loop polls
// interruptRequested() before every step; when it is set, the run stops there and the result
// says so (`interrupted`, `interrupted_at`): its samples cover [0, interrupted_at] only, and
// callers must not present it as a complete run.
//
// The integration step allocates nothing; each recorded sample allocates its vectors, and an
// event may build a PowertrainDynamics (once per locked set and run).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "atshift/simulation/control_history.hpp"
#include "atshift/powertrain/components/clutch_actuator.hpp"
#include "atshift/powertrain/powertrain.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

enum class Integrator { RK4, Adaptive };

enum class FrictionLaw {
  Coulomb,     ///< stick-slip: C(t) = |history|, the torque opposes the slip (see above)
  Prescribed,  ///< the history's torques as given, sign included; lock_on_sync locks at sync
};
const char* toString(FrictionLaw law);  ///< "coulomb", "prescribed"

struct SimulationOptions {
  Integrator integrator = Integrator::RK4;
  double step = 1e-4;          ///< RK4 step; the adaptive method's initial step [s]
  double duration = 1.0;       ///< [s]
  double relative_tolerance = 1e-9, absolute_tolerance = 1e-9;  ///< adaptive only
  /// Adaptive only: the energy quadratures' error control (relative, and absolute in J).
  double quadrature_relative_tolerance = 1e-8, quadrature_absolute_tolerance = 1e-7;
  double max_step = 1e-3;      ///< adaptive only [s]
  double grade_percent = 0.0;
  bool stop_on_interrupt = true;  ///< poll interruptRequested() before every step
  FrictionLaw friction = FrictionLaw::Coulomb;
  /// Coulomb: an element sticks / stays stuck while |hold| <= C·(1 + tol) + tol·capacity.
  double stick_tolerance = 1e-9;
  /// Coulomb: more events than this within one `step` is an error (std::runtime_error).
  int max_events_per_step = 8;
  /// Pressure control: the width of the actuators' smooth positive part (clutch_actuator.hpp).
  double actuator_width_fraction = ClutchActuatorModel::kDefaultWidthFraction;
  /// The engine's rev limiter (see "Rev limiter" above). Off: the history's fuel is applied at
  /// any speed, for a replay of an optimiser's controls as they are.
  bool rev_limiter = true;
};

struct EnergyAccount {
  double engine = 0.0, friction = 0.0, converter = 0.0, elements = 0.0, damping = 0.0, road = 0.0;  ///< [J]
  double losses() const { return friction + converter + elements + damping + road; }
};

/// One recorded instant, in quantities that do not depend on the phase.
struct SimulationSample {
  double t = 0.0;
  int phase = 0;                    ///< index into SimulationResult::phases
  double engine_speed = 0.0, torsion = 0.0, wheel_speed = 0.0;
  Eigen::VectorXd body_speeds;      ///< every body
  Eigen::VectorXd controls;         ///< the history's columns at t (as given; an engage_at_sync column as applied)
  double fuel = 0.0;                ///< u_f applied: the history's, or the rev limiter's while it holds [mg]
  bool rev_limited = false;         ///< the rev limiter holds the engine at its speed limit
  Eigen::VectorXd element_torques;  ///< every element: reaction if locked, applied torque if slipping, else 0
  Eigen::VectorXd element_slips;    ///< every element: w_first − w_second (w_body for a brake)
  Eigen::VectorXd element_power;    ///< every element: dissipated power −tau·slip
  /// Every element: the capacity C(t) a controlled element has at t (under pressure control its
  /// C(p, |slip|) slipping, C(p, 0) stuck, 0 while it fills), a locked one its file capacity, 0 else.
  Eigen::VectorXd element_capacities;
  Eigen::VectorXd pressures;        ///< pressure control: every element's pressure [bar] (NaN untracked); else empty
  double turbine_torque = 0.0, pump_torque = 0.0, phi = 0.0, wheel_torque = 0.0;
  double acceleration = 0.0, jerk = 0.0;  ///< a = dw_w/dt and da/dt
  double stored_energy = 0.0;
  EnergyAccount energy;             ///< integrated since t = 0
};

struct SimulationPhase {
  std::vector<int> locked, slipping;
  double start_time = 0.0;
  std::string label;
};

enum class FrictionEventKind {
  Stick,      ///< the slip reached zero and the holding torque fits: the element locks
  Breakaway,  ///< the holding torque exceeded the capacity: the element unlocks
  Reversal,   ///< the slip reached zero, the holding torque does not fit: slips on, torque reversed
};
const char* toString(FrictionEventKind kind);  ///< "stick", "breakaway", "reversal"

struct FrictionEvent {
  int element = -1;
  FrictionEventKind kind = FrictionEventKind::Stick;
  double t = 0.0;
  double holding_torque = 0.0;  ///< the element's reaction in the dynamics with it locked, at t [N·m]
  double capacity = 0.0;        ///< C(t) = |history| (Prescribed: the history torque) [N·m]
};

struct SimulationResult {
  FrictionLaw friction = FrictionLaw::Coulomb;
  std::vector<SimulationPhase> phases;
  std::vector<SimulationSample> samples;
  std::vector<FrictionEvent> events;  ///< in time order; a Prescribed sync is a stick
  /// Per lock_on_sync element: the start of the stuck interval that lasts to the end of the
  /// run (NaN if it is slipping at the end); Prescribed: the sync time.
  std::vector<double> sync_times;
  bool synchronised = false;        ///< every lock_on_sync element is locked at the end
  bool interrupted = false;         ///< stopped early by interruptRequested()
  double interrupted_at = 0.0;      ///< time reached when interrupted [s]
  int steps = 0, rejected_steps = 0;
  int dynamics_built = 0;           ///< PowertrainDynamics built: one per distinct locked set of the run (kept)
  /// Per element (every element of the gearbox), integrated with the state to the last sample:
  Eigen::VectorXd element_dissipation;           ///< ∫ −tau·slip dt [J]
  Eigen::VectorXd element_negative_dissipation;  ///< ∫ min(0, −tau·slip) dt [J], <= 0
  Eigen::VectorXd peak_locked_torque;            ///< max |reaction| over the samples where locked [N·m]
  std::vector<int> capacity_exceeded;            ///< elements whose locked reaction exceeded their file capacity
  /// [start, end] of each interval in which the rev limiter held the engine at its speed limit [s].
  std::vector<std::array<double, 2>> rev_limited;
  /// W_engine − losses − ΔE_stored, and its size relative to the largest energy flow.
  double energyResidual() const;
  double energyResidualRelative() const;
};

/// A sync-triggered engagement (see above): from the first zero of the element's slip on, its
/// history column reads `torque` (Coulomb: the capacity |torque|).
struct SyncEngagement {
  int element = -1;
  double torque = 0.0;  ///< [N·m], finite
};

struct SimulationSetup {
  std::vector<int> locked;        ///< held from the start (and, under Coulomb, throughout)
  std::vector<int> slipping;      ///< the others that act: torques (capacities) from the history
  std::vector<int> lock_on_sync;  ///< subset of slipping: the on-coming elements (sync times)
  /// Subset of lock_on_sync, each with a history column and at most once: engaged at their sync.
  std::vector<SyncEngagement> engage_at_sync;
  double engine_speed = 0.0;
  Eigen::VectorXd body_speeds;    ///< consistent with `locked`
  double torsion = 0.0, wheel_speed = 0.0;
  /// Pressure control only (ControlHistory::pressure_commands): per element, its pressure at
  /// t = 0 [bar] (read for the elements with a history column, each within [0, p_max]) ...
  Eigen::VectorXd pressures;
  /// ... and the time until which it fills [s] (empty: none fills).
  std::vector<double> fill_until;
};

/// Throws std::invalid_argument for bad options or an inconsistent setup, std::domain_error
/// when a table is left or the driveline over-revs the engine, std::runtime_error when the adaptive step underflows, when the events
/// exceed max_events_per_step, or when sticking an element would lock the gearbox.
SimulationResult simulate(const Powertrain& powertrain, const SimulationSetup& setup,
                          const ControlHistory& controls, const SimulationOptions& options);

/// Per element (every element of the gearbox), ∫ min(0, −tau·slip) dt over the run [J], <= 0:
/// the energy an element put into the drivetrain as a motor. Zero to round-off under
/// FrictionLaw::Coulomb; under Prescribed it says whether (and where) a control history, such
/// as an optimiser's, asks an element to motor.
Eigen::VectorXd negativeDissipation(const SimulationResult& result);

}  // namespace atshift
