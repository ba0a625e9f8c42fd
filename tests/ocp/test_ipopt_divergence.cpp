// IpoptOptions::diverging_dual_infeasibility: a solve whose multipliers diverge is abandoned
// (NumericalFailure, with the reason), and a healthy solve is not touched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "one_square_nlp.hpp"

namespace atshift::ocp {
namespace {

using test_nlp::OneSquare;

TEST(IpoptDivergence, ASolveAboveTheThresholdForTheGivenIterationsInARowIsAbandonedWithTheReason) {
  // Ipopt reaches x = -1e-4 (within its constraint tolerance) in about 20 iterations, with the
  // scaled dual infeasibility near 0.33 over most of them: a threshold of 0.1 stands in for a
  // diverging solve's 1e10.
  OneSquare degenerate(1.0, 0.0);
  IpoptOptions options;
  std::vector<double> dual;
  options.on_iteration = [&](const IterationReport& r) { dual.push_back(r.dual_infeasibility); };
  const SolverResult patient = solveWithIpopt(degenerate, Eigen::VectorXd::Constant(1, 1.0), options);
  ASSERT_EQ(patient.status, SolveStatus::Optimal) << patient.solver_message;
  ASSERT_GT(patient.iterations, 10);
  int longest = 0;  // the longest run above 0.1 of the unabandoned solve
  for (int i = 0, run = 0; i < static_cast<int>(dual.size()); ++i) longest = std::max(longest, run = dual[i] > 0.1 ? run + 1 : 0);
  ASSERT_GE(longest, 6);
  options.on_iteration = {};
  options.diverging_dual_infeasibility = 0.1;
  options.diverging_iterations = 5;
  const SolverResult r = solveWithIpopt(degenerate, Eigen::VectorXd::Constant(1, 1.0), options);
  EXPECT_EQ(r.status, SolveStatus::NumericalFailure) << toString(r.status);
  EXPECT_NE(r.solver_message.find("abandoned: dual infeasibility above 0.1 for 5 iterations in a row"), std::string::npos)
      << r.solver_message;
  EXPECT_LT(r.iterations, patient.iterations);
  EXPECT_TRUE(std::isfinite(r.primal[0]));
  // In a row, not in total: a threshold that the unabandoned solve crosses in more than one
  // run, and a count above its longest run but not above its total, never abandons.
  double threshold = 0.0;
  int longest_run = 0, total = 0;
  for (const double candidate : dual) {
    int run = 0, longest_here = 0, total_here = 0;
    for (const double d : dual) {
      run = d > candidate ? run + 1 : 0;
      longest_here = std::max(longest_here, run);
      total_here += d > candidate;
    }
    if (total_here > longest_here + 1 && longest_here >= 1) {
      threshold = candidate;
      longest_run = longest_here;
      total = total_here;
      break;
    }
  }
  ASSERT_GT(total, longest_run + 1) << "no threshold crossed in two runs";
  options.diverging_dual_infeasibility = threshold;
  options.diverging_iterations = longest_run + 1;
  const SolverResult again = solveWithIpopt(degenerate, Eigen::VectorXd::Constant(1, 1.0), options);
  EXPECT_EQ(again.status, SolveStatus::Optimal) << again.solver_message;
  EXPECT_EQ(again.iterations, patient.iterations);
}

TEST(IpoptDivergence, AnInfeasibleProblemKeepsItsVerdictAtTheShiftOptimizersThreshold) {
  // x² <= -1 has no feasible point. Ipopt's way to that verdict passes through dual
  // infeasibilities up to 2e17 (iterations 3 to 30, in runs above 1e10 of 2 and 9), then its
  // restoration phase: at the shift optimizer's setting (above 1e10 for 10 iterations in a row,
  // ShiftSolveOptions) the verdict stands; at 5 in a row the solve would be abandoned.
  OneSquare infeasible(1.0, -1.0);
  IpoptOptions options;
  options.diverging_dual_infeasibility = 1e10;
  options.diverging_iterations = 10;
  EXPECT_EQ(solveWithIpopt(infeasible, Eigen::VectorXd::Constant(1, 1.0), options).status, SolveStatus::LocalInfeasibility);
  options.diverging_iterations = 5;
  EXPECT_EQ(solveWithIpopt(infeasible, Eigen::VectorXd::Constant(1, 1.0), options).status, SolveStatus::NumericalFailure);
}

TEST(IpoptDivergence, AHealthySolveIsNotAbandoned) {
  OneSquare healthy(1.0, 1.0);
  IpoptOptions options;
  options.diverging_dual_infeasibility = 1e3;  // no iteration of this solve comes near
  options.diverging_iterations = 1;
  const SolverResult r = solveWithIpopt(healthy, Eigen::VectorXd::Constant(1, 0.5), options);
  EXPECT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  EXPECT_NEAR(r.primal[0], -1.0, 1e-7);
  EXPECT_NEAR(r.constraint_multipliers[0], 0.5, 1e-6);
}

}  // namespace
}  // namespace atshift::ocp
