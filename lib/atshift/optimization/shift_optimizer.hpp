#pragma once
// Solving the shift problems of shift_problem.hpp and the paper's trade-off (its §3), as in
// docs/model.md §16:
//
//   minTime()      min t_f
//   minJerk(T)     min ∫(da/dt)² dt at t_f = T
//   endOfFront()   the shortest shift without jerk: the shortest duration whose min-jerk value
//                  is below a tolerance, first in one solve (min T with the jerk integral bounded
//                  by the tolerance, the ε-constraint form), and where that does not converge by
//                  bisection over warm-started min-jerk solves; where
//                  min A levels off above the tolerance (a jerk floor, docs/model.md §16), the
//                  shortest within the tolerance of that floor; or, with
//                  ShiftSolveOptions::zero_jerk_end, first the paper's min t_f with a = 0 at the
//                  interior nodes (degenerate for a discretised shift). The definition used is
//                  reported.
//   tradeOff(K)    min T, the end, and min-jerk at durations between them, each warm-started
//                  from its neighbour; the compromise is the point farthest from the chord of
//                  the normalised front (its knee).
//
// Every solution carries its metrics, computed on the same RK4 grid the NLP uses: duration,
// jerk integral, energy dissipated per slipping element (∫ −tau·slip dt), peak |reaction| per
// locked element, and the trajectory sampled at every RK4 step.

#include <array>
#include <functional>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/shift_loads.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

/// A fixed duration whose RK4 step, with the substeps asked for, would not resolve the shift's
/// fastest mode; the message gives the largest safe step and the substeps needed.
struct UnsafeStepError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Where the shift ends (docs/model.md §15): at the target gear's steady point (the paper's
/// x(t_f) = x_T), or at synchronisation, followed by the target gear locked and settling to its
/// steady point over ShiftProblem::settleHorizon(); min T then minimises the synchronisation time.
enum class ShiftEnd { Steady, Sync };
const char* toString(ShiftEnd end);

/// Whether min T makes a shift that swaps two or more element pairs in stages through an
/// intermediate gear (staged_shift_solver.hpp; steady end only): Auto where the one-phase form
/// fails from its first two starts, Never (the paper's one inertia phase alone), Always (in
/// stages wherever a gear qualifies, the one phase only where none does or the stages fail).
enum class StagePolicy { Auto, Never, Always };

