// The evidence behind "infeasible" for a shift (infeasibility_verdict.hpp): the closed-form check
// of the ends against the gears' statics, and the minimum-violation problem (ocp/elastic_nlp.hpp)
// on a real shift's transcription, its violated items named in the powertrain's terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "atshift/ocp/elastic_nlp.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using InfeasibilityVerdict = testing::ReferencePowertrainTest;

Powertrain withCapacity(const Powertrain& pt, const std::string& element, double capacity) {
  Powertrain weak = pt;
  Gearbox box = weak.gearbox();
  box.elements[box.findElement(element)].capacity = capacity;
  weak.setGearbox(box);
  return weak;
}

TEST_F(InfeasibilityVerdict, AStartGearThatCannotHoldItsSteadyPointIsNamedAtTheStart) {
  // 1-2 at 6 km/h: B5 is held in gear 1 (off-going); at 100 N·m it cannot hold gear 1's steady
  // point, whose B5 reaction the gear's statics give (steadyOperatingPoint, independently).
  const Powertrain weak = withCapacity(*powertrain, "B5", 100.0);
  const Shift& up = shift("1", "2");
  const ShiftProblem problem(weak, up, 6.0);
  const std::string why = endsBeyondCapacity(problem);
  const OperatingPoint start = steadyOperatingPoint(weak, up.from, 6.0);
  const std::vector<int>& engaged = weak.gearbox().gears[up.from].engaged;
  const int B5 = weak.gearbox().findElement("B5");
  const double hold = std::abs(start.reaction_torques[std::find(engaged.begin(), engaged.end(), B5) - engaged.begin()]);
  ASSERT_GT(hold, 100.0);
  EXPECT_NE(why.find("B5 must hold"), std::string::npos) << why;
  EXPECT_NE(why.find("(the shift's start), its capacity is 100 N·m"), std::string::npos) << why;
}

TEST_F(InfeasibilityVerdict, TheLeastViolationOfAShiftWithATooWeakOnComingElementNamesWhatMustGive) {
  // K3 at 300 N·m cannot hold gear 2's steady end: with the end fixed there, the minimum-
  // violation problem of min T (N = 10) leaves a violation, and what it names is the powertrain's:
  // an element's torque or reaction, the end state, a limit, at a time within the shift.
  const Powertrain weak = withCapacity(withoutLoadLimits(*powertrain), "K3", 300.0);
  const ShiftProblem problem(weak, shift("1", "2"), 6.0);
  const int N = 10;
  ocp::MultipleShooting nlp(problem.ocp(ShiftObjective::MinTime), {N, 4});
  const ocp::MinimumViolation least =
      ocp::solveMinimumViolation(nlp, nlp.pack(problem.linearGuess(N, problem.timeScale())), ocp::IpoptOptions{});
  ASSERT_TRUE(least.evidence()) << ocp::toString(least.solver.status) << ", total " << least.total;
  // At a duration inside the admitted ones: the violation is the shift's, not the bound's.
  const double t_final = least.w[nlp.timeIndex()];
  EXPECT_GT(t_final, problem.durationLower() * (1.0 + 1e-6));
  EXPECT_LT(t_final, problem.durationUpper() * (1.0 - 1e-6));
  for (const ocp::ElasticItem& item : least.violated) {
    const std::string text = describeViolation(problem, nlp, item, t_final);
    EXPECT_EQ(text.find("row "), std::string::npos) << text;  // a name, not an index
    EXPECT_NE(text.find("the least violation leaves it at"), std::string::npos) << text;
  }
  const std::string first = describeViolation(problem, nlp, least.violated.front(), t_final);
  std::printf("least violation %.4g at %.4g s, %zu items; the largest: %s\n", least.total, t_final,
              least.violated.size(), first.c_str());
}

TEST_F(InfeasibilityVerdict, OutputsStatesAndControlsAreNamedByElementAndBody) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  const PowertrainDynamics& m = problem.model();
  const int nx = m.nx();
  const OutputLayout& y = m.outputs();
  const Gearbox& box = m.powertrain().gearbox();
  EXPECT_EQ(shiftStateName(m, 0), "the engine speed [rad/s]");
  EXPECT_EQ(shiftControlName(m, 0), "the fuel [mg]");
  EXPECT_EQ(shiftControlName(m, 1), box.elements[m.slipping()[0]].name + "'s torque [N·m]");
  EXPECT_EQ(shiftOutputName(m, nx + y.slip(0)), box.elements[m.slipping()[0]].name + "'s slip [rad/s]");
  EXPECT_EQ(shiftOutputName(m, nx + y.reactionTorque(0)), box.elements[m.locked()[0]].name + "'s reaction [N·m]");
  EXPECT_EQ(shiftOutputName(m, nx + y.toothForce(1)), "gearset " + box.gearsets[1].name + "'s tooth force");
  EXPECT_EQ(shiftOutputName(m, nx + y.wheelTorque()), "the drive-shaft torque [N·m]");
}

}  // namespace
}  // namespace atshift
