#pragma once
// One solved shift under either control (docs/library.md, "One shift, either control"): what
// solveShift (solve_shift.hpp) returns and what the reporting layer writes. Its figures are
// grouped as a reader looks for them:
//
//   timing      the shift's duration (what min T minimises), synchronisation, the steady point,
//               its phases on the shift's clock
//   metrics     the jerk integral, the energy each slipping element dissipates, the peak
//               reactions of the held elements, the driveline loads
//   replay      the independent re-simulation of the solution's controls (the friction check;
//               under pressure control the Coulomb law's lock and breakaway, and whether the end holds)
//   end         where the shift leaves the vehicle: its speed, and the engine against its
//               quasi-steady point in a pedal shift
//   statistics  what the solves cost (attempts, Ipopt iterations, wall and CPU time), the grid
//
// Each is computed once, in the library, when the result is made (torqueResult, pressureResult):
// a writer of the result only reads. The strategy's own solution (ShiftSolution under torque
// control, ActuatedShiftSolution under pressure control) stays in the result, for its trajectory
// and as the warm start of a neighbouring solve.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/shift_control.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/optimization/shift_solution.hpp"
#include "atshift/optimization/shift_solve_options.hpp"

namespace atshift {

/// The verdict on a solved shift.
enum class ShiftStatus {
  Optimal,            ///< converged (optimal or to Ipopt's acceptable level), and under pressure control its end holds
  EndDoesNotHold,     ///< pressure control: converged, but the target gear cannot stay where it ends (ActuatedEndCheck)
  NotRepresentable,   ///< min T's optimum needs a slip to change sign, which the problem's form cannot represent
  NotConverged,       ///< any other solver status (ocp::SolveStatus says which: infeasible, a limit, at an artificial bound, ...)
};
const char* toString(ShiftStatus status);  ///< "optimal", "end_does_not_hold", "not_representable", "not_converged"

/// A value of one shift element or gearset, by name.
struct NamedValue {
  std::string name;
  double value = 0.0;
};

struct ShiftResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  struct Phase {
    std::string name;  ///< torque control: "inertia", "settle"; pressure control: "fill", "torque", "inertia"
    double start = 0.0;     ///< on the shift's clock [s]
    double duration = 0.0;  ///< [s]
    int intervals = 0;
    int substeps = 0;       ///< RK4 steps per interval M
  };
  struct Timing {
    /// What min T minimises: the time to the target gear's steady point (to synchronisation with
    /// ShiftEnd::Sync); under pressure control the whole shift, fill included.
    double duration = 0.0;
    /// From here on every on-coming slip stays within ShiftSolution::kSyncSlipFraction of its start;
    /// under pressure control on the replay's samples.
    double sync = kNaN;
    /// When the target steady point is reached; none in a power-off pedal shift whose engine is free
    /// at the end (it settles through the converter after the shift).
    std::optional<double> steady;
    std::vector<Phase> phases;  ///< in order, on the shift's clock
    /// The phase of that name, or nullptr.
    const Phase* phase(const std::string& name) const {
      for (const Phase& p : phases)
        if (p.name == name) return &p;
      return nullptr;
    }
    /// Torque control: the steady end reached in two stages (lock at synchronisation, then settle).
    bool in_two_stages = false;
    /// Torque control, a skip shift made in stages: the intermediate gear's name, empty otherwise,
    /// and the time its on-coming elements lock.
    std::string through_gear;
    double stage_switch = kNaN;
    bool inStages() const { return !through_gear.empty(); }
    /// Pressure control: the fill's end, the first breakaway of an off-going element (the inertia
    /// phase's start), and the torque-controlled min T the solve started from.
    double fill = kNaN;
    double breakaway = kNaN;
    double torque_controlled_min_time = kNaN;
  };
  struct Metrics {
    /// ∫(da/dt)² dt over the whole solution, on the NLP's RK4 steps (a settle phase's included).
    double jerk_integral = 0.0;
    /// The part of it after synchronisation (the settle phase's), or zero.
    double settle_jerk_integral = 0.0;
    /// Per slipping element ∫ −tau·slip dt [J]; under pressure control per channel element, on the replay.
    std::vector<NamedValue> dissipated_energy;
    /// Per held element of the inertia phase, its largest |reaction| [N·m] (torque control).
    std::vector<NamedValue> peak_reaction;
    /// Per locked element of the target gear while it settles [N·m], or empty.
    std::vector<NamedValue> settle_peak_reaction;
    ShiftLoads loads;  ///< torque control: the shaft, elements and gearsets (shift_loads.hpp)
  };
  struct Replay {
    /// Why there is no replay (it left a table), or empty.
    std::string message;
    /// Per slipping element ∫ min(0, −tau·slip) dt [J] (<= 0; zero when friction never motors).
    std::vector<NamedValue> negative_dissipation;
    /// max over elements of −negative_dissipation / dissipated_energy.
    double worst_negative_fraction = 0.0;
    /// The largest node-state error of the replay, relative to the states' scales.
    double node_state_error = kNaN;
    /// Pressure control: the replay's jerk integral, breakaway, lock, stick-slip events, energy
    /// balance, and whether the end holds (ActuatedEndCheck).
    double jerk_integral = kNaN;
    double breakaway = kNaN;
    double lock = kNaN;
    int events = 0;
    double energy_residual = kNaN;
    std::optional<ActuatedEndCheck> end_check;
  };
  struct End {
    std::optional<double> speed_kmh;  ///< the vehicle at the shift's end; none without a grid
    /// A pedal shift: whether the engine ends on its quasi-steady speed or free.
    std::optional<EngineEnd> engine_end;
    /// A free engine: its speed above the quasi-steady speed at the end speed [rad/s], none where
    /// there is no quasi-steady point there.
    std::optional<double> engine_excess;
  };
  struct Statistics {
    ocp::SolveStatus solver_status = ocp::SolveStatus::InvalidProblem;
    double objective_value = 0.0;
    double constraint_violation = 0.0;
    /// Every solve this result took: attempts, Ipopt iterations, wall and CPU time (the CPU time is
    /// counted under torque control only, NaN under pressure control).
    int attempts = 0;
    int total_iterations = 0;
    double total_wall_time = 0.0;
    double total_cpu_time = 0.0;
    /// The last solve's.
    int iterations = 0;
    double wall_time = 0.0;
    double cpu_time = 0.0;
    double callback_time = 0.0;
    /// The grid: torque control's N and M, and whether M was chosen by the step rule; under
    /// pressure control the inertia phase's N and the M asked for (each phase's own M, raised
    /// where its reach needs it, is in Timing::phases), never chosen.
    int intervals = 0;
    int substeps = 0;
    bool substeps_chosen = false;
    /// Pressure control: the grid asked for, and the free phases' reach of the last solve.
    std::optional<ActuatedShiftProblem::Grid> pressure_grid;
    std::optional<ActuatedShiftProblem::Reach> reach;
  };