struct ShiftSolveOptions {
  ShiftEnd end = ShiftEnd::Steady;
  StagePolicy stages = StagePolicy::Auto;
  int intervals = 50;
  /// Intervals of the settle phase (ShiftEnd::Sync). Its duration in min T is a time-optimal
  /// settling (the fuel on its bounds), whose switching times converge slowly in N1 (order
  /// about 1.6, README "--end sync"); 50 costs no more than 25, as the substeps follow from the
  /// step rule.
  int settle_intervals = 50;
  /// RK4 steps per interval M. 0 (the default) chooses them: at least kMinimumSubsteps, and
  /// enough that every step resolves the phase's fastest mode (ShiftProblem::largestSafeStep)
  /// at the solution's duration. A given M is kept, and the duration is then capped so that
  /// the step stays safe (a solution on that cap is reported as at an artificial bound); a
  /// fixed duration whose step would be unsafe is rejected (std::invalid_argument).
  int substeps = 0;
  static constexpr int kMinimumSubsteps = 4;
  /// Ipopt's settings, with diverging attempts abandoned (IpoptOptions::diverging_dual_infeasibility):
  /// the downshifts that failed in the robustness sweep spent their whole budget in one attempt
  /// whose dual infeasibility climbed to 1e13 at 0.7 s an iteration (docs/model.md §17); an
  /// attempt abandoned leaves the budget to the next one of min T's ladder and to the diagnosis.
  /// The Hessian regularisation is capped (IpoptOptions::max_hessian_perturbation): past 1e10 the
  /// attempt goes to Ipopt's restoration phase. Uncapped, one iteration of the hauler's power-off
  /// 3-2 at 12.1 km/h took 166 s, its regularisation at 1e11 and MUMPS's workspace reallocated four
  /// times; capped, its first attempt converges in 185 iterations (docs/model.md §17).
  ocp::IpoptOptions ipopt = [] {
    ocp::IpoptOptions o;
    o.diverging_dual_infeasibility = kDivergingDualInfeasibility;
    o.max_hessian_perturbation = kMaxHessianPerturbation;
    return o;
  }();
  static constexpr double kDivergingDualInfeasibility = 1e10;
  static constexpr double kMaxHessianPerturbation = 1e10;
  /// Try the paper's zero-jerk problem (a = 0 at the interior nodes) for the front's end before
  /// the bisection. Off by default: it is degenerate (N − 1 rows on one output), with the
  /// state-only rows at the RK4 stage points its KKT factorisations take seconds (a time
  /// limit cannot interrupt one), it hit its limit on both reference shifts, and a = 0 at the
  /// nodes does not make the jerk between them zero.
  bool zero_jerk_end = false;
  /// The front's end first in one solve, min T with the jerk bounded by the tolerance
  /// (jerkBoundedMinTimeFrom), the bisection only where it does not converge. Off: the
  /// bisection alone (what the one solve is tested against).
  bool jerk_bounded_end = true;
  /// Solver CPU seconds for one result, all its attempts together (min T's ladder, the homotopy,
  /// the diagnosis); 0: no budget. Counted on the solving thread's clock (threadCpuSeconds), so
  /// that neither waiting for the processor nor the other threads of a parallel sweep (issue
  /// 14's) count; each attempt gets what is left as its limit (IpoptOptions::max_cpu_time).
  /// When it runs out, the attempts stop and the result has the status MaximumTime with the
  /// reason (a sweep's or a map's cap on what one failing shift may cost).
  double time_budget = 0.0;
  int zero_jerk_max_iterations = 300;
  /// The zero-jerk problem can be degenerate (docs/model.md §16): its attempt is capped in time too.
  double zero_jerk_max_seconds = 3.0;
  /// End of the front by bisection: min-jerk value below this fraction of the min-T jerk.
  double jerk_tolerance_relative = 1e-4;
  int bisection_steps = 8;
};

/// RK4 steps per interval for a phase of `problem` this long: `options.substeps` when given,
/// otherwise at least kMinimumSubsteps and enough that every step resolves the fastest mode
/// (ShiftProblem::largestSafeStep).
int substepsFor(const ShiftProblem& problem, const ShiftSolveOptions& options, double duration);
/// The longest phase that a given `options.substeps` resolves (ShiftProblem::longestResolvedDuration
/// of N·M), or infinity when M is chosen.
double longestForGivenSubsteps(const ShiftProblem& problem, const ShiftSolveOptions& options);

/// The optimal trajectory sampled at every RK4 step (and the nodes), with the model's outputs.
struct SampledTrajectory {
  std::vector<double> t;
  Eigen::MatrixXd x, u, y;  ///< columns are samples
};

