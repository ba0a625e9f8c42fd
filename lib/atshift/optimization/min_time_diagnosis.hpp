#pragma once
// What min T says where its ladder (min_time_ladder.hpp) found no shift (docs/model.md §17):
//
//   diagnoseSlipDirections   the shift solved once more under the friction law alone,
//                            tau·slip <= 0, instead of fixed slip directions: a superset of the
//                            shifts of this form. Where its optimum keeps every slip on its side
//                            it is one of them (min T from it); where a slip changes sign, the
//                            optimum needs what this form cannot represent (not representable,
//                            the element named).
//   judgeLocalInfeasibility  Ipopt's local infeasibility judged by the minimum-violation problem
//                            (ocp/elastic_nlp.hpp: limits, capacities and end under an l1
//                            penalty, the dynamics kept): a positive least violation at a
//                            duration inside those admitted is Infeasible, with the largest
//                            violations named; one on the longest duration widens the durations
//                            (a verdict is never the bound's); a feasible point is min T's start
//                            once more; otherwise no verdict, a failure of the method.

#include <string>

#include "atshift/optimization/shift_solver.hpp"

namespace atshift {

/// `failed` becomes min T from the relaxed optimum, or not representable, or stays as it was.
void diagnoseSlipDirections(ShiftSolver& solver, ShiftSolution& failed, int& attempts, const Eigen::VectorXd& start);

/// `failed` (LocalInfeasibility) becomes Infeasible with its reason, or min T from a feasible
/// point found, or keeps its status with the reason there is no verdict.
void judgeLocalInfeasibility(ShiftSolver& solver, ShiftSolution& failed, int& attempts);

/// The slipping elements whose slip is against its direction (ShiftProblem::slipSigns) at a node
/// of `grid` by more than kSlipSignTolerance of its largest size (at least 1 rad/s), named with
/// both sizes; "" when there is none. What makes a relaxed optimum not representable.
std::string slipsAgainstTheirDirections(const ShiftProblem& problem, const ocp::GridTrajectory& grid);
constexpr double kSlipSignTolerance = 1e-6;

}  // namespace atshift
