#pragma once
// ActuatedShiftOptimizer: solves the shift under pressure control (actuated_shift_problem.hpp,
// docs/model.md §19) and replays its commands in the simulator.
//
// Min T starts from the torque-controlled min T of the same shift (ShiftOptimizer::minTime): its
// inertia phase at the pressures that give its torques, after the fill and a torque phase of
// kGuessTorqueDuration whose pressures answer constant commands through their lags
// (ActuatedShiftProblem::guessFrom): from a linear guess the pressures start far from any
// shift. From it, min T is tried twice: first with Ipopt's monotone barrier update (mu from
// 0.1, Fiacco–McCormick), then, if that fails, with the adaptive update that the torque-controlled
// optimizer uses: each update alone fails shifts that the other solves (docs/model.md §19). (A
// start shot forward on the dynamics, with no defects, was tried and not kept. The runs behind
// both: benchmarks/RESULTS.md, "Under pressure control".)
//
// Min A (minJerk) fixes the whole shift's duration and leaves the switch times free; each starts
// from a shorter solution stretched (min T, or the front's previous point). The front (tradeOff)
// runs from min T to its end, the shortest min A found whose jerk integral is below a tolerance
// of min T's (endOfFront), its compromise the knee. A converged solve whose free phase ends on
// its duration bound is reported as SolveStatus::AtArtificialBound, not as an optimum.
//
// The replay (replaySimulation): the optimum's fuel and pressure commands, held over each
// interval, drive the simulator under pressure control (simulator.hpp, "Pressure control") with
// its Coulomb stick-slip law, from the shift's start: the off-going elements stuck at p_max, the
// on-coming ones vented and filling until the fill phase ends. Nothing of the phases is imposed:
// the off-going elements break away, and the on-coming ones lock, where the friction law finds it.
// The replay's breakaway and lock times against the solution's switch times, and its states at the
// nodes against the solution's, check the solution (tests/optimization/test_actuated_shift.cpp).

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/solver_result.hpp"
#include "atshift/optimization/actuated_shift_problem.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/simulation/control_history.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

struct ActuatedShiftSolveOptions {
  ActuatedShiftProblem::Grid grid;
  int max_iterations = 3000;  ///< per Ipopt solve (IpoptOptions' and the CLI's default)
  int print_level = 0;        ///< Ipopt's log level
  double max_cpu_time = 1e6;  ///< per Ipopt solve, the solving thread's CPU seconds
  std::function<bool()> stop_requested;  ///< polled by the solves (Ctrl-C); empty: never
  std::string ipopt_options_file;        ///< an Ipopt options file read after atshift's settings (empty: none)
};