struct ShiftSolution {
  ShiftObjective objective = ShiftObjective::MinTime;
  ocp::SolverResult solver;
  ocp::GridTrajectory grid;          ///< the inertia phase
  ocp::GridTrajectory settle_grid;   ///< the settle phase in the target gear (ShiftEnd::Sync, in_two_stages), or empty
  int settle_substeps = 0;
  /// The inertia phase's duration t_f: with steady ends in one phase (the paper's x(t_f) = x_T),
  /// the time at which the whole powertrain has reached the target gear's steady point; with a
  /// settle phase (the sync end, in_two_stages) the synchronisation time. shiftDuration() is
  /// what min T minimises.
  double duration = 0.0;
  /// Synchronisation: from this time on every on-coming element's slip stays within
  /// kSyncSlipFraction of its slip at the start (linear between RK4 samples). The rest of the
  /// duration is the engine and converter settling to the steady point. Why a band of 1 % (a
  /// few rpm, the order of a controller's synchronisation threshold) rather than zero: once the
  /// slip has reached zero, a piecewise-constant torque cannot follow the holding torque, so
  /// the slip returns to zero at every node and dips by a fraction of a per cent between them.
  double sync_time = 0.0;
  /// When the target steady point is reached: t_f with steady ends in one phase, T_0 + T_1 with a
  /// settle phase.
  double settling_time = 0.0;
  static constexpr double kSyncSlipFraction = 1e-2;
  double jerk_integral = 0.0;         ///< ∫(da/dt)² dt over the whole solution (both phases where there is a settle phase)
  double settle_jerk_integral = 0.0;  ///< its settle phase's part, or zero
  /// The shift's own jerk: the inertia phase's, up to synchronisation with ShiftEnd::Sync; all of
  /// it for the steady end reached in two stages (in_two_stages), whose shift ends at the steady point.
  double shiftJerkIntegral() const { return in_two_stages ? jerk_integral : jerk_integral - settle_jerk_integral; }
  std::vector<double> dissipated_energy;  ///< per slipping element [J]
  /// The controls replayed as prescribed torques by the simulator's adaptive Dormand–Prince
  /// integrator (steps ending at every node, tolerance 1e-10), independent of the NLP's RK4:
  /// per slipping element, ∫min(0, −tau·slip) dt [J] (<= 0; zero when friction never motors)
  /// and the largest node-state error of the replay relative to the states' scales.
  std::vector<double> replay_negative_dissipation;
  double replay_state_error = 0.0;
  std::string replay_message;  ///< why there is no replay (it left a table), or empty
  /// max over elements of −replay_negative_dissipation / dissipated_energy.
  double worstNegativeDissipationFraction() const;
  /// The duration, the jerk integral and every sample of the trajectory are finite (not finite
  /// is a bug, which sweeps and maps report); an interrupted solve has no outputs to judge.
  bool outputsFinite() const;
  std::vector<double> peak_reaction;      ///< per locked element of the inertia phase (the held ones) [N·m]
  /// Per locked element of the target gear in the settle phase (ShiftProblem::targetModel()'s
  /// locked() order, the on-coming ones included) [N·m]; empty without a settle phase.
  std::vector<double> settle_peak_reaction;
  /// What the trajectory puts on the shaft, the elements and the gearsets (shift_loads.hpp), from
  /// `trajectory`'s samples.
  ShiftLoads loads;
  SampledTrajectory trajectory;
  int substeps = 0;  ///< M used
  /// Solves tried before this one converged (or the last one failed); for an end of the front
  /// (ShiftOptimizer::endOfFront), every solve of its search.
  int attempts = 1;
  /// Ipopt's iterations, wall time and CPU time over every solve this result took (the ladder's
  /// failed attempts and the homotopy included); solver.iterations, solver.wall_time and
  /// solver.cpu_time are the last solve's. The time budget counts total_cpu_time.
  int total_iterations = 0;
  double total_solve_time = 0.0;
  double total_cpu_time = 0.0;
  /// Adds what `other`'s solves cost (its attempts, iterations and times) to this result's.
  void addCostOf(const ShiftSolution& other) {
    attempts += other.attempts;
    total_iterations += other.total_iterations;
    total_solve_time += other.total_solve_time;
    total_cpu_time += other.total_cpu_time;
  }
  std::string message;  ///< why the status is what it is, where the solver's word is not enough
  /// The steady end reached in two stages (ShiftOptimizer::minTime's last form): every on-coming
  /// element locks at synchronisation (grid, duration T_0 = sync_time), and the target gear,
  /// locked, then reaches its steady point (settle_grid); min T minimised the whole time to it,
  /// settling_time = T_0 + T_1. A locked element holds with a reaction of either sign within its
  /// capacity, where the one-phase form keeps an on-coming torque's friction direction to the end.
  bool in_two_stages = false;
  /// A skip shift made in stages through an intermediate gear (staged_shift_solver.hpp): the gear
  /// (-1: not in stages) and each stage's grid. The grid and the samples are the whole shift's;
  /// duration and settling_time are T_0 + T_1.
  struct Stages {
    int through_gear = -1;
    /// Each stage's own grid, in its own coordinates (StagedShiftProblem::stage(k)'s shift).
    std::array<ocp::GridTrajectory, 2> grids;
    bool active() const { return through_gear >= 0; }
    /// When the first stage's on-coming elements lock: T_0.
    double switchTime() const { return grids[0].t_final; }
  };
  Stages stages;
  /// What min T minimises: the time to the steady point with the steady end (settling_time, which
  /// is `duration` in the one-phase form), the synchronisation time with the sync end (`duration`).
  double shiftDuration() const { return in_two_stages ? settling_time : duration; }
  /// min T found no shift, and the same shift with the slip directions free found one whose
  /// slips change sign (ShiftOptimizer::minTime): the optimum needs what this form of the
  /// problem cannot represent. The solver status stays that of the failed solve.
  bool not_representable = false;
  /// An end of the front (ShiftOptimizer::endOfFront) within the tolerance of a jerk floor above
  /// the tolerance: no duration brings the shift's jerk below it (docs/model.md §16).
  bool at_jerk_floor = false;
  bool converged() const { return ocp::converged(solver.status); }
  /// "not_representable", or the solver's status (ocp::toString).
  std::string statusName() const { return not_representable ? "not_representable" : ocp::toString(solver.status); }
};

