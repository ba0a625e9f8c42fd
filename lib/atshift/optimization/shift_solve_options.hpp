#pragma once
// The settings of a shift's solves (shift_optimizer.hpp): where the shift ends, whether a skip
// shift is made in stages, the grid, the RK4 steps and their rule (docs/model.md §17), Ipopt's
// settings and the time budget of one result.

#include <stdexcept>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/optimization/shift_problem.hpp"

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
  /// an attempt whose dual infeasibility climbs without bound otherwise spends a whole budget at
  /// ever dearer iterations; abandoned, it leaves the budget to the next rung of min T's ladder
  /// and to the diagnosis. The Hessian regularisation is capped
  /// (IpoptOptions::max_hessian_perturbation): past 1e10 the attempt goes to Ipopt's restoration
  /// phase, where uncapped its regularised KKT systems make MUMPS reallocate its workspace again
  /// and again (benchmarks/RESULTS.md, "Robustness sweeps").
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

}  // namespace atshift