  ShiftControl control = ShiftControl::Torque;  ///< Torque or Pressure
  ShiftObjective objective = ShiftObjective::MinTime;
  ShiftStatus status = ShiftStatus::NotConverged;
  ShiftEnd end_kind = ShiftEnd::Steady;
  std::string message;         ///< why the status is what it is, where the solver's word is not enough
  std::string end_definition;  ///< ZeroJerk: how the end of the front was defined
  /// Min T found by continuation from an easier cell (continuation_ladder.hpp): its speed [km/h].
  std::optional<double> continued_from_kmh;
  Timing timing;
  Metrics metrics;
  Replay replay;
  End end;
  Statistics statistics;

  /// The problem solved: under pressure control `pressure_problem` too (its shiftProblem() is `problem`).
  std::shared_ptr<const ShiftProblem> problem;
  std::shared_ptr<const ActuatedShiftProblem> pressure_problem;
  /// The strategy's own solution: exactly one is set, as `control` says.
  std::optional<ShiftSolution> torque;
  std::optional<ActuatedShiftSolution> pressure;

  /// The solver converged (optimal or acceptable); under pressure control the end may still not hold.
  bool converged() const { return ocp::converged(statistics.solver_status); }
  bool optimal() const { return status == ShiftStatus::Optimal; }
  /// The status as summary.json says it: under torque control "not_representable" or the solver's
  /// status (ocp::toString), under pressure control "optimal", "end does not hold" or "not converged".
  std::string statusName() const;
};

/// The result of a torque-controlled solution of `problem` solved with `options`.
ShiftResult torqueResult(std::shared_ptr<const ShiftProblem> problem, ShiftSolution solution, const ShiftSolveOptions& options);
/// The result of a pressure-controlled solution of `problem`.
ShiftResult pressureResult(std::shared_ptr<const ActuatedShiftProblem> problem, ActuatedShiftSolution solution,
                           const ActuatedShiftSolveOptions& options);

/// A trade-off front of one shift: points of increasing duration, min T first and the end of the
/// front last, and its knee.
struct ShiftFront {
  ShiftControl control = ShiftControl::Torque;
  std::shared_ptr<const ShiftProblem> problem;                   ///< as in ShiftResult
  std::shared_ptr<const ActuatedShiftProblem> pressure_problem;  ///< under pressure control
  std::vector<ShiftResult> points;
  /// Torque control: min T as solved before the front (points.front() is it, or its refinement).
  std::optional<ShiftResult> min_time;
  std::string end_definition;
  int compromise = 0;     ///< index into points
  bool complete = false;  ///< every point converged
  /// Every point converged, and under torque control min T as solved before the front.
  bool allConverged() const { return complete && (!min_time || min_time->converged()); }
};

}  // namespace atshift