/// A solution's end state in the target gear's coordinates: the settle phase's last node (the
/// sync end), or the inertia phase's mapped by ShiftProblem::targetState; empty without a grid.
std::optional<Eigen::VectorXd> endStateInTargetGear(const ShiftProblem& problem, const ShiftSolution& s);

struct TradeOffFront {
  ShiftSolution min_time;
  std::vector<ShiftSolution> points;  ///< increasing duration; points.front() is min T, points.back() the end
  std::string end_definition;         ///< how the end was defined (endOfFront), e.g. "min-jerk below tolerance ..."
  int compromise = 0;                 ///< index into points
  bool complete = false;              ///< every point converged
};

/// Where ShiftOptimizer::endOfFront looks first: at the tolerance (a jerk-bounded min T from min
/// T), or at a jerk floor (min A with the duration free).
enum class FrontEndFirst { AtTolerance, AtFloor };

class ShiftOptimizer {
 public:
  ShiftOptimizer(const ShiftProblem& problem, ShiftSolveOptions options);

  const ShiftProblem& problem() const { return problem_; }
  const ShiftSolveOptions& options() const { return options_; }

  /// From `warm` when given (one solve); otherwise from the linear guess (at most
  /// kFirstAttemptIterations), then from it again without MUMPS's pivoting (docs/model.md §17),
  /// then, for a shift that swaps two or more element pairs, in stages through an intermediate
  /// gear (inStages; steady end, StagePolicy::Auto; StagePolicy::Always tries them before any
  /// one-phase attempt, Never not at all), then a homotopy (min-jerk at durationUpper() and
  /// kHomotopyGrowth times it, the first that converges the start of min T, its duration the
  /// new upper bound), then from the shift ended at synchronisation (fromSyncEnded, steady end
  /// only; where the one-phase form fails from it, the steady end in two stages,
  /// minTimeInTwoStages, is the result if it converges or stops on an artificial bound), then a fixed ladder (the two-element swaps are sensitive to the start):
  /// the monotone barrier strategy, a restart from the first attempt's last iterate, and
  /// linear guesses of half and twice the guess duration, all without pivoting. The first that
  /// converges is returned. An attempt whose multipliers diverge is abandoned
  /// (IpoptOptions::diverging_dual_infeasibility).
  /// When none does (steady ends), the shift is solved once more with its slip directions free
  /// (ShiftProblem::ocpWithFreeSlipDirections), from the joined sync-ended shift where
  /// fromSyncEnded got one, and (where that found no verdict) from the linear guess: if that optimum keeps every slip in its direction, the
  /// shift is solved from it; if a slip changes sign, the result is marked not representable,
  /// with the element named.
  ShiftSolution minTime(const ShiftSolution* warm = nullptr);
  /// min T in one solve of at most `max_iterations` (and the options' limit) from `start`: a
  /// solution's grids, such as a neighbouring problem's min T moved onto this one's ends
  /// (continuation_start.hpp), a map's continuation along the speeds. (Ipopt's warm start
  /// from the neighbour's multipliers as well took 8 % more iterations over the reference
  /// sweep's upshifts than the primal start alone; docs/model.md §20.) The duration's upper
  /// bound admits kWarmStartReach times the start's duration: near converter stall the problem's
  /// own bound, from the time scale at the start point, can lie below the shift.
  ShiftSolution minTimeFrom(const ShiftSolution& start, int max_iterations);
  /// min T of the steady end in two stages (ShiftSolution::in_two_stages): the sync end's two
  /// phases, the settle phase's duration weighed like the synchronisation time, so that min T
  /// minimises the time to the steady point; one solve from `sync_ended`, a converged min T of
  /// an optimizer like this one with ShiftEnd::Sync (the same grids). minTime's last form, where
  /// the one-phase form finds no shift (docs/model.md §17). Throws std::invalid_argument when
  /// this optimizer ends at synchronisation, when a power-off pedal shift's engine is free at the
  /// end (no steady point), or when `sync_ended` is not on this optimizer's grids.
  ShiftSolution minTimeInTwoStages(const ShiftSolution& sync_ended);
  ShiftSolution minJerk(double duration, const ShiftSolution* warm = nullptr);
  ShiftSolution zeroJerk(const ShiftSolution* warm = nullptr);
  /// The shortest shift whose jerk integral (the shift's own, shiftJerkIntegral) is at most
  /// `jerk_bound` (> 0), in one solve: min T with the integral bounded
  /// (ShiftObjective::JerkBoundedMinTime), from `start` (for instance a neighbouring problem's
  /// end of the front moved onto this one's ends, continuation_start.hpp), at most
  /// `max_iterations`. Where the bound is active this is the duration endOfFront's bisection
  /// brackets between min-jerk solves (min A falls with the duration), found to the solver's
  /// tolerance instead of to the bracket's width; a map's end of the front along its speeds.
  ShiftSolution jerkBoundedMinTimeFrom(double jerk_bound, const ShiftSolution& start, int max_iterations);
  /// The jerk floor: min ∫(da/dt)² dt with the duration free from `shortest`'s duration (a min T)
  /// to `longest` (ShiftObjective::JerkFloor), in one solve of at most `max_iterations`, from
  /// `shortest` stretched to twice its duration (or `longest`). A solution on either bound is
  /// reported as at an artificial bound: min A still falling at `longest`, or rising from the
  /// start. Where no duration brings the jerk below the tolerance, endOfFront's end lies within
  /// the tolerance of this value (docs/model.md §16).
  ShiftSolution jerkFloor(const ShiftSolution& shortest, double longest, int max_iterations);
  /// The end of the front and how it was defined; `progress` is told each min-jerk solve of the search.
  /// `first`: FrontEndFirst::AtFloor starts with the jerk floor, where a neighbouring problem's end
  /// lay at one (ShiftSolution::at_jerk_floor): the jerk-bounded min T at the tolerance, which a
  /// floor makes infeasible, is then solved only where no floor is found above the tolerance, and
  /// the end is then the same as in the other order.
  ShiftSolution endOfFront(const ShiftSolution& min_time, std::string* definition,
                           const std::function<void(const std::string&)>& progress = {},
                           FrontEndFirst first = FrontEndFirst::AtTolerance);
  /// `points` >= 3; `progress` is told each point as it is solved.
  TradeOffFront tradeOff(int points, const std::function<void(const std::string&)>& progress = {});

