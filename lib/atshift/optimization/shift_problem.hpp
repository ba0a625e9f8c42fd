#pragma once
// The optimal-control problem of a shift's inertia phase (docs/model.md §14–§17, the paper's (26)),
// built for any direct shift of any powertrain file: up or down, adjacent or skip, at road load
// or with a pedal position, on any grade.
//
//   state   x = [w_e, q, x_flex, w_w] and controls u = [u_f, tau_off..., tau_on...] of the
//           shift's PowertrainDynamics (PowertrainDynamics::inShift)
//   road load (no pedal): both ends steady, the vehicle speed held (the paper's case)
//   x(0)    the steady operating point of the gear shifted from, mapped into the shift
//           dynamics' coordinates
//   x(t_f)  the steady operating point of the target gear at the same vehicle speed (its
//           on-coming slip is zero)
//   pedal p: the fuel demanded is p·fuel_max (capped at the full-load curve), the ends are
//           quasi-steady (docs/model.md §12):
//   x(0)    the quasi-steady point of the gear shifted from at the scenario speed
//   x(t_f)  a quasi-steady point of the target gear at whatever speed the vehicle has then:
//           final conditions on x(t_f) (quasi_steady_end.hpp), the end speed free; in a
//           power-off shift, up or down (a demand below the engine's friction), without the
//           engine's row, the engine settling through the converter after the shift (engineEnd())
//   ends    nothing on the first and last interval's controls: the end states are steady
//           under their holding controls, applied before t = 0 and after t_f, and the controls
//           may jump at both ends (docs/model.md §15; stationarity rows there would idle the two end
//           intervals and inflate min T by N/(N−2))
//   loads   where the files give them (docs/model.md §15, "Load limits"): |T_w| <= the drive
//           shaft's limit along every RK4 step, |F_j| <= each gearset's tooth-force limit at both
//           ends of every interval (powertrain_limits.hpp); a limit that the start or the end point
//           already exceeds is rejected (LoadLimitBelowEnd) when the problem is made
//   bounds  u_f in [0, fuel_max]; |tau| <= capacity; engine speed in its range
//   path    T_i − T_fr <= T_e,max(w_e); phi in the converter table; |reaction| <= capacity of
//           every locked element; dissipation in known slip directions on every interval:
//               sigma·slip >= 0  and  sigma·tau <= 0  (simple bounds)
//           with sigma the sign of the on-coming slip at the start and of the off-going slip in
//           the target gear, so that tau·slip <= 0 wherever they hold. The state-only ones (phi,
//           the slips) hold at every RK4 step, not only at the nodes (multiple_shooting.hpp).
//           There is no exception at the ends: an off-going element's holding torque in the
//           first interval, or an on-coming element's in the last one, would have the sign of
//           a motor while its slip is not zero.
//   duration  the problem's own time scale T_s (timeScale(): the inertia phase closed at full
//           on-coming capacity, or the engine's way to its target speed, whichever is longer)
//           sets the initial guess and the bounds [T_s/kDurationRange, T_s·kDurationRange]; a
//           solution on either bound is reported as such, not as an optimum.
//   step    the RK4 step must resolve the fastest mode of the dynamics, |lambda|max of df/dx at the
//           two ends (the drive shaft's, typically): h·|lambda|max <= kSafeStepTimesRate, well
//           inside RK4's stability limit of 2.8 (docs/model.md §17), and small enough that the mode
//           keeps its amplitude over the whole duration. On an oscillation, RK4's step
//           multiplies the amplitude by |R(i·theta)| = sqrt(1 − theta^6/72 + theta^8/576),
//           theta = h·|lambda|, a loss of about theta^6/144 per step; over t·|lambda| radians
//           (t·|lambda|/theta steps) that is t·|lambda|·theta^5/144 <= kModeAmplitudeError:
//               theta <= min(kSafeStepTimesRate, (144·kModeAmplitudeError / (t·|lambda|))^(1/5)).
//           The jerk integral goes with the amplitude squared: one step size for all durations
//           loses a long shift's mode and the jerk with it (the stiff shaft's case:
//           benchmarks/RESULTS.md, "Single solves behind the command-line defaults").
//   objectives  min-time: t_f; min-jerk: ∫(da/dt)² dt at a fixed t_f; zero-jerk: t_f with a = 0
//           at the interior nodes (the shortest shift without jerk); jerk-bounded min-time: t_f
//           with ∫(da/dt)² dt <= A_max (the ε-constraint form of the paper's trade-off, §3:
//           with A_max the front's jerk tolerance, the end of the front in one solve); jerk floor:
//           ∫(da/dt)² dt with t_f free in [duration, longest] (the lowest min-jerk value over the
//           duration, where no duration brings the jerk below the tolerance, docs/model.md §16).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/ocp/multi_phase_problem.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/ocp_problem.hpp"
#include "atshift/optimization/shift_type.hpp"
#include "atshift/optimization/quasi_steady_end.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/powertrain/powertrain.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