/// Whether the end holds, as physics (ActuatedShiftOptimizer::checkReplay): the target gear can
/// stay where the shift leaves it. Three conditions, each measured twice, on the solution's end
/// state (the NLP's own target-gear model) and on the replay (the simulator's law):
///   (a) every off-going element is open: its friction torque C(p, |s|) at t_f is at most its
///       released torque, kReleasedTorque·capacity (the end's row);
///   (b) every on-coming element holds its reaction rho: margin (C(p, 0) − |rho|)/|rho| >= 0;
///   (c) the replay continued for settleWindow() in the target gear, under its settle commands
///       (the on-coming elements to line pressure, the off-going ones vented, the end's fuel): no
///       stick-slip event, the on-coming elements locked (slip 0), the off-going ones carrying at
///       most their released torque (their dissipation that drag's, ~|s|·kReleasedTorque·capacity).
/// Without (a)'s row a solve still converges, to an end whose off-going element stays above its
/// kiss point and drags (issue 32; the case: benchmarks/RESULTS.md, "Under pressure control").
struct ActuatedEndCheck {
  struct Element {
    std::string name;
    bool on_coming = false;
    double pressure = kNaN;           ///< at t_f, the solution's [bar]
    double torque = kNaN;             ///< at t_f, the solution's: off-going |tau| = C(p, |s|), on-coming |rho| [N·m]
    double capacity = kNaN;           ///< at t_f, the solution's static capacity C(p, 0) [N·m]
    double released_torque = kNaN;    ///< off-going: the most it may carry, kReleasedTorque·capacity [N·m]
    double replay_torque = kNaN;      ///< at t_f, the replay's |tau| (off-going) or |rho| (on-coming) [N·m]
    double replay_capacity = kNaN;    ///< at t_f, the replay's C (C(p, |s|) slipping, C(p, 0) stuck) [N·m]
    double window_peak_torque = kNaN;    ///< over the settle window, the replay's largest |tau| [N·m]
    double window_peak_slip = kNaN;      ///< over the settle window after the lock, the largest |slip| [rad/s]
    double window_dissipation = kNaN;    ///< over the settle window, ∫ −tau·slip dt [J]
    double window_end_capacity = kNaN;   ///< at the window's end, the replay's C [N·m]
    double margin() const { return (capacity - torque) / torque; }  ///< on-coming: (C − |rho|)/|rho| at t_f
    static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<Element> elements;  ///< per channel element (ActuatedShiftProblem::elements())
  double settle_window = 0.0;     ///< [s] replayed after t_f
  int window_events = 0;          ///< stick-slip events in it (the on-coming lock excepted)
  bool holds = false;
  std::string message;            ///< what does not hold, by element and size; empty when it holds
  /// The tolerance of each comparison, relative to its limit: the end's rows hold to Ipopt's.
  static constexpr double kTolerance = 1e-3;
};

/// What the replay of a solution's commands found (ActuatedShiftOptimizer::checkReplay).
struct ActuatedReplayCheck {
  std::string message;              ///< why there is no replay (it left a table, say), or empty
  double breakaway_time = kNaN;     ///< the first breakaway of an off-going element [s]
  double lock_time = kNaN;          ///< the last stick of an on-coming element [s]
  int events = 0;                   ///< stick-slip events over the replay
  double node_state_error = kNaN;   ///< largest |replay − solution| at the nodes, per entry relative to its phase's largest |value|
  double energy_residual = kNaN;    ///< the replay's energy balance, relative to its largest flow
  /// Per channel element (ActuatedShiftProblem::elements()) over [0, duration]:
  std::vector<double> dissipated_energy;     ///< ∫ −tau·slip dt [J]
  std::vector<double> negative_dissipation;  ///< ∫ min(0, −tau·slip) dt [J], <= 0
  double jerk_integral = kNaN;      ///< ∫ (da/dt)² dt over [0, duration], trapezoidal on the replay's samples
  /// When the on-coming slips enter their band (kSyncSlipFraction of their start) for good [s].
  double sync_time = kNaN;
  ActuatedEndCheck end;             ///< whether the end holds (measured on the solution and this replay)
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
};

struct ActuatedShiftSolution {
  ShiftObjective objective = ShiftObjective::MinTime;  ///< MinTime or MinJerk
  ocp::SolverResult solver;
  std::string message;                      ///< why it did not converge, or empty
  std::vector<ocp::GridTrajectory> phases;  ///< per phase of the problem, each on its own clock [0, T_p]
  /// Per phase, its start on the shift's clock, then the shift's end: phaseCount() + 1 entries [s].
  std::vector<double> phase_start;
  double duration = 0.0;                    ///< the whole shift, fill included [s]
  double jerk_integral = 0.0;               ///< ∫ (da/dt)² dt over every phase, on the NLP's own RK4 steps (min A's objective)
  double torque_controlled_duration = 0.0;  ///< the torque-controlled min T it started from [s]
  int attempts = 1;                         ///< solves tried (min T's ladder: up to two)
  /// Ipopt's iterations and wall time over every solve this result took (a failed first attempt
  /// included); solver.iterations and solver.wall_time are the last solve's.
  int total_iterations = 0;
  double total_solve_time = 0.0;
  ActuatedReplayCheck replay;               ///< of a converged solution (every solve fills it)
  /// The free phases' reach (ActuatedShiftProblem::Reach) and every phase's RK4 substeps of the
  /// last solve.
  ActuatedShiftProblem::Reach reach;
  std::vector<int> substeps;
  /// Converged, and its end holds (replay.end.holds); a converged solution whose end does not
  /// hold says so in its message and is not an optimum of the shift.
  bool endHolds() const { return converged() && replay.end.holds; }
  /// endOfFront only: false when no duration tried reached the tolerance (the solution is then the
  /// longest converged point above it, and the front is incomplete).
  bool end_of_front_found = true;
  bool converged() const { return ocp::converged(solver.status); }
};

/// The trade-off front under pressure control: points of increasing duration, min T first and the
/// end of the front last.
struct ActuatedTradeOffFront {
  std::vector<ActuatedShiftSolution> points;
  std::string end_definition;  ///< how the end was found (endOfFront)
  int compromise = 0;     ///< the knee (trade_off_knee.hpp), an index into points
  bool complete = false;  ///< every point converged
};

/// The solution's fuel and pressure commands [bar] as a zero-order-hold history, each clamped to its
/// range ([0, fuel_max], [0, p_max]): one row per interval of every phase, on the shift's clock, and
/// one at the shift's end with the target gear's settle commands (ActuatedShiftProblem::
/// settleCommands: the on-coming elements to line pressure, the off-going ones vented, the end's
/// fuel), what a controller commands once the shift is over; its elements are problem.elements().
/// What the replay drives and what commands.csv holds. Throws std::invalid_argument without phases.
ControlHistory actuatedCommandHistory(const ActuatedShiftProblem& problem, const ActuatedShiftSolution& solution);

class ActuatedShiftOptimizer {
 public:
  /// The torque phase's duration in min T's start [s].
  static constexpr double kGuessTorqueDuration = 0.05;
  /// Min T's first solve: each free phase may last kStartReach times its start's duration
  /// (ActuatedShiftProblem::Reach; the grid's own bound where that is longer).
  static constexpr double kStartReach = 1.5;
  /// Where a converged min T ends on a phase's upper bound below kWideningReach times the shift it
  /// starts from (the torque-controlled min T, or a given start's free phases together), the bound
  /// is doubled up to there and min T solved again from its solution; only a solution on the
  /// widest bound is at an artificial bound. As ShiftOptimizer's kWarmStartReach: the actuated min
  /// T is the torque-controlled one plus the fill and the lags (docs/model.md §19), and no phase of
  /// it lasts three times that.
  static constexpr double kWideningReach = 3.0;