  /// The grid trajectory `coarse` on `intervals` intervals: states linear between the coarse
  /// nodes, each fine interval taking the control of the coarse interval holding its midpoint.
  static ocp::GridTrajectory resample(const ocp::GridTrajectory& coarse, int intervals);
  /// The slipping elements whose slip is against its direction (ShiftProblem::slipSigns) at a
  /// node of `grid` by more than kSlipSignTolerance of its largest size (at least 1 rad/s), named
  /// with both sizes; "" when there is none. What makes a relaxed optimum not representable.
  std::string slipsAgainstTheirDirections(const ocp::GridTrajectory& grid) const;
  /// The replay of ShiftSolution::replay_negative_dissipation.
  void replay(ShiftSolution& solution) const;
  /// The simulator's run behind it: the grid's controls as prescribed torques (zero-order hold)
  /// from the start point, adaptive Dormand–Prince with steps ending at every node, tolerance
  /// 1e-10, no lock at synchronisation. Throws what simulate() throws (a table left).
  SimulationResult replaySimulation(const ShiftSolution& solution) const;
  /// The synchronisation time of a sampled trajectory (ShiftSolution::sync_time); the on-coming
  /// elements are the model's slipping elements after the first `off_going`.
  static double synchronisationTime(const SampledTrajectory& trajectory, const PowertrainDynamics& model, int off_going);