/// A load limit of the files (docs/model.md §15, "Load limits") below the load of the shift's own
/// start or end point: no shift could meet it. An InputError naming the file, the line and the
/// key, with both numbers; a map records it as the cell's status (`load_limit_below_end`).
class LoadLimitBelowEnd : public InputError {
 public:
  using InputError::InputError;
};

enum class ShiftObjective { MinTime, MinJerk, ZeroJerk, JerkBoundedMinTime, JerkFloor };
const char* toString(ShiftObjective objective);

class ShiftProblem {
 public:
  /// Throws NoSteadyOperatingPoint (operating_point.hpp) when either steady point does not
  /// exist, and DomainError when an element of the shift cannot slip.
  /// With `pedal` (in [0, 1]) the ends are quasi-steady points under the demanded fuel (the
  /// same exceptions when they do not exist); with the sync end (syncEnded) the settle phase
  /// ends at one.
  ShiftProblem(const Powertrain& powertrain, const Shift& shift, double speed_kmh, double grade_percent = 0.0,
               std::optional<double> pedal = std::nullopt);

  /// Keeps copies of what it uses (the dynamics keep the powertrain, which shares its gearbox
  /// model), so a problem may outlive the powertrain it was made from, and copying it is cheap.
  const Powertrain& powertrain() const { return model_->powertrain(); }
  const Shift& shift() const { return shift_; }
  const PowertrainDynamics& model() const { return *model_; }
  std::shared_ptr<const PowertrainDynamics> sharedModel() const { return model_; }
  const OperatingPoint& start() const { return start_; }
  /// The target gear's point at the scenario speed: the end with road load; with a pedal the
  /// reference end (the guess and the scales; the end speed is free).
  const OperatingPoint& end() const { return end_; }
  /// The pedal position, or empty for a road-load shift.
  const std::optional<double>& pedal() const { return pedal_; }
  /// The fuel the pedal demands [mg] (pedalFuel), or the steady fuel of the start at road load.
  double demandedFuel() const { return demanded_fuel_; }
  /// Power-on when the engine delivers torque at the start (T_i − T_fr > 0), power-off when it
  /// does not (no fuel or too little for its friction: coasting, engine braking; pedal 0
  /// always). (Not the turbine torque's sign: at a quasi-steady point the engine's own
  /// deceleration adds to it.)
  bool powerOn() const { return start_.indicated_torque - start_.friction_torque > 0.0; }
  /// Power-on or power-off (powerOn()), up or down by the ratios.
  ShiftType type() const { return shiftType(powerOn(), shift_.upshift()); }
  /// The same problem with the end fuel on `branch` (the optimiser's second try when the
  /// solution's end holds the other one, endFuelProblem). A problem never changes once built:
  /// its variants are copies (cheap: they share the dynamics).
  ShiftProblem withEndFuelBranch(EndFuel branch) const {
    ShiftProblem p = *this;
    p.end_fuel_ = branch;
    return p;
  }
  /// Which branch of the end fuel min(demand, full load) the final conditions use (pedal only):
  /// the one the reference end holds, or the one withEndFuelBranch chose.
  EndFuel endFuelBranch() const { return end_fuel_; }
  /// Whether the end puts the engine on its quasi-steady speed (AtPoint) or leaves it free
  /// (Free: a power-off shift, the engine settles through the converter after the shift;
  /// quasi_steady_end.hpp). AtPoint with road load, where the whole state is the steady point.
  EngineEnd engineEnd() const { return engine_end_; }
  /// Why the end state x does not hold under the branch chosen ("" when it does): the demand
  /// above the full-load curve at the end's engine speed, or the full-load fuel above the demand.
  /// Only the engine speed x[0] is read, so x may be in the shift's or the target gear's coordinates.
  std::string endFuelProblem(const Eigen::VectorXd& x_final) const;
  const Eigen::VectorXd& initialState() const { return x_initial_; }
  const Eigen::VectorXd& finalState() const { return x_final_; }
  /// Steady controls at the two ends: [u_f, tau...] holding each gear.
  const Eigen::VectorXd& initialControl() const { return u_initial_; }
  const Eigen::VectorXd& finalControl() const { return u_final_; }
  /// sigma per slipping element (model().slipping() order).
  const std::vector<double>& slipSigns() const { return sigma_; }
  /// The shift's own time scale [s] (see the header): the initial guess of the duration and
  /// the centre of its bounds.
  double timeScale() const { return time_scale_; }
  double durationLower() const { return time_scale_ / kDurationRange; }
  double durationUpper() const { return time_scale_ * kDurationRange; }
  /// |lambda|max of df/dx at the two ends [1/s].
  double fastestMode() const { return fastest_mode_; }
  /// The largest RK4 step that resolves the fastest mode over a phase of this duration [s]
  /// (the step rule of the header).
  double largestSafeStep(double duration) const;
  /// The longest duration that this many RK4 steps resolve [s]: the inverse of the step rule,
  /// t·|lambda| = min(steps·kSafeStepTimesRate, (steps^5·144·kModeAmplitudeError)^(1/6)).
  double longestResolvedDuration(int steps) const;
  /// The longest settle phase (--end sync, min T): kDurationRange time constants of the target
  /// gear's slowest decaying mode at its steady point, or durationUpper() if that is longer.
  double settleUpper() const { return settle_upper_; }
  /// Typical magnitude of each state of the inertia phase: its larger size at the two ends (1
  /// where both are zero).
  Eigen::VectorXd stateScale() const;
  static constexpr double kDurationRange = 20.0;
  /// h·|lambda|max at the largest safe step. RK4 is stable up to 2.79 (real) and 2.83
  /// (imaginary); at 1 it damps an undamped oscillation by 0.6 % per step and shifts its phase
  /// by 0.8 %, so a shaft mode keeps its shape over a shift.
  static constexpr double kSafeStepTimesRate = 1.0;
  /// The fastest mode's relative amplitude error over a phase (about twice that in its jerk).
  static constexpr double kModeAmplitudeError = 1e-2;
  double speedKmh() const { return speed_kmh_; }
  double gradePercent() const { return grade_percent_; }
  std::string label() const;

