// "Hot paths allocate nothing": the NLP callbacks Ipopt calls every iteration (objective,
// gradient, constraints, Jacobian, Hessian of the Lagrangian) on a real shift problem, with a
// counting global operator new for this test executable.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/actuated_shift_problem.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "support/allocation_counter.hpp"
#include "support/test_paths.hpp"


namespace atshift {
namespace {

TEST(NoAllocation, NlpCallbacksOfAShiftProblem) {
  const Powertrain pt = loadPowertrain(testing::referencePowertrain());
  const GearTable& table = pt.gearTable();
  for (ShiftObjective objective : {ShiftObjective::MinTime, ShiftObjective::MinJerk, ShiftObjective::ZeroJerk}) {
    const ShiftProblem problem(pt, *table.findUpshift(pt.gearbox(), "1", "2"), 6.0);
    ocp::MultipleShooting nlp(problem.ocp(objective, 0.25), {20, 4});
    Eigen::VectorXd w = nlp.pack(problem.linearGuess(20, 0.25));
    Eigen::VectorXd grad(nlp.numVariables()), g(nlp.numConstraints()), jac(nlp.jacobianRows().size()),
        hess(nlp.hessianRows().size()), lambda = Eigen::VectorXd::Ones(nlp.numConstraints());
    double sink = nlp.objective(w);  // first call: every buffer exists afterwards
    const long before = testing::heapAllocations();
    for (int k = 0; k < 3; ++k) {
      w[nlp.timeIndex()] += 1e-3;  // a new point each time: no cache hit
      sink += nlp.objective(w);
      nlp.objectiveGradient(w, grad);
      nlp.constraints(w, g);
      nlp.jacobianValues(w, jac);
      nlp.hessianValues(w, 1.0, lambda, hess);
    }
    EXPECT_EQ(testing::heapAllocations() - before, 0) << toString(objective) << ": callbacks allocated";
    EXPECT_TRUE(std::isfinite(sink + grad.sum() + g.sum() + jac.sum() + hess.sum()));
  }
  // Pedal shifts: the final conditions' rows (quasi_steady_end.hpp) on both fuel branches.
  for (const auto& [from, to, pedal] : std::vector<std::tuple<std::string, std::string, double>>{{"2", "1", 1.0}, {"1", "2", 0.5}, {"1", "2", 0.0}}) {
    const ShiftProblem problem(pt, *table.findShift(pt.gearbox(), from, to), 6.0, 0.0, pedal);
    ocp::MultipleShooting nlp(problem.ocp(ShiftObjective::MinTime), {20, 4});
    ASSERT_TRUE(nlp.problem().final_conditions);
    Eigen::VectorXd w = nlp.pack(problem.linearGuess(20, 0.25));
    Eigen::VectorXd grad(nlp.numVariables()), g(nlp.numConstraints()), jac(nlp.jacobianRows().size()),
        hess(nlp.hessianRows().size()), lambda = Eigen::VectorXd::Ones(nlp.numConstraints());
    double sink = nlp.objective(w);
    nlp.constraints(w, g);  // the final conditions' first evaluation
    const long before = testing::heapAllocations();
    for (int k = 0; k < 3; ++k) {
      w[nlp.timeIndex()] += 1e-3;
      sink += nlp.objective(w);
      nlp.objectiveGradient(w, grad);
      nlp.constraints(w, g);
      nlp.jacobianValues(w, jac);
      nlp.hessianValues(w, 1.0, lambda, hess);
    }
    EXPECT_EQ(testing::heapAllocations() - before, 0) << from << "-" << to << " pedal " << pedal << ": callbacks allocated";
    EXPECT_TRUE(std::isfinite(sink + grad.sum() + g.sum() + jac.sum() + hess.sum()));
  }
  // Under pressure control (docs/model.md §19): the fill, torque and inertia phases' actuated
  // stage functions, the breakaway and end conditions (StateOnlyRows, StackedConditions), at
  // road load and with a pedal (the quasi-steady end lifted into the actuated state).
  const Powertrain actuated = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler-actuated.yaml");
  for (const std::optional<double> pedal : {std::optional<double>(), std::optional<double>(0.5)}) {
    const ShiftProblem shift(actuated, *actuated.gearTable().findShift(actuated.gearbox(), "1", "2"), 6.0, 0.0, pedal);
    const ActuatedShiftProblem problem(shift);
    const ActuatedShiftProblem::Grid grid{6, 8, 12, 4};
    ocp::MultiPhaseShooting nlp(problem.minTime(grid));
    // At the torque-controlled min T's pressures (a linear guess's torques drive a pedal shift's
    // speeds out of every table within the first interval, and NaN would spread).
    const ShiftSolution reference = ShiftOptimizer(shift, ShiftSolveOptions{}).minTime();
    Eigen::VectorXd w = nlp.pack(problem.guessFrom(reference.grid, 0.02, grid));
    Eigen::VectorXd grad(nlp.numVariables()), g(nlp.numConstraints()), jac(nlp.jacobianRows().size()),
        hess(nlp.hessianRows().size()), lambda = Eigen::VectorXd::Ones(nlp.numConstraints());
    double sink = nlp.objective(w);
    nlp.constraints(w, g);
    const long before = testing::heapAllocations();
    for (int k = 0; k < 3; ++k) {
      w[nlp.timeIndex(problem.inertiaPhase())] += 1e-3;
      w[nlp.timeIndex(problem.torquePhase())] += 1e-4;
      sink += nlp.objective(w);
      nlp.objectiveGradient(w, grad);
      nlp.constraints(w, g);
      nlp.jacobianValues(w, jac);
      nlp.hessianValues(w, 1.0, lambda, hess);
    }
    EXPECT_EQ(testing::heapAllocations() - before, 0) << "actuated 1-2" << (pedal ? " with a pedal" : "") << ": callbacks allocated";
    EXPECT_TRUE(std::isfinite(sink + grad.sum() + g.sum() + jac.sum() + hess.sum()))
        << sink << " " << grad.sum() << " " << g.sum() << " " << jac.sum() << " " << hess.sum() << " " << w.sum()
;
  }
  const long probe = testing::heapAllocations();
  auto* p = new std::vector<double>(3);
  EXPECT_GT(testing::heapAllocations(), probe);  // the counter works
  delete p;
}

}  // namespace
}  // namespace atshift
