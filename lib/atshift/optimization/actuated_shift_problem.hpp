#pragma once
// The optimal-control problem of a shift under pressure control (docs/model.md §19): the shift
// elements' hydraulic actuators (actuated_powertrain_dynamics.hpp) between the commands and the
// torques, and the shift split into the phases a real shift runs through, each an OCP phase of a
// MultiPhaseProblem (multi_phase_problem.hpp), joined at free switch times:
//
//   fill     gear g locked; the on-coming elements fill: their pressures stay at or below p_ret
//            and they carry no torque; the off-going elements hold within C(p, 0).
//            Fixed duration: the on-coming elements' longest fill time (absent when it is 0).
//            The fuel stays at the driver's demand: no engine intervention before the torque phase.
//   torque   gear g locked (the off-going elements still stuck); each on-coming element slips at
//            its friction torque −sigma·C(p, sigma·s) and takes over the load, the off-going
//            ones hold within C(p, 0). It ends when the off-going elements break away: each
//            one's holding torque rho reaches its capacity on the side its slip then opens,
//                rho + sigma_off·C_off(p_off, 0) = 0   (C + sigma·rho = 0),
//            which is a release (rho = 0) when its pressure is at the kiss point. Free duration.
//   inertia  the shift's held elements locked, off-going and on-coming elements slipping at their
//            friction torques, the slips in their known directions (docs/model.md §14). It ends
//            at the target gear's steady point (road load) or quasi-steady point (pedal), as the
//            torque-controlled problem's inertia phase does (ShiftProblem::ocp), and with the
//            target gear able to stay there: each on-coming element can hold its reaction in the
//            target gear, |rho_on| <= C_on(p_on, 0), and each off-going element is open, its
//            torque C_off(p_off, v) at most kReleasedTorque of its capacity. Free duration.
//
// State of every phase  [x of its PowertrainDynamics ; p_off... ; p_on...]
// Control               [u_f ; c_off... ; c_on...]   pressure commands in [0, p_max]
// At t = 0 the start's steady (or quasi-steady) point, the off-going elements at p_max (line
// pressure, as in the gear before the shift) and the on-coming ones vented (p = 0).
// Junctions: fill → torque, the state continues; torque → inertia, gear g's coordinates mapped
// into the shift's (every off-going slip is zero there), the pressures continue.
//
// The path constraints of every phase are those of the torque-controlled problem
// (powertrain_limits.hpp), with the actuated elements' holding margins instead of their constant
// capacities and their slips within their friction tables, all imposed along every RK4 step
// where they are functions of the state alone.
//
// What this form leaves out (docs/model.md §19): the fill runs before everything, also in a
// downshift, where a controller may release the off-going element while the on-coming one
// still fills; the on-coming elements of a multi-element swap fill together, for the longest
// fill time; elements held through the shift are at p_max and not modelled as actuators.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "atshift/ocp/multi_phase_problem.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/powertrain/actuated_powertrain_dynamics.hpp"

namespace atshift {

/// How long the free phases must be able to last [s]: each one's upper duration bound admits at
/// least its reach, its RK4 substeps raised above Grid::substeps where the grid's would not
/// resolve it (ActuatedShiftProblem::longestResolvedDuration). 0: the bound of the grid as given,
/// min(ShiftProblem::durationUpper(), longestResolvedDuration(N·M)). With a 1 ms pressure lag,
/// 4 substeps on the inertia phase's 50 intervals resolve 0.2 s, less than the torque-controlled
/// 1→2 itself lasts: the reach is what makes the bound follow the shift, not the grid.
struct ActuatedPhaseReach {
  double torque = 0.0;
  double inertia = 0.0;
};

class ActuatedShiftProblem {
 public:
  /// The largest torque an off-going element may carry at the end, as a fraction of its capacity:
  /// the steady end needs it open (the smooth positive part leaves ε²/(4(p_ret − p)) of contact
  /// pressure below the kiss point, clutch_actuator.hpp, so it is never exactly zero).
  static constexpr double kReleasedTorque = 1e-3;

  /// Intervals per phase (the fill phase's count is used only when it exists).
  struct Grid {
    int fill_intervals = 10;
    int torque_intervals = 20;
    int inertia_intervals = 50;
    int substeps = 4;  ///< RK4 steps per interval, raised per phase where a phase's reach needs more
  };

  using Reach = ActuatedPhaseReach;
  /// Substeps beyond which a reach is not bought: the bound then stays below it (and a solution on
  /// it is reported as at an artificial bound).
  static constexpr int kMaxSubsteps = 64;

  /// `shift` is the torque-controlled problem of the same shift, scenario and powertrain: its
  /// ends, slip signs, scales and limits are this problem's too. Throws std::invalid_argument
  /// when an off-going or on-coming element has no actuator.
  explicit ActuatedShiftProblem(ShiftProblem shift, double width_fraction = ClutchActuatorModel::kDefaultWidthFraction);