  /// The shift ended at synchronisation (`--end sync`): phase 0 the inertia phase of ocp()
  /// with a free end, joined at the switch by synchronisation() to phase 1, settlePhase(): the
  /// target gear locked for settleHorizon() seconds, to its steady point. `duration` fixes the
  /// synchronisation time for MinJerk; a min T minimises it.
  /// `settle` fixes the settle phase's duration for MinJerk (0: settleHorizon()).
  /// `settle_time_weight` is the settle duration's weight in min T: kSettleTieBreak for the sync
  /// end (min T minimises the synchronisation time), 1 for the steady end reached in two stages
  /// (min T minimises the time to the steady point, T_0 + T_1; docs/model.md §17).
  /// JerkBoundedMinTime bounds the inertia phase's jerk (the shift's, up to synchronisation)
  /// by `jerk_bound`; its settle phase is min T's.
  ocp::MultiPhaseProblem syncEnded(ShiftObjective objective, double duration, double longest,
                                   const ocp::MultipleShootingOptions& inertia,
                                   const ocp::MultipleShootingOptions& settle_options, double settle = 0.0,
                                   double settle_time_weight = kSettleTieBreak,
                                   double jerk_bound = ocp::kInfinity) const;
  /// The target gear locked, its reactions within capacity, fuel the control, ending at its
  /// steady point; MinJerk counts its jerk over a fixed `settle` (0: settleHorizon()); min T
  /// weighs its duration by `settle_time_weight` (syncEnded).
  ocp::OcpProblem settlePhase(ShiftObjective objective, double settle = 0.0,
                              double settle_time_weight = kSettleTieBreak) const;
  /// At the switch: every on-coming slip zero, and the target gear's state mapped from the
  /// inertia phase's (rows A·x_shift + B·x_gear = 0).
  ocp::LinearJunction synchronisation() const;
  /// The target gear's state of an inertia-phase state at synchronisation (its on-coming slips
  /// zero): x_gear = P·x, the map synchronisation() imposes.
  Eigen::VectorXd targetState(const Eigen::VectorXd& x) const { return to_target_ * x; }
  /// P of targetState (target-gear nx × the inertia phase's nx).
  const Eigen::MatrixXd& toTarget() const { return to_target_; }
  /// The settle phase's guess: at the target steady point throughout.
  ocp::GridTrajectory settleGuess(int intervals) const;
  /// How long the target gear is given to settle after synchronisation in min A [s]: fixed, so
  /// that min A compares shifts over the same horizon. When given (setSettleHorizon), as
  /// given; otherwise the optimiser uses the settle duration of the min T it starts from, and
  /// this default (the shift's time scale) only without one. In min T the settle phase is free
  /// within its bounds, weighted by kSettleTieBreak behind the synchronisation time.
  static constexpr double kSettleTieBreak = 1e-5;
  double settleHorizon() const { return settle_horizon_; }
  /// The same problem with the settle horizon given (`--settle`).
  ShiftProblem withSettleHorizon(double seconds) const {
    ShiftProblem p = *this;
    p.settle_horizon_ = seconds;
    p.settle_horizon_given_ = true;
    return p;
  }
  /// Whether the horizon was given (withSettleHorizon; a given horizon is used for min A as it is).
  bool settleHorizonGiven() const { return settle_horizon_given_; }
  /// The inertia phase's own time scale: each on-coming slip closed at full capacity [s].
  double syncScale() const { return sync_scale_; }
  const PowertrainDynamics& targetModel() const { return *target_model_; }
  /// Which load limits (loadLimits, where the files give them) ocp() and the settle phase carry
  /// as rows: per limit, the shaft's first and then each gearset's (loadLimitId), 1 to impose
  /// it; empty (the default): all of them. The optimizer imposes them lazily
  /// (ShiftSolver::solveOnce): first none, then those that solution breaks.
  ShiftProblem withLoadRows(std::vector<char> mask) const {
    ShiftProblem p = *this;
    p.load_rows_ = std::move(mask);
    return p;
  }
  const std::vector<char>& loadRows() const { return load_rows_; }
  /// The load limits of `model`'s outputs (at `offset` in h) that the mask imposes.
  std::vector<ocp::OutputBound> imposedLoadLimits(const PowertrainDynamics& model, int offset) const;
  /// 0 for the shaft torque's bound, 1 + j for gearset j's tooth force (a bound of loadLimits).
  static int loadLimitId(const PowertrainDynamics& model, int offset, const ocp::OutputBound& bound);

