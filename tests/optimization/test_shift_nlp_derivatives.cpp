// The NLP handed to Ipopt for real shift problems: gradient, Jacobian and Hessian of the
// Lagrangian against finite differences, for a one-element swap (1-2) and a two-element swap
// (2-3), their downshifts, and pedal shifts with quasi-steady ends, with every objective (min T,
// min A, zero jerk), at a perturbed guess.
#include <gtest/gtest.h>

#include <optional>
#include <random>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

TEST(ShiftNlpDerivatives, ExactDerivativesMatchFiniteDifferences) {
  const Powertrain pt = loadPowertrain(testing::referencePowertrain());
  const GearTable& table = pt.gearTable();
  std::mt19937 generator(99);
  // Upshifts and their downshifts at road load; pedal shifts (quasi-steady ends: the final
  // conditions' rows), power-on and power-off, on both branches of the end fuel.
  struct Case {
    std::string from, to;
    std::optional<double> pedal;
  };
  for (const auto& [from, to, pedal] : std::vector<Case>{{"1", "2", {}}, {"2", "3", {}}, {"2", "1", {}}, {"3", "2", {}},
                                                         {"2", "1", 1.0}, {"1", "2", 0.0}, {"3", "2", 0.5}}) {
    const ShiftProblem problem(pt, *table.findShift(pt.gearbox(), from, to), 6.0, 0.0, pedal);
    for (ShiftObjective objective : {ShiftObjective::MinTime, ShiftObjective::MinJerk, ShiftObjective::ZeroJerk}) {
      SCOPED_TRACE(from + "-" + to + (pedal ? " pedal " + std::to_string(*pedal) : " road load") + " " + toString(objective));
      ocp::MultipleShooting nlp(problem.ocp(objective, 0.25), {3, 2});
      testing::expectExactShiftNlpDerivatives(nlp, problem.linearGuess(3, 0.25), generator);
    }
  }
}

}  // namespace
}  // namespace atshift
