#include "atshift/optimization/shift_solve_options.hpp"

#include <algorithm>
#include <cmath>

namespace atshift {

const char* toString(ShiftEnd end) { return end == ShiftEnd::Sync ? "sync" : "steady"; }

int substepsFor(const ShiftProblem& problem, const ShiftSolveOptions& options, double duration) {
  if (options.substeps > 0) return options.substeps;
  const double steps = duration / (options.intervals * problem.largestSafeStep(duration));
  return std::max(ShiftSolveOptions::kMinimumSubsteps, static_cast<int>(std::ceil(steps)));
}

double longestForGivenSubsteps(const ShiftProblem& problem, const ShiftSolveOptions& options) {
  return options.substeps > 0 ? problem.longestResolvedDuration(options.intervals * options.substeps) : ocp::kInfinity;
}

}  // namespace atshift