  /// Sets p's bounds for a phase of nx states and nu controls, the engine speed first in the state
  /// and the fuel first in the control (every layout of the shift's phases): the engine speed in
  /// its range, the fuel in [0, fuel_max] (fixed at the demand when the engine ends free), every
  /// other state free and every other control 0 (for the caller to set).
  void boundEngineAndFuel(ocp::OcpProblem& p, int nx, int nu) const;
  /// The OCP for an objective; `duration` fixes t_f for MinJerk (ignored otherwise);
  /// `longest` is a free duration's upper bound where the caller knows better than
  /// durationUpper(): a step limit of the integrator below it, or the duration of a shift
  /// already found feasible above it (ShiftOptimizer::minTime's homotopy). `jerk_bound` is
  /// JerkBoundedMinTime's A_max (> 0; ignored otherwise). JerkFloor's duration is free from
  /// `duration` to `longest`.
  ocp::OcpProblem ocp(ShiftObjective objective, double duration = 0.0, double longest = ocp::kInfinity,
                      double jerk_bound = ocp::kInfinity) const;
  /// The same with the slip directions free: each slipping element's torque within ±capacity,
  /// its slip of either sign, and friction kept as tau·slip <= 0 (its dissipated power >= 0, a
  /// path constraint at both ends of every interval). Not a shift this form can return (a slip
  /// that changes sign makes sigma wrong on part of the shift): the diagnosis of a shift whose
  /// optimum needs one (ShiftOptimizer::minTime, "not representable").
  ocp::OcpProblem ocpWithFreeSlipDirections(ShiftObjective objective, double duration = 0.0,
                                            double longest = ocp::kInfinity, double jerk_bound = ocp::kInfinity) const;
  /// States interpolated linearly between the end points, controls between the end controls.
  ocp::GridTrajectory linearGuess(int intervals, double t_final) const;
  /// A shift ended at synchronisation (`inertia`, then the target gear's `settle` phase) as one
  /// inertia phase of T_0 + T_1 on `intervals` equal intervals: the start that ocp()'s steady
  /// end gets from a sync-ended min T. A settle node's state is lifted into the shift's
  /// coordinates (its on-coming slips zero); its controls are the fuel, the off-going elements
  /// released and the on-coming ones at their holding torques (holdingTorques). States are
  /// linear in time between the nodes; an interval's controls are their mean over it.
  ocp::GridTrajectory joinedAtSynchronisation(const ocp::GridTrajectory& inertia, const ocp::GridTrajectory& settle,
                                              int intervals) const;
  /// The inertia phase's state of a target-gear state (the inverse of targetState on the states
  /// whose on-coming slips are zero).
  Eigen::VectorXd shiftState(const Eigen::VectorXd& x_gear) const;
  /// The controls with `fuel`, the off-going elements released and the on-coming ones holding
  /// their slips at zero rate at `x` (whose on-coming slips are zero): S·f(x, u) = 0 for S the
  /// on-coming slips' rows, which f's affinity in the element torques makes a linear system.
  Eigen::VectorXd holdingTorques(const Eigen::VectorXd& x, double fuel) const;

