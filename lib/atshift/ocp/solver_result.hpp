#pragma once
// The outcome of an NLP solve, as a value: callers and tests inspect it; a solver that does
// not converge is a status here, never an exception.

#include <Eigen/Core>
#include <string>

namespace atshift::ocp {

enum class SolveStatus {
  Optimal,              ///< Ipopt: Solve_Succeeded
  AcceptableLevel,      ///< Ipopt: Solved_To_Acceptable_Level
  /// Ipopt: Infeasible_Problem_Detected. Its restoration phase converged to a point of least
  /// infeasibility from where it started: no feasible point was found, which is a failure of the
  /// method, not a property of the problem.
  LocalInfeasibility,
  /// The problem has no feasible point, with evidence: a minimum-violation problem (elastic_nlp.hpp)
  /// solved to optimality leaves a positive violation, or a closed-form condition fails (a gear
  /// that cannot hold its end point). Set by the caller who has the evidence, never by the adapter.
  Infeasible,
  MaximumIterations,
  MaximumTime,
  Interrupted,          ///< stopped on request (Ctrl-C or a callback)
  NumericalFailure,     ///< restoration failure, error in step computation, diverging iterates, ...
  InvalidProblem,       ///< invalid problem definition or option, not enough degrees of freedom
  /// The solver converged, but onto a bound that the caller set for the solver's sake (a
  /// duration limit), not one of the problem's physics: not an optimum of the real problem.
  AtArtificialBound,
};

const char* toString(SolveStatus status);
/// Optimal or acceptable.
inline bool converged(SolveStatus s) { return s == SolveStatus::Optimal || s == SolveStatus::AcceptableLevel; }

struct SolverResult {
  SolveStatus status = SolveStatus::InvalidProblem;
  std::string solver_message;   ///< the solver's own word for its return
  int iterations = 0;
  double objective = 0.0;
  Eigen::VectorXd primal;       ///< w
  Eigen::VectorXd constraint_multipliers, lower_bound_multipliers, upper_bound_multipliers;
  double constraint_violation = 0.0;  ///< max over constraints and bounds, unscaled
  double wall_time = 0.0;       ///< whole solve [s]
  double cpu_time = 0.0;        ///< whole solve, the solving thread's CPU time [s]
  double callback_time = 0.0;   ///< inside the NLP's evaluations [s]
  int callback_calls = 0;
};

}  // namespace atshift::ocp