  const ShiftProblem& shiftProblem() const { return shift_; }
  double widthFraction() const { return width_fraction_; }  ///< of the actuators' smooth positive part
  bool hasFill() const { return fill_time_ > 0.0; }
  double fillTime() const { return fill_time_; }
  /// Phase indices in the MultiPhaseProblem (fillPhase() is −1 without a fill).
  int fillPhase() const { return hasFill() ? 0 : -1; }
  int torquePhase() const { return hasFill() ? 1 : 0; }
  int inertiaPhase() const { return torquePhase() + 1; }
  int phaseCount() const { return inertiaPhase() + 1; }
  /// The name of phase p: "fill", "torque" or "inertia".
  const char* phaseName(int p) const { return p == fillPhase() ? "fill" : p == torquePhase() ? "torque" : "inertia"; }
  /// The models of the phases, and of the target gear (the end's holding conditions).
  const ActuatedPowertrainDynamics& fillModel() const { return *fill_; }
  const ActuatedPowertrainDynamics& torqueModel() const { return *torque_; }
  const ActuatedPowertrainDynamics& inertiaModel() const { return *inertia_; }
  const ActuatedPowertrainDynamics& targetModel() const { return *target_; }
  /// The model of phase p (fillPhase(), torquePhase() or inertiaPhase()).
  const ActuatedPowertrainDynamics& phaseModel(int p) const {
    return p == fillPhase() ? *fill_ : p == torquePhase() ? *torque_ : *inertia_;
  }
  /// The channels' elements in state order: off-going, then on-coming.
  const std::vector<int>& elements() const { return elements_; }
  /// The fastest mode of the phases' dynamics [1/s]: the torque-controlled problem's, or the
  /// quickest pressure lag 1/tau_p if faster.
  double fastestMode() const { return fastest_mode_; }
  /// The longest phase this many RK4 steps resolve [s]: ShiftProblem's step rule for the
  /// powertrain's modes, and h <= kSafeStepTimesRate·tau_p for the pressure lags.
  double longestResolvedDuration(int steps) const;

  /// The target gear's state (targetModel()'s coordinates) of an inertia-phase state at the end.
  Eigen::VectorXd targetState(const Eigen::VectorXd& x_inertia) const;
  /// After the shift, the target gear as a controller holds it: the fuel of the end
  /// (ShiftProblem::finalControl), the on-coming elements commanded to line pressure p_max (held
  /// elements of the gear, as those held through the shift are), the off-going ones vented (0), in
  /// the channels' order: [u_f ; c_off... ; c_on...] (bar).
  Eigen::VectorXd settleCommands() const;
  /// How long the end is replayed in the target gear [s]: kSettleLags of the channels' slowest
  /// pressure lag, in which each pressure comes within e^-5 (0.7 %) of its settle command.
  double settleWindow() const;
  static constexpr double kSettleLags = 5.0;

  /// x(0) of the first phase: the start's (quasi-)steady state in gear g's coordinates, the
  /// off-going elements at p_max (line pressure), the on-coming ones vented (p = 0), in bar.
  Eigen::VectorXd initialState() const;
  /// Min T (the whole shift: fill + torque + inertia phase) on `grid`, the free phases able to
  /// last `reach`.
  ocp::MultiPhaseProblem minTime(const Grid& grid, const Reach& reach = {}) const;
  /// Min A (the paper's eq. 24): ∫ (da/dt)² over every phase, the whole shift lasting `duration`
  /// (MultiPhaseProblem's total-duration row) and the switch times free. Throws
  /// std::invalid_argument for a duration not above the fill time or beyond what the grid resolves.
  ocp::MultiPhaseProblem minJerk(double duration, const Grid& grid, const Reach& reach = {}) const;
  /// minJerk's phases without the total-duration row and without its checks: what evaluates the
  /// jerk integral of any point on `grid` (MultiPhaseShooting::integralObjective).
  ocp::MultiPhaseProblem jerkPhases(const Grid& grid, const Reach& reach = {}) const;
  /// The RK4 steps per interval of a free phase of `intervals` that must last `reach` [s]: the
  /// smallest M >= `substeps` with longestResolvedDuration(intervals·M) >= reach, at most
  /// kMaxSubsteps.
  int substepsFor(int intervals, int substeps, double reach) const;
  /// A start for minTime: the torque-controlled min T's inertia phase (`inertia`, on its own
  /// grid) with the pressures that give its torques, after a fill at the start and a torque
  /// phase of `torque_duration` in which the on-coming pressures rise to their values at the
  /// inertia phase's start and the off-going ones fall to breakaway.
  std::vector<ocp::GridTrajectory> guessFrom(const ocp::GridTrajectory& inertia, double torque_duration,
                                             const Grid& grid) const;

 private:
  ocp::OcpProblem phaseProblem(const std::shared_ptr<const ActuatedPowertrainDynamics>& model, bool filling) const;
  /// The phases, junctions and ends of the shift, each phase weighted by its duration (min T).
  ocp::MultiPhaseProblem shiftPhases(const Grid& grid, const Reach& reach) const;

  ShiftProblem shift_;
  double width_fraction_ = ClutchActuatorModel::kDefaultWidthFraction;
  double fill_time_ = 0.0;
  std::vector<int> elements_;
  std::vector<double> start_pressures_;  // per channel, at t = 0 [bar] (pressureControlSetup)
  int n_off_ = 0;
  std::shared_ptr<const ActuatedPowertrainDynamics> fill_, torque_, inertia_, target_;
  Eigen::MatrixXd gear_to_shift_;  // x_shift = P·x_gear(from) at the torque phase's end
  double fastest_mode_ = 0.0;
  double fastest_lag_ = 0.0;  // the shortest tau_p [s]
};

}  // namespace atshift
