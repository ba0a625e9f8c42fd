#pragma once
// The files of one solved shift, or of one front, in a directory, as `optimize` and `pareto`
// write them: the trajectory, summary.json and the plots, under torque control (shift_report.hpp)
// or under pressure control (actuated_shift_report.hpp), as the result says. Each reads the
// result (shift_result.hpp) and computes nothing. A solve that did not converge leaves its status
// in summary.json and its last iterate under a name that says so, and no plots: nothing that
// looks like an optimal transient.
#include <string>
#include <vector>

#include "atshift/optimization/shift_result.hpp"

namespace atshift {

/// Removes dir/<name> for each name that exists. An InputError naming the command line's --out
/// when one cannot be removed (the CLI's output directory is the only caller's).
void removeStaleFiles(const std::string& dir, const std::vector<std::string>& names);

/// trajectory.csv (last-iterate-trajectory.csv when it did not converge), summary.json (with the
/// end's definition of a zero-jerk result) and, when converged and asked for, the plots. Under
/// pressure control also commands.csv (when converged), after removing what an earlier run left
/// under those names (a stale commands.csv would replay another shift). The directory must exist.
/// std::invalid_argument for a result that does not carry its control's solution.
void writeShiftResult(const std::string& dir, const ShiftResult& result, bool plots);

/// point-<i>-trajectory.csv (or point-<i>-last-iterate-trajectory.csv) of every point, front.csv
/// and front.png when every point converged, the plots of min T, the compromise and min A (under
/// pressure control of the compromise), and summary.json with every point's summary.
void writeShiftFront(const std::string& dir, const ShiftFront& front, bool plots);

}  // namespace atshift