 private:
  ShiftSolution solve(ShiftObjective objective, double duration, const Eigen::VectorXd& w0,
                      const ocp::SolverResult* warm, int max_iterations, double max_seconds = 1e6,
                      const std::string& mu_strategy = "");
  /// One solve, the load limits imposed lazily: first without their rows (many shifts keep every
  /// limit with room, and the rows cost: the hauler's 1-2 took 66 iterations and 0.75 s with its
  /// five gearsets' tooth-force rows against 46 and 0.40 s without); where that solution breaks
  /// limits at points where their rows would be imposed (loadLimitsBroken), again from it with the
  /// rows of those limits, until none is broken.
  ShiftSolution solveOnce(ShiftObjective objective, double duration, int substeps, const Eigen::VectorXd& w0,
                          const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                          const std::string& mu_strategy);
  /// One solve of the transcription as problem_ poses it now.
  ShiftSolution solveTranscribed(ShiftObjective objective, double duration, int substeps, const Eigen::VectorXd& w0,
                                 const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                                 const std::string& mu_strategy);
  /// The load limits (ShiftProblem::loadLimitId) that `solution` breaks by more than
  /// kLoadRowTolerance at a point where their rows are imposed (a transcription with every row,
  /// evaluated at its primal point), and the first of them named with its time in `first`.
  std::vector<int> loadLimitsBroken(const ShiftSolution& solution, ShiftObjective objective, double duration,
                                    int substeps, std::string* first);
  static constexpr double kLoadRowTolerance = 1e-6;
  ShiftSolution minJerk(double duration, const ShiftSolution* warm, int max_iterations);
  /// settle_for_min_jerk_ for the min-A solves from `start` on: the given horizon, or with the
  /// sync end the settle duration of a min T `start`; otherwise as it was.
  void settleMinJerkAfter(const ShiftSolution* start);
  ShiftSolution minTimeFromLadder(const ShiftSolution* warm);
  ShiftSolution searchEndOfFront(const ShiftSolution& min_time, std::string* definition,
                                 const std::function<void(const std::string&)>& progress, FrontEndFirst look_first);
  /// What every solve so far cost (solveTranscribed adds to it); a result's totals are the difference (asResult).
  struct Spent {
    int solves = 0;             ///< calls of solve() in which Ipopt ran: a result's attempts
    int runs = 0;               ///< Ipopt's runs (a solve() may run it more than once)
    int iterations = 0;
    double seconds = 0.0;       ///< CPU time (what the budget counts)
    double wall_seconds = 0.0;
    /// One run of Ipopt: its iterations and times.
    void addRun(const ocp::SolverResult& run) {
      ++runs;
      iterations += run.iterations;
      seconds += run.cpu_time;
      wall_seconds += run.wall_time;
    }
    /// A result solved outside solveTranscribed (the stages), one Ipopt run per attempt.
    void addSolves(const ShiftSolution& s) {
      solves += s.attempts;
      runs += s.attempts;
      iterations += s.total_iterations;
      seconds += s.total_cpu_time;
      wall_seconds += s.total_solve_time;
    }
  };
  Spent spent_;
  /// spent_.seconds at which the current result's time_budget runs out; < 0 outside a result or
  /// without a budget. Set by the outermost public solve (minTime calls minJerk inside).
  double budget_end_ = -1.0;
  class Budget;
  bool outOfBudget() const { return budget_end_ >= 0.0 && spent_.seconds >= budget_end_; }
  /// The message of a result whose budget ran out (solveOnce's; minTime adds its attempt count).
  std::string budgetSpent() const;
  /// solve() as one result: within one time budget (Budget), with its totals (what every solve
  /// inside it cost) in ShiftSolution::total_iterations, total_solve_time and total_cpu_time.
  template <class Solve>
  ShiftSolution asResult(const Solve& solve);
  Eigen::VectorXd startFrom(const ShiftSolution* warm, double duration) const;
  Eigen::VectorXd linearStart(double duration) const;
  /// The duration of a start from nothing: the shift's time scale, or with ShiftEnd::Sync a few
  /// of the inertia phase's own.
  double guessDuration() const;
  /// min T's fallback (minTime): min-jerk at durationUpper() × kHomotopyGrowth^k up to
  /// kHomotopyReach × durationUpper().
  static constexpr double kHomotopyGrowth = 3.0, kHomotopyReach = 3.0;
  static constexpr int kFirstAttemptIterations = 400;
  /// minTimeFrom: the duration's upper bound admits this many times the start's duration.
  static constexpr double kWarmStartReach = 3.0;
  /// endOfFront's jerk-bounded min T and jerk floor: at most this many iterations each, and the
  /// jerk may exceed the bound by this fraction (the row is normalised by the bound, so Ipopt's
  /// absolute constraint tolerance is a relative one here).
  static constexpr int kBoundedEndIterations = 300;
  static constexpr double kBoundedEndSlack = 1e-4;
  /// A jerk floor this close (relative) to either end of the durations is on that end, not inside.
  static constexpr double kFloorInside = 1e-3;
  /// A slip against its direction by more than this fraction of its largest size (at least
  /// 1 rad/s) is a sign change, not round-off (diagnoseSlipDirections).
  static constexpr double kSlipSignTolerance = 1e-6;
  /// Golden-section steps of the search for a jerk floor (endOfFront): the bracket shrinks to
  /// 0.618^6 = 6 % of the widening step around the lowest point.
  static constexpr int kFloorSearchSteps = 6;
  /// Failed widening steps (each halving the step) after which endOfFront stops widening.
  static constexpr int kWideningFailures = 2;
  /// The solves the optimizer starts on its own (the homotopy, the growth of the front's end)
  /// stay at durations that need at most kAffordableSubsteps RK4 steps per interval: the
  /// integration and its sensitivities grow with M, and a long shift at M = 300 costs more
  /// than everything else together while it is only a start or a bracket.
  static constexpr int kAffordableSubsteps = 16;
  bool affordable(double duration) const;
  /// The longest duration a given --substeps M resolves (ShiftProblem::longestResolvedDuration
  /// of N·M), or infinity when M is chosen.
  double longestForGivenSubsteps() const;
  /// The NLP of one solve (one phase, or the inertia and settle phases) and its layout.
  struct Transcription;
  /// Metrics and samples of the solve's primal solution (any objective), from the steps its
  /// transcription took, and its replay.
  void evaluate(ShiftSolution& solution, Transcription& transcription) const;
  Transcription transcribe(ShiftObjective objective, double duration, double longest, int substeps) const;
  Eigen::VectorXd pack(const ocp::GridTrajectory& inertia, const ocp::GridTrajectory* settle) const;
  /// M for a shift of this duration (options_.substeps when given).
  int substepsFor(double duration) const;