  ActuatedShiftOptimizer(const ActuatedShiftProblem& problem, ActuatedShiftSolveOptions options);

  const ActuatedShiftProblem& problem() const { return problem_; }
  const ActuatedShiftSolveOptions& options() const { return options_; }

  /// Min T: the whole shift, fill, torque and inertia phase. `start` (a w of minTime's NLP on
  /// options().grid) replaces the start from the torque-controlled min T. Two attempts from the
  /// same start: Ipopt's monotone barrier update first, then, if its iteration fails (a numerical
  /// failure, local infeasibility or the iteration limit; not the time limit, a stop or an
  /// invalid problem), the adaptive one of the torque-controlled optimizer (see the header comment).
  ActuatedShiftSolution minTime(const Eigen::VectorXd* start = nullptr) const;
  /// Min A with the whole shift lasting `duration` (ActuatedShiftProblem::minJerk), started from
  /// `warm` (a solution on the same grid: min T or a shorter point of the front) stretched to it:
  /// its fill and torque phases as they are, its inertia phase lengthened (or shortened) by the
  /// difference, each node's state and control kept.
  ActuatedShiftSolution minJerk(double duration, const ActuatedShiftSolution& warm) const;
  /// The end of the front: the shortest min A found whose jerk integral is at most
  /// `jerk_tolerance` of min T's. Longer durations are tried from min T (5 % longer, each step
  /// twice the last, a failed one halved), then the bracket is bisected four times, every solve
  /// started from the longest one above the tolerance. Not converged (with the reason in its
  /// message) when no duration the grid resolves gets below it.
  ActuatedShiftSolution endOfFront(const ActuatedShiftSolution& min_time, double jerk_tolerance, std::string* definition,
                                   const std::function<void(const std::string&)>& progress = {}) const;
  /// Min T, the end of the front (endOfFront), and min A at `points − 2` durations evenly spaced
  /// between them, each started from the one before; `progress` gets a line per solve.
  ActuatedTradeOffFront tradeOff(int points, double jerk_tolerance,
                                 const std::function<void(const std::string&)>& progress = {}) const;

  /// actuatedCommandHistory of this problem.
  ControlHistory commandHistory(const ActuatedShiftSolution& solution) const;
  /// The simulator's setup of the shift under pressure control: the shift's start with its held
  /// elements locked, the off-going elements at p_max (stuck), the on-coming ones vented and
  /// filling for the problem's fill time (lock_on_sync).
  SimulationSetup simulationSetup() const;
  /// The adaptive replay of commandHistory (tolerances 1e-10) over the shift and `extra` of its
  /// duration after it (in the target gear under its settle commands), under the Coulomb law with
  /// the problem's actuator width.
  SimulationResult replaySimulation(const ActuatedShiftSolution& solution, double extra = 0.05) const;
  /// The replay's figures against the solution (ActuatedReplayCheck), the replay continued for the
  /// settle window (ActuatedShiftProblem::settleWindow, at least 5 % of the shift).
  ActuatedReplayCheck checkReplay(const ActuatedShiftSolution& solution) const;
  /// Whether the end holds (ActuatedEndCheck): the solution's end state and `replay` (a replay of
  /// it that runs `window` past its end).
  ActuatedEndCheck endCheck(const ActuatedShiftSolution& solution, const SimulationResult& replay, double window) const;

 private:
  /// Solves `nlp` from w0 into `solution` (its objective and reference set), then evaluates it
  /// and, when it converged, checks its replay.
  /// `mu_strategy`: Ipopt's barrier update, "adaptive" or "monotone".
  ActuatedShiftSolution solve(ocp::MultiPhaseShooting& nlp, const ActuatedShiftProblem::Reach& reach, const Eigen::VectorXd& w0,
                              ActuatedShiftSolution solution, const std::string& mu_strategy = "adaptive") const;
  /// Min T with `reach` from w0: the monotone barrier update, then the adaptive one if that fails.
  ActuatedShiftSolution minTimeAttempts(const ActuatedShiftProblem::Reach& reach, const Eigen::VectorXd& w0,
                                        ActuatedShiftSolution solution) const;

  const ActuatedShiftProblem& problem_;
  ActuatedShiftSolveOptions options_;
};

}  // namespace atshift