 private:
  Shift shift_;
  double speed_kmh_, grade_percent_;
  std::optional<double> pedal_;
  double demanded_fuel_ = 0.0;
  EndFuel end_fuel_ = EndFuel::Demand;
  EngineEnd engine_end_ = EngineEnd::AtPoint;
  Eigen::MatrixXd oncoming_slips_;  // rows on x: every on-coming slip
  Eigen::MatrixXd to_target_;       // x_gear = to_target_·x at synchronisation
  std::shared_ptr<const PowertrainDynamics> model_;
  OperatingPoint start_, end_;
  std::vector<char> load_rows_;
  Eigen::VectorXd x_initial_, x_final_, u_initial_, u_final_;
  std::vector<double> sigma_;
  std::shared_ptr<const PowertrainDynamics> target_model_;  // gear `to`, locked
  double time_scale_ = 0.0, fastest_mode_ = 0.0, settle_horizon_ = 0.0, settle_upper_ = 0.0;
  bool settle_horizon_given_ = false;
  double sync_scale_ = 0.0;
  double estimateTimeScale();
  /// Throws LoadLimitBelowEnd naming the file, line and key of a load limit that the start or end
  /// point already exceeds (both numbers in the message).
  void checkLoadLimitsAtEnds() const;
  /// A free end state under the final conditions of a quasi-steady point of the target gear
  /// (quasi_steady_end.hpp): `slips` and `to_gear` act on p's state.
  void endAtQuasiSteadyPoint(ocp::OcpProblem& p, const Eigen::MatrixXd& slips, const Eigen::MatrixXd& to_gear) const;
};

}  // namespace atshift