  /// ShiftProblem::endFuelProblem at the solution's end state (the settle phase's where there is one).
  std::string endFuelProblem(const ShiftSolution& s) const;
  /// A result without a solve: `w0` on the grid of `transcription` (one of `substeps` built here
  /// when null), the status and why (a spent budget, a stop, or a verdict found before any solve,
  /// infeasibility_verdict.hpp's endsBeyondCapacity).
  ShiftSolution unsolved(ShiftObjective objective, int substeps, const Eigen::VectorXd& w0, ocp::SolveStatus status,
                         std::string message, const Transcription* transcription = nullptr) const;
  /// minTime's last word where its ladder ends in Ipopt's local infeasibility: the minimum-violation
  /// problem (ocp/elastic_nlp.hpp) from the linear guess. A positive least violation at a duration
  /// inside the admitted ones makes the status Infeasible, its message naming the kViolationsNamed
  /// largest violations; one on the longest duration widens the durations; a feasible point found
  /// is min T's start once more; otherwise the status stays LocalInfeasibility, a failure of the
  /// method.
  void judgeLocalInfeasibility(ShiftSolution& failed, int& attempts);
  static constexpr int kVerdictIterations = 1000;
  /// The minimum-violation problem's durations widen by kHomotopyGrowth at most this many times
  /// (where its least violation sits on their bound).
  static constexpr int kVerdictRounds = 3;
  static constexpr double kViolationTolerance = 1e-5;
  static constexpr std::size_t kViolationsNamed = 3;
  /// The diagnosis of minTime's ladder (see there), its relaxed solve from `start`.
  void diagnoseSlipDirections(ShiftSolution& failed, int& attempts, const Eigen::VectorXd& start);
  /// min T's rung after the homotopy with the steady end: min T with the sync end from the linear guess, then, where it converges, min T from its two phases joined
  /// (ShiftProblem::joinedAtSynchronisation), where that fails the steady end in two stages
  /// from the sync-ended min T, and where that fails too the diagnosis from the joined shift.
  /// Nothing where the sync-ended min T does not converge or its joined duration is not
  /// affordable.
  std::optional<ShiftSolution> fromSyncEnded(int& attempts);
  /// min T's rung for a shift that swaps two or more element pairs (StagePolicy: after the first
  /// two one-phase attempts, or first): in stages through the intermediate gears, best first
  /// (staged_shift_solver.hpp, within what is left of the budget, at most kStagedIterations per
  /// Ipopt run), the result where it converges or stops on an artificial bound; otherwise
  /// nothing, and `why` says by name which elements one phase did not swap and what the stages did.
  std::optional<ShiftSolution> inStages(int& attempts, std::string& why);
  static constexpr int kStagedIterations = 1000;
  /// The shift swaps two or more pairs and ends at the steady point: it may be made in stages.
  bool stageable() const;
  /// StagePolicy::Auto's rung (minTimeFromOnePhase, after its first two attempts).
  bool stagesAfterFirstAttempts() const;
  /// min T's ladder from the one-phase form's starts (minTime's documentation), under the
  /// verdict of minTimeFromLadder and StagePolicy::Always's staged solve.
  ShiftSolution minTimeFromOnePhase(const ShiftSolution* warm);
  /// minTimeInTwoStages without the checks of its start and the result's totals (min T's rung,
  /// fromSyncEnded); throws std::invalid_argument when the end leaves the engine free
  /// (ShiftProblem::engineEnd(), a power-off pedal shift: no steady point to reach).
  ShiftSolution solveInTwoStages(const ShiftSolution& sync);
  /// While set, transcribe() builds the problem with free slip directions (the diagnosis only).
  bool free_slip_directions_ = false;
  /// The settle duration's weight in min T with ShiftEnd::Sync (ShiftProblem::syncEnded): the
  /// tie-break, or 1 while solveInTwoStages solves.
  double settle_time_weight_ = ShiftProblem::kSettleTieBreak;
  /// What a sync-ended solve is for: only a start (it leaves the end-fuel branch as it found it),
  /// or the result (a usable one keeps the branch its end holds).
  enum class SyncSolve { Start, Result };
  /// min T with ShiftEnd::Sync and this settle weight, from the primal point of `from` (a
  /// solution in the sync end's layout) or, without one, from the sync end's linear guess;
  /// leaves the optimizer as it was but for the end-fuel branch of a usable Result; an
  /// UnsafeStepError (a given --substeps too few for the settle phase) is an InvalidProblem status.
  ShiftSolution solveEndingAtSync(double settle_time_weight, const ShiftSolution* from, int max_iterations, SyncSolve kind);
  /// While set, MUMPS factors without numerical pivoting (IpoptOptions::mumps_pivot_tolerance 0):
  /// min T's second attempt and the restarts of its ladder (see there).
  bool without_pivoting_ = false;

  ShiftProblem problem_;  // a copy (cheap: it shares its dynamics)
  ShiftSolveOptions options_;
  /// With ShiftEnd::Sync, min A settles over the settle duration of the min T it starts from
  /// (the front compares shifts over one horizon, the one the fastest shift needs), or over
  /// ShiftProblem::settleHorizon() when it starts from nothing.
  double settle_for_min_jerk_ = 0.0;
  /// A_max of ShiftObjective::JerkBoundedMinTime while jerkBoundedMinTimeFrom solves.
  double jerk_bound_ = ocp::kInfinity;
  double duration_upper_;  ///< a free duration's upper bound: the problem's, or a feasible shift's
};

}  // namespace atshift
