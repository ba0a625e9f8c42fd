#pragma once
// The files of one solved shift in a directory, as `optimize` and `pareto` write them: the
// trajectory, summary.json and the plots, under torque control (shift_report.hpp) or under
// pressure control (actuated_shift_report.hpp). A solve that did not converge leaves its status
// in summary.json and its last iterate under a name that says so, and no plots: nothing that
// looks like an optimal transient.
#include <string>
#include <vector>

#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift {

/// Removes dir/<name> for each name that exists. An InputError naming the command line's --out
/// when one cannot be removed (the CLI's output directory is the only caller's).
void removeStaleFiles(const std::string& dir, const std::vector<std::string>& names);

/// trajectory.csv (last-iterate-trajectory.csv when it did not converge), commands.csv (when it
/// converged), summary.json and the plots of a shift under pressure control, after removing what
/// an earlier run left under those names.
void writeActuatedSolution(const std::string& dir, const ActuatedShiftProblem& problem, const ActuatedShiftSolution& s,
                           const ActuatedShiftSolveOptions& options, bool plots);

/// <stem>trajectory.csv (<stem>last-iterate-trajectory.csv when it did not converge),
/// <stem>summary.json (with the end's definition when given) and, when converged and asked for,
/// the plots.
void writeSolution(const std::string& dir, const std::string& stem, const ShiftProblem& problem, const ShiftSolution& s,
                   const ShiftSolveOptions& options, const std::string& end_definition, bool plots);

}  // namespace atshift
