// What the shift problem's formulation must not do (issue 10): idle end intervals, friction
// broken between the nodes, limits and guesses tuned to one vehicle, an RK4 step that does not
// resolve the fastest mode, and a synchronisation time that is not what the slips say.
#include <gtest/gtest.h>

#include <complex>

#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

struct Loaded {
  explicit Loaded(const std::string& path)
      : powertrain(loadPowertrain(path)), table(powertrain.gearTable()) {}
  const Shift& shift(const std::string& from, const std::string& to) const {
    return *table.findUpshift(powertrain.gearbox(), from, to);
  }
  Powertrain powertrain;
  GearTable table;
};

const Loaded& reference() {
  static const Loaded loaded(testing::referencePowertrain());
  return loaded;
}

ShiftSolveOptions withIntervals(int intervals) {
  ShiftSolveOptions options;
  options.intervals = intervals;
  return options;
}

/// The fewest RK4 substeps per interval (1..99; 0 if none) whose step resolves the problem's
/// fastest mode beyond `duration` on `intervals` intervals: a given M that caps a free duration
/// just above it.
int substepsResolvingBeyond(const ShiftProblem& problem, int intervals, double duration) {
  for (int M = 1; M < 100; ++M)
    if (problem.longestResolvedDuration(intervals * M) > duration) return M;
  return 0;
}

TEST(ShiftFormulation, TheFirstAndLastIntervalsAreNotIdle) {
  // With f(x_0, u_0) = 0 and f(x_N, u_{N-1}) = 0 imposed, piecewise-constant controls froze the
  // states over both end intervals (docs/model.md §15). Now the states move on both.
  for (const auto& [from, to, speed] : {std::make_tuple("1", "2", 6.0), std::make_tuple("4", "5", 15.0)}) {
    SCOPED_TRACE(std::string(from) + "-" + to);
    const ShiftProblem problem(reference().powertrain, reference().shift(from, to), speed);
    const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
    ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal);
    const int N = static_cast<int>(s.grid.U.cols());
    const ocp::OcpProblem ocp = problem.ocp(ShiftObjective::MinTime);
    auto change = [&](int a, int b) {
      return ((s.grid.X.col(b) - s.grid.X.col(a)).cwiseQuotient(ocp.x_scale)).cwiseAbs().maxCoeff();
    };
    double mean = 0.0;
    for (int k = 0; k < N; ++k) mean += change(k, k + 1) / N;
    EXPECT_GT(change(0, 1), 0.05 * mean) << "first interval";
    EXPECT_GT(change(N - 1, N), 0.05 * mean) << "last interval";
  }
}

TEST(ShiftFormulation, MinTimeIsMeshConvergedFromFiftyToTwoHundredIntervals) {
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.0);
  const ShiftSolution coarse = ShiftOptimizer(problem, withIntervals(50)).minTime();
  const ShiftSolution fine = ShiftOptimizer(problem, withIntervals(200)).minTime();
  ASSERT_TRUE(coarse.converged() && fine.converged());
  EXPECT_LT(std::abs(coarse.duration / fine.duration - 1.0), 0.01) << coarse.duration << " against " << fine.duration;
}

TEST(ShiftFormulation, EveryUpshiftSolvesMinTimeWithFrictionHoldingAtEveryRk4Step) {
  // Every upshift of the reference box, 2-3 and 7-8 among them, which swap two elements each:
  // optimal, and sigma·slip >= 0 and sigma·tau <= 0 at every RK4 step point of the solution (the
  // samples are those points), so no element ever motors: -tau·slip >= 0 to round-off.
  const std::vector<double> speeds{6, 6, 8, 15, 15, 20, 25, 30};
  ASSERT_EQ(reference().table.upshifts.size(), speeds.size());
  for (std::size_t i = 0; i < reference().table.upshifts.size(); ++i) {
    const ShiftProblem problem(reference().powertrain, reference().table.upshifts[i], speeds[i]);
    SCOPED_TRACE(problem.label());
    const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
    ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.statusName() << ": " << s.message;
    EXPECT_GT(s.duration, 0.01);
    EXPECT_LE(s.solver.constraint_violation, 1e-6);
    const PowertrainDynamics& m = problem.model();
    for (int k = 0; k < m.state().s; ++k) {
      const double sigma = problem.slipSigns()[k];
      const double capacity = reference().powertrain.gearbox().elements[m.slipping()[k]].capacity;
      double worst_slip = 0.0, worst_power = 0.0;
      for (std::size_t j = 0; j < s.trajectory.t.size(); ++j) {
        worst_slip = std::min(worst_slip, sigma * s.trajectory.y(m.outputs().slip(k), static_cast<Eigen::Index>(j)));
        worst_power = std::min(worst_power, s.trajectory.y(m.outputs().dissipatedPower(k), static_cast<Eigen::Index>(j)));
        EXPECT_LE(sigma * s.trajectory.u(1 + k, static_cast<Eigen::Index>(j)), 1e-6 * capacity);
      }
      EXPECT_GE(worst_slip, -1e-7) << "element " << k;
      EXPECT_GE(worst_power, -1e-7 * capacity) << "element " << k;
    }
    // And between the stage points: the simulator's replay of the same torques (adaptive, steps
    // ending at every control jump) reproduces the nodes and finds no element that motors by
    // more than 1e-4 of what it dissipates.
    EXPECT_TRUE(s.replay_message.empty()) << s.replay_message;
    EXPECT_LT(s.replay_state_error, 1e-6);
    EXPECT_LT(s.worstNegativeDissipationFraction(), 1e-4);
  }
}

TEST(ShiftFormulation, DurationLimitsFollowTheShiftsOwnTimeScale) {
  // The hauler's shifts last tenths of a second, the light car's less; neither may end on a
  // limit, and the guess (the time scale) is within a factor of a few of the optimum.
  const Loaded car(testing::dataPath("powertrain/light_car.yaml"));
  for (const auto& [loaded, from, to, speed] :
       {std::make_tuple(&reference(), "1", "2", 6.0), std::make_tuple(&reference(), "4", "5", 15.0),
        std::make_tuple(&car, "1", "2", 20.0), std::make_tuple(&car, "3", "4", 40.0)}) {
    const ShiftProblem problem(loaded->powertrain, loaded->shift(from, to), speed);
    SCOPED_TRACE(problem.label());
    const ShiftSolution s = ShiftOptimizer(problem, withIntervals(30)).minTime();
    ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
    EXPECT_GT(s.duration, 2.0 * problem.durationLower());
    EXPECT_LT(s.duration, 0.5 * problem.durationUpper());
    EXPECT_GT(problem.timeScale(), s.duration / 5.0);
    EXPECT_LT(problem.timeScale(), s.duration * 5.0);
  }
}

TEST(ShiftFormulation, APowerOffUpshiftsTimeScaleHasTheShaftsPaceAndItsFirstAttemptSolves) {
  // With the engine free (no fuel demanded) the time scale is at least a quarter of the shaft's
  // period: the start's rates alone (1.4 ms for the hauler's 1-2 at 6 km/h, against an optimum
  // of 82 ms) bounded the duration below the optimum, and each such shift paid for failed
  // attempts first.
  const Loaded car(testing::gearboxPath("passenger-car-8hp70.yaml"));
  for (const auto& [loaded, from, to, speed] :
       {std::make_tuple(&reference(), "1", "2", 6.0), std::make_tuple(&reference(), "4", "5", 15.0),
        std::make_tuple(&car, "1", "2", 20.0), std::make_tuple(&car, "3", "4", 40.0)}) {
    // Without the load limits: where one binds, its rows' solve is a second run of the same
    // attempt (ShiftOptimizer::solveOnce), and this test counts runs.
    const ShiftProblem problem(withoutLoadLimits(loaded->powertrain), loaded->shift(from, to), speed, 0.0, 0.0);
    SCOPED_TRACE(problem.label());
    ASSERT_EQ(problem.engineEnd(), EngineEnd::Free);
    const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
    ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
    EXPECT_EQ(s.attempts, 1);
    EXPECT_GT(s.duration, 2.0 * problem.durationLower());
    EXPECT_LT(s.duration, 0.5 * problem.durationUpper());
    // Within a factor of 10 (measured: the car's 1-2 takes 8.7 time scales; the hauler's 4-5 0.8).
    EXPECT_GT(problem.timeScale(), s.duration / 10.0);
    EXPECT_LT(problem.timeScale(), s.duration * 10.0);
    EXPECT_EQ(s.total_iterations, s.solver.iterations) << "one solve";
  }
}

TEST(ShiftFormulation, ATimeBudgetStopsEveryAttemptOfOneResultAndSaysSo) {
  // ShiftSolveOptions::time_budget covers all of min T's attempts together, in CPU time: a budget
  // far below one solve's cost ends the first attempt by its CPU limit and skips the rest of the
  // ladder; the result is MaximumTime with the reason, and its totals stay near the budget. The
  // next result gets a budget of its own, and without one the same shift solves.
  const ShiftProblem problem(reference().powertrain, reference().table.upshifts[0], 6.0);
  ShiftSolveOptions options;
  options.time_budget = 1e-3;
  ShiftOptimizer budgeted(problem, options);
  for (int result = 0; result < 2; ++result) {
    const ShiftSolution s = budgeted.minTime();
    EXPECT_EQ(s.solver.status, ocp::SolveStatus::MaximumTime) << s.message;
    EXPECT_NE(s.message.find("time budget"), std::string::npos) << s.message;
    EXPECT_LT(s.total_solve_time, 0.5) << "the ladder stopped";
    EXPECT_GT(s.total_cpu_time, 1e-3) << "the budget is spent in CPU time";
    EXPECT_LT(s.total_cpu_time, 0.5);
    EXPECT_LE(s.attempts, 2);
    // The count the message gives is the result's.
    EXPECT_NE(s.message.find("ran out after " + std::to_string(s.attempts) + " attempt"), std::string::npos) << s.message;
    EXPECT_EQ(s.message.find("time budget"), s.message.rfind("time budget")) << "said once: " << s.message;
  }
  const ShiftSolution free = ShiftOptimizer(problem, {}).minTime();
  EXPECT_EQ(free.solver.status, ocp::SolveStatus::Optimal);
  EXPECT_GT(free.total_solve_time, 1e-3) << "the budget was below one solve's cost";
}

TEST(ShiftFormulation, MinTimeFindsAShiftLongerThanItsTimeScalesBound) {
  // 7-8 at 1.8 km/h: the converter is near stall, and the shortest shift that returns to the
  // vehicle speed at the steady point takes about 19 time scales, near the bound of 20 that
  // the estimate gives. The first attempt fails; the homotopy (min-jerk at the bound, then at
  // three times it) finds a feasible shift and min T from it (without MUMPS's pivoting, as
  // every attempt after the first: to Ipopt's acceptable level). Independent check: min-jerk at
  // a slightly longer duration is feasible from the linear guess.
  const ShiftProblem problem(reference().powertrain, reference().shift("7", "8"), 1.8);
  ShiftOptimizer optimizer(problem, withIntervals(30));
  const ShiftSolution s = optimizer.minTime();
  ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status) << ": " << s.message;
  EXPECT_GT(s.attempts, 1);
  EXPECT_GT(s.duration, 10.0 * problem.timeScale());
  const ShiftSolution longer = ShiftOptimizer(problem, withIntervals(30)).minJerk(1.05 * s.duration);
  EXPECT_TRUE(longer.converged());
}

TEST(ShiftFormulation, AFrontEndNotReachedIsNotReportedOptimal) {
  // A tolerance no shift can meet, and a given M that resolves the fastest mode only up to a
  // little more than min T: the widening stops at that limit with min A still falling, and the
  // smoothest shift found is returned as at an artificial bound, saying so, never optimal.
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.0);
  const ShiftSolution t = ShiftOptimizer(problem, withIntervals(20)).minTime();
  ASSERT_TRUE(t.converged());
  ShiftSolveOptions options = withIntervals(20);
  options.jerk_tolerance_relative = 1e-30;
  options.substeps = substepsResolvingBeyond(problem, 20, 1.15 * t.duration);
  const double longest = problem.longestResolvedDuration(20 * options.substeps);
  ASSERT_LT(longest, 1.6 * t.duration);
  ShiftOptimizer optimizer(problem, options);
  const ShiftSolution fixed = optimizer.minTime();
  ASSERT_TRUE(fixed.converged());
  std::string definition;
  const ShiftSolution end = optimizer.endOfFront(fixed, &definition);
  EXPECT_EQ(end.solver.status, ocp::SolveStatus::AtArtificialBound) << ocp::toString(end.solver.status);
  EXPECT_NE(definition.find("end not found"), std::string::npos) << definition;
  EXPECT_EQ(end.message, definition);
  EXPECT_LE(end.duration, longest);
  EXPECT_LT(end.jerk_integral, 0.8 * fixed.jerk_integral);
}

// The end of the front by the search alone (the one-solve forms off), on 20 intervals, from `t`.
ShiftSolution endBySearch(const ShiftProblem& problem, const ShiftSolution& t, std::string* definition) {
  ShiftSolveOptions options = withIntervals(20);
  options.jerk_bounded_end = false;
  return ShiftOptimizer(problem, options).endOfFront(t, definition);
}

TEST(ShiftFormulation, WhereTheOffGoingElementMustDropItsTorqueTheFrontEndsAtTheJerkFloor) {
  // 6-7 at 13.875 km/h: the off-going element's holding torque in gear 6 has the sign of a motor
  // for the slip it must take, so without a torque phase it drops to zero at t = 0, and the
  // shift starts with a jerk that no duration removes. The front then ends at the shortest
  // shift within the tolerance of that floor, not at the search's limit.
  const ShiftProblem problem(reference().powertrain, reference().shift("6", "7"), 13.875);
  ASSERT_GT(problem.slipSigns()[0] * problem.initialControl()[1], 0.0);
  ShiftOptimizer optimizer(problem, withIntervals(20));
  const ShiftSolution t = optimizer.minTime();
  ASSERT_TRUE(t.converged()) << t.message;
  std::string definition;
  const ShiftSolution end = optimizer.endOfFront(t, &definition);
  ASSERT_EQ(end.solver.status, ocp::SolveStatus::Optimal) << definition;
  EXPECT_NE(definition.find("within tolerance of its floor"), std::string::npos) << definition;
  EXPECT_NE(definition.find("the floor in one min-jerk solve with the duration free"), std::string::npos) << definition;
  const double tolerance = ShiftSolveOptions{}.jerk_tolerance_relative * t.jerk_integral;
  EXPECT_GT(end.jerk_integral, 3.0 * tolerance);
  // The floor, min A with the duration free, is a minimum of min A over the duration: at fixed
  // durations 10 % either side of it min A is higher. The end lies the tolerance above it.
  const ShiftSolution floor = optimizer.jerkFloor(t, 8.0 * t.duration, 300);
  ASSERT_EQ(floor.solver.status, ocp::SolveStatus::Optimal) << floor.message;
  EXPECT_EQ(floor.objective, ShiftObjective::JerkFloor);
  EXPECT_NEAR(end.jerk_integral, floor.jerk_integral + tolerance, 1e-3 * tolerance);
  EXPECT_LT(end.duration, floor.duration);
  EXPECT_TRUE(end.at_jerk_floor);
  // Looking at the floor first (a map's chain, whose neighbouring cell had one) skips the bounded
  // solve that the floor makes infeasible: the same end in fewer iterations.
  std::string floor_first;
  const ShiftSolution direct = optimizer.endOfFront(t, &floor_first, {}, FrontEndFirst::AtFloor);
  ASSERT_EQ(direct.solver.status, ocp::SolveStatus::Optimal) << floor_first;
  EXPECT_EQ(floor_first, definition);
  EXPECT_TRUE(direct.at_jerk_floor);
  EXPECT_NEAR(direct.duration, end.duration, 1e-9 * end.duration);
  EXPECT_NEAR(direct.jerk_integral, end.jerk_integral, 1e-9 * end.jerk_integral);
  EXPECT_LT(direct.total_iterations, end.total_iterations);
  EXPECT_EQ(direct.attempts, end.attempts - 1);
  // The search's own floor (where the one-solve forms do not converge): the lowest min A tried,
  // refined by golden section, and the end bisected to the tolerance above it, near the
  // one-solve end and not at the floor's duration.
  std::string searched;
  const ShiftSolution by_search = endBySearch(problem, t, &searched);
  ASSERT_TRUE(by_search.converged()) << searched;
  EXPECT_NE(searched.find("within tolerance of its floor (floor"), std::string::npos) << searched;
  EXPECT_TRUE(by_search.at_jerk_floor);
  // (The bisection's bracket after 8 halvings is well inside 0.5 %; the floor lies 20 % longer.)
  EXPECT_NEAR(by_search.duration, end.duration, 5e-3 * end.duration);
  EXPECT_LE(by_search.jerk_integral, floor.jerk_integral + 2.0 * tolerance);
  for (double factor : {0.9, 1.1}) {
    const ShiftSolution beside = optimizer.minJerk(factor * floor.duration, &floor);
    ASSERT_TRUE(beside.converged()) << factor;
    EXPECT_GT(beside.jerk_integral, floor.jerk_integral) << factor;
  }
  // The floor is no matter of duration: four times longer, on a grid of the same step (longer
  // intervals would stretch the start), min A keeps most of the jerk. (The floor's value falls
  // with N, about 20 % from N = 20 to 200, at order one; the end's duration much less.)
  const ShiftSolution longer = ShiftOptimizer(problem, withIntervals(80)).minJerk(4.0 * end.duration);
  ASSERT_TRUE(longer.converged());
  EXPECT_GT(longer.jerk_integral, 0.7 * end.jerk_integral);
  EXPECT_GT(longer.jerk_integral, 10.0 * tolerance);
  // The end is where more time stops counting, not the smoothest shift: 20 % longer (about where
  // the floor lies) the jerk is lower by most of the tolerance, and by no more than it.
  const ShiftSolution later = optimizer.minJerk(1.2 * end.duration, &end);
  ASSERT_TRUE(later.converged());
  EXPECT_GT(end.jerk_integral, later.jerk_integral + 0.5 * tolerance);
  EXPECT_LE(end.jerk_integral, later.jerk_integral + 1.01 * tolerance);
  // And it is the shortest such shift: 10 % shorter, the jerk is higher.
  const ShiftSolution shorter = optimizer.minJerk(0.9 * end.duration, &end);
  ASSERT_TRUE(shorter.converged());
  EXPECT_GT(shorter.jerk_integral, end.jerk_integral);
  // The floor is the start: most of the jerk integral lies in the first tenth of the shift.
  const int jerk = problem.model().outputs().jerk();
  double start = 0.0;
  for (std::size_t j = 1; j < end.trajectory.t.size() && end.trajectory.t[j] <= 0.1 * end.duration; ++j) {
    const double a = end.trajectory.y(jerk, j - 1), b = end.trajectory.y(jerk, j);
    start += 0.5 * (a * a + b * b) * (end.trajectory.t[j] - end.trajectory.t[j - 1]);
  }
  EXPECT_GT(start, 0.7 * end.jerk_integral);
}

TEST(ShiftFormulation, TheFrontsEndInOneSolveIsTheShortestShiftTheBisectionBrackets) {
  // The end of the front as one jerk-bounded min T (the ε-constraint form) against the
  // bisection over min-jerk solves that it replaces, and against min A itself on either side.
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.85);
  ShiftOptimizer optimizer(problem, withIntervals(20));
  const ShiftSolution t = optimizer.minTime();
  ASSERT_TRUE(t.converged()) << t.message;
  const double tolerance = ShiftSolveOptions{}.jerk_tolerance_relative * t.shiftJerkIntegral();
  std::string definition;
  const ShiftSolution end = optimizer.endOfFront(t, &definition);
  ASSERT_EQ(end.solver.status, ocp::SolveStatus::Optimal) << definition;
  EXPECT_EQ(end.objective, ShiftObjective::JerkBoundedMinTime);
  EXPECT_NE(definition.find("in one jerk-bounded min T"), std::string::npos) << definition;
  // The bound is active (without it the optimum is min T): the jerk is the tolerance.
  EXPECT_NEAR(end.shiftJerkIntegral(), tolerance, 1e-4 * tolerance);
  EXPECT_GT(end.duration, 1.005 * t.duration);
  // The bisection finds the same duration to within its bracket (5 % of min T / 2^8), from above.
  std::string searched;
  const ShiftSolution found = endBySearch(problem, t, &searched);
  ASSERT_TRUE(found.converged()) << searched;
  EXPECT_NE(searched.find("min-jerk below tolerance"), std::string::npos) << searched;
  EXPECT_LE(end.duration, found.duration * (1.0 + 1e-6));
  EXPECT_GE(end.duration, found.duration - 0.05 * t.duration / 256.0 * 1.01);
  // Min A at fixed durations on either side of it: longer, the jerk is below the tolerance;
  // shorter, above it.
  const ShiftSolution longer = optimizer.minJerk(1.003 * end.duration, &end);
  const ShiftSolution shorter = optimizer.minJerk(0.997 * end.duration, &end);
  ASSERT_TRUE(longer.converged() && shorter.converged());
  EXPECT_LT(longer.shiftJerkIntegral(), tolerance);
  EXPECT_GT(shorter.shiftJerkIntegral(), tolerance);
  // One solve where the search took many.
  EXPECT_LT(2 * end.total_iterations, found.total_iterations);
  EXPECT_FALSE(end.at_jerk_floor);
  // A floor expected where there is none (a map's chain leaving a range of floors): the floor
  // solve finds none above the tolerance, and the end is the same shortest shift at the tolerance.
  std::string floor_first;
  const ShiftSolution direct = optimizer.endOfFront(t, &floor_first, {}, FrontEndFirst::AtFloor);
  ASSERT_EQ(direct.solver.status, ocp::SolveStatus::Optimal) << floor_first;
  EXPECT_EQ(floor_first, definition);
  EXPECT_FALSE(direct.at_jerk_floor);
  EXPECT_EQ(direct.attempts, end.attempts + 1);  // the floor, then the same bounded solve
  EXPECT_NEAR(direct.duration, end.duration, 1e-9 * end.duration);
  EXPECT_NEAR(direct.shiftJerkIntegral(), tolerance, 1e-4 * tolerance);
}

TEST(ShiftFormulation, LookingAtTheFloorFirstWhereNoneLiesInsideTheDurationsEndsAtTheTolerance) {
  // 1-2 at 6.85 km/h with a given M that resolves the fastest mode only up to about 1.1 min T:
  // min A with the duration free still falls at that limit, so no floor lies inside, and the
  // end is the bounded min T at the tolerance, solved after the floor (its end lies 2 % above
  // min T, inside the limit).
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.85);
  const ShiftSolution first = ShiftOptimizer(problem, withIntervals(20)).minTime();
  ASSERT_TRUE(first.converged());
  ShiftSolveOptions options = withIntervals(20);
  options.substeps = substepsResolvingBeyond(problem, 20, 1.08 * first.duration);
  ASSERT_LT(problem.longestResolvedDuration(20 * options.substeps), 1.3 * first.duration);
  ShiftOptimizer optimizer(problem, options);
  const ShiftSolution t = optimizer.minTime();
  ASSERT_TRUE(t.converged());
  const double tolerance = ShiftSolveOptions{}.jerk_tolerance_relative * t.shiftJerkIntegral();
  std::string definition, floor_first;
  const ShiftSolution end = optimizer.endOfFront(t, &definition);
  const ShiftSolution direct = optimizer.endOfFront(t, &floor_first, {}, FrontEndFirst::AtFloor);
  ASSERT_EQ(end.solver.status, ocp::SolveStatus::Optimal) << definition;
  ASSERT_EQ(direct.solver.status, ocp::SolveStatus::Optimal) << floor_first;
  EXPECT_EQ(end.attempts, 1);
  EXPECT_EQ(direct.attempts, 2);  // the floor (on the limit), then the bounded min T
  EXPECT_EQ(floor_first, definition);
  EXPECT_NE(definition.find("in one jerk-bounded min T"), std::string::npos) << definition;
  EXPECT_NEAR(direct.duration, end.duration, 1e-6 * end.duration);
  EXPECT_NEAR(direct.shiftJerkIntegral(), tolerance, 1e-4 * tolerance);
}

TEST(ShiftFormulation, AFailedWideningStepOfTheEndSearchIsHalvedNotDoubled) {
  // The end search widens the duration by doubling its excess over min T. A step whose solve
  // fails is too long a continuation step: the next one is shorter, from the longest converged
  // shift, never twice the failed one (which would start farther still from anything
  // converged). Few Ipopt iterations make some warm-started steps fail.
  const ShiftProblem problem(reference().powertrain, reference().shift("6", "7"), 13.875);
  const ShiftSolution t = ShiftOptimizer(problem, withIntervals(20)).minTime();
  ASSERT_TRUE(t.converged());
  ShiftSolveOptions options = withIntervals(20);
  options.ipopt.max_iterations = 12;
  options.jerk_bounded_end = false;  // the search itself
  ShiftOptimizer optimizer(problem, options);
  std::vector<std::pair<double, bool>> trials;  // duration, converged
  std::string definition;
  optimizer.endOfFront(t, &definition, [&](const std::string& line) {
    double T = 0.0;
    ASSERT_EQ(std::sscanf(line.c_str(), "end search T = %lf", &T), 1) << line;
    trials.emplace_back(T, line.find(", optimal,") != std::string::npos);
  });
  double longest = t.duration;  // the longest converged shift so far
  int failures = 0;
  for (const auto& [T, converged] : trials) {
    if (T <= longest) continue;  // inside the converged range: a floor or bisection solve
    const double first_step = 0.05 * t.duration;
    EXPECT_LE(T - t.duration, std::max(first_step, 2.0 * (longest - t.duration)) * (1.0 + 1e-5)) << T;
    if (converged) longest = T;
    else ++failures;
  }
  ASSERT_GE(failures, 1) << "no widening step failed: the test shows nothing";
}

TEST(ShiftFormulation, ASolutionOnAnArtificialBoundIsNotReportedOptimal) {
  // Five intervals of one RK4 step cap the car's duration at 5 × the largest safe step, below
  // its minimum time: the solver lands on that cap, which is no optimum of the shift.
  const Loaded car(testing::dataPath("powertrain/light_car.yaml"));
  const ShiftProblem problem(car.powertrain, car.shift("1", "2"), 20.0);
  ShiftSolveOptions options;
  options.intervals = 5;
  options.substeps = 1;
  ASSERT_LT(problem.longestResolvedDuration(5), 0.1);
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  EXPECT_FALSE(s.converged());
  if (s.solver.status == ocp::SolveStatus::AtArtificialBound) {
    EXPECT_NEAR(s.duration, problem.longestResolvedDuration(5), 1e-6);
    EXPECT_NE(s.message.find("RK4 steps per interval"), std::string::npos) << s.message;
  } else {
    EXPECT_NE(s.message.find("capped"), std::string::npos) << s.message;
  }
}

TEST(ShiftFormulation, TheStepRuleKeepsTheFastestModesAmplitudeOverTheDuration) {
  // Independently of the rule's closed form: RK4 on y' = i·lambda·y multiplies y by the
  // polynomial R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 at z = i·h·lambda per step. At the largest
  // safe step the amplitude after the whole duration is within kModeAmplitudeError of 1 (and
  // close to it where the amplitude term decides), and the rule is the inverse of
  // longestResolvedDuration.
  const Loaded stiff(testing::dataPath("powertrain/stiff_shaft_hauler.yaml"));
  const ShiftProblem problem(stiff.powertrain, stiff.shift("1", "2"), 6.0);
  const double lambda = problem.fastestMode();
  for (double t : {0.001, 0.01, 0.1, 0.23, 1.0, 3.0}) {
    const double h = problem.largestSafeStep(t);
    EXPECT_LE(h * lambda, ShiftProblem::kSafeStepTimesRate * (1 + 1e-12));
    const std::complex<double> z(0.0, h * lambda);
    const std::complex<double> R = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    const double amplitude = std::pow(std::abs(R), t / h);
    EXPECT_GE(amplitude, 1.0 - ShiftProblem::kModeAmplitudeError * 1.01) << t;
    if (h * lambda < ShiftProblem::kSafeStepTimesRate && t / h > 10.0) {
      EXPECT_LE(amplitude, 1.0 - 0.9 * ShiftProblem::kModeAmplitudeError) << t;
    }
  }
  for (int steps : {5, 80, 200, 1000, 20000}) {
    const double T = problem.longestResolvedDuration(steps);
    EXPECT_NEAR(T / steps, problem.largestSafeStep(T), 1e-12 * T) << steps;
  }
}

TEST(ShiftFormulation, TheRk4StepResolvesTheFastestMode) {
  // A drive shaft 100 times stiffer: its mode is about 10 times faster (the mode's frequency
  // scales with the square root of the stiffness), and the step must follow.
  const Loaded stiff(testing::dataPath("powertrain/stiff_shaft_hauler.yaml"));
  const ShiftProblem soft(reference().powertrain, reference().shift("1", "2"), 6.0);
  const ShiftProblem problem(stiff.powertrain, stiff.shift("1", "2"), 6.0);
  EXPECT_GT(problem.fastestMode(), 7.0 * soft.fastestMode());
  EXPECT_LT(problem.fastestMode(), 13.0 * soft.fastestMode());
  // The closed form of an undamped shaft between two inertias, k(1/J_a + 1/J_b) under a
  // square root, bounds it from below: the eigenvalues include the shaft's pair.
  const double k = 1.2e8;
  const double J_vehicle = stiff.powertrain.vehicle.effectiveInertia();
  EXPECT_GT(problem.fastestMode(), std::sqrt(k / J_vehicle));
  // Chosen substeps keep h·|lambda|max <= 1 at the solution's duration, and the result agrees
  // with an integration at twice as many steps to 1 % in duration and 5 % in jerk.
  ShiftSolveOptions options = withIntervals(20);
  const ShiftSolution chosen = ShiftOptimizer(problem, options).minTime();
  ASSERT_TRUE(chosen.converged()) << ocp::toString(chosen.solver.status);
  EXPECT_LE(chosen.duration / (20 * chosen.substeps), problem.largestSafeStep(chosen.duration) * (1 + 1e-9));
  EXPECT_GT(chosen.substeps, ShiftSolveOptions::kMinimumSubsteps);
  // ...and no more than that duration needs (M is chosen at the solution, not at the guess).
  EXPECT_GT(chosen.duration / (20 * (chosen.substeps - 1)), problem.largestSafeStep(chosen.duration))
      << chosen.substeps << " substeps for " << chosen.duration << " s";
  options.substeps = 2 * chosen.substeps;
  const ShiftSolution fine = ShiftOptimizer(problem, options).minTime();
  ASSERT_TRUE(fine.converged());
  EXPECT_NEAR(chosen.duration, fine.duration, 0.01 * fine.duration);
  EXPECT_NEAR(chosen.jerk_integral, fine.jerk_integral, 0.05 * fine.jerk_integral);
  // With M = 4 the steps of a 0.23 s shift are too long: the duration is capped where they
  // stop resolving the mode, and the solve says so rather than return an optimum.
  // Every attempt of min T's ladder fails against the cap, each to its iteration limit: 150
  // iterations give the same result and message as Ipopt's 3000 (35 s of the test's 36 s).
  options.substeps = 4;
  options.ipopt.max_iterations = 150;
  const ShiftSolution capped = ShiftOptimizer(problem, options).minTime();
  EXPECT_FALSE(capped.converged());
  EXPECT_NE(capped.message.find("the duration was capped at"), std::string::npos) << capped.message;
  EXPECT_NE(capped.message.find("more substeps may make the shift feasible"), std::string::npos) << capped.message;
  // A fixed duration whose step the given M cannot resolve is rejected, naming the safe step.
  try {
    ShiftOptimizer(problem, options).minJerk(0.25);
    ADD_FAILURE() << "an unsafe step was accepted";
  } catch (const UnsafeStepError& e) {
    EXPECT_NE(std::string(e.what()).find("largest safe step"), std::string::npos) << e.what();
  }
}

TEST(ShiftFormulation, SynchronisationTimeIsWhereTheOnComingSlipEntersItsBandForGood) {
  // A synthetic record: the on-coming slip falls linearly from -40 to 0 over [0, 0.1] s, then
  // dips to -2 (outside the 1 % band of 0.4) at 0.15 s and is zero from 0.16 s on. The slip
  // last leaves the band between 0.15 and 0.16: it re-enters it at 0.15 + 0.01·(2 − 0.4)/2.
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.0);
  const PowertrainDynamics& m = problem.model();
  SampledTrajectory tr;
  const int n = 31;
  tr.y = Eigen::MatrixXd::Zero(m.ny(), n);
  for (int i = 0; i < n; ++i) {
    tr.t.push_back(0.01 * i);
    tr.y(m.outputs().slip(1), i) = i <= 10 ? -40.0 + 4.0 * i : i == 15 ? -2.0 : 0.0;
    tr.y(m.outputs().slip(0), i) = 5.0;  // the off-going element does not count
  }
  EXPECT_NEAR(ShiftOptimizer::synchronisationTime(tr, m, 1), 0.15 + 0.01 * 1.6 / 2.0, 1e-12);
  tr.y(m.outputs().slip(1), 15) = 0.0;  // no dip: the ramp enters the band at 0.1 − 0.4/400
  EXPECT_NEAR(ShiftOptimizer::synchronisationTime(tr, m, 1), 0.1 - 0.01 * 0.4 / 4.0, 1e-12);
}

TEST(ShiftFormulation, SlipSignsAreThoseOfTheShiftsKinematics) {
  // sigma is the sign of the slip where the element slips (on-coming: the start gear;
  // off-going: the target gear); it must agree with the slips of the two steady points.
  const Gearbox& box = reference().powertrain.gearbox();
  const std::vector<double> speeds{6, 6, 8, 15, 15, 20, 25, 30};
  for (std::size_t i = 0; i < reference().table.upshifts.size(); ++i) {
    const Shift& up = reference().table.upshifts[i];
    const ShiftProblem problem(reference().powertrain, up, speeds[i]);
    SCOPED_TRACE(problem.label());
    const PowertrainDynamics& m = problem.model();
    for (int k = 0; k < m.state().s; ++k) {
      const ShiftElement& e = box.elements[m.slipping()[k]];
      const OperatingPoint& where = k < static_cast<int>(up.off_going.size()) ? problem.end() : problem.start();
      const double slip = where.body_speeds[e.first] - (e.second == kHousing ? 0.0 : where.body_speeds[e.second]);
      ASSERT_GT(std::abs(slip), 1e-6);
      EXPECT_EQ(problem.slipSigns()[k], slip > 0 ? 1.0 : -1.0) << e.name;
    }
  }
}

TEST(ShiftFormulation, TheRelaxedFormTradesTheSlipDirectionsForTheFrictionLawAtEveryNode) {
  // ocpWithFreeSlipDirections (the not-representable diagnosis): every element torque within
  // ±capacity, no slip-direction bounds, and instead each element's dissipated power >= 0.
  const ShiftProblem problem(reference().powertrain, reference().table.upshifts[0], 6.0);
  const PowertrainDynamics& m = problem.model();
  const OutputLayout& y = m.outputs();
  const ocp::OcpProblem fixed = problem.ocp(ShiftObjective::MinTime);
  const ocp::OcpProblem relaxed = problem.ocpWithFreeSlipDirections(ShiftObjective::MinTime);
  const Gearbox& box = reference().powertrain.gearbox();
  for (int k = 0; k < m.state().s; ++k) {
    const double capacity = box.elements[m.slipping()[k]].capacity;
    EXPECT_EQ(relaxed.u_lower[1 + k], -capacity);
    EXPECT_EQ(relaxed.u_upper[1 + k], capacity);
    EXPECT_EQ(std::min(std::abs(fixed.u_lower[1 + k]), std::abs(fixed.u_upper[1 + k])), 0.0) << "the fixed form has a sign";
    int slip_bounds = 0, power_bounds = 0;
    for (const ocp::OutputBound& b : relaxed.path_constraints) {
      slip_bounds += b.index == m.nx() + y.slip(k);
      if (b.index == m.nx() + y.dissipatedPower(k)) {
        ++power_bounds;
        EXPECT_EQ(b.lower, 0.0);
        EXPECT_FALSE(b.state_only) << "the power depends on the torque: at the interval ends";
      }
    }
    EXPECT_EQ(slip_bounds, 0);
    EXPECT_EQ(power_bounds, 1);
  }
  EXPECT_EQ(relaxed.path_constraints.size(), fixed.path_constraints.size()) << "one power bound per slip bound";
}

TEST(ShiftFormulation, ASlipAgainstItsDirectionAtANodeIsASignChangeAndRoundOffIsNot) {
  // The classifier behind `not_representable` (slipsAgainstTheirDirections): a min-T grid
  // keeps every slip on its side; moved at one node so that one slip is 1 % of its size
  // against its direction, it names that element; moved by 1e-9 of its size it does not.
  const ShiftProblem problem(reference().powertrain, reference().table.upshifts[0], 6.0);
  ShiftOptimizer optimizer(problem, {});
  const ShiftSolution s = optimizer.minTime();
  ASSERT_TRUE(s.converged());
  EXPECT_EQ(optimizer.slipsAgainstTheirDirections(s.grid), "");
  const PowertrainDynamics& m = problem.model();
  const Gearbox& box = reference().powertrain.gearbox();
  PowertrainDynamicsData data = m.createData();
  const int N = static_cast<int>(s.grid.U.cols());
  for (int k = 0; k < m.state().s; ++k) {
    const std::string name = box.elements[m.slipping()[k]].name;
    double size = 0.0;
    for (int i = 0; i <= N; ++i) {
      m.calc(data, s.grid.X.col(i), s.grid.U.col(std::min(i, N - 1)), TableBounds::Extend);
      size = std::max(size, std::abs(data.values[m.nx() + m.outputs().slip(k)]));
    }
    const int node = N / 2;
    m.calcDiff(data, s.grid.X.col(node), s.grid.U.col(node), TableBounds::Extend);
    const double slip = data.values[m.nx() + m.outputs().slip(k)];
    const Eigen::VectorXd d = data.jacobian.row(m.nx() + m.outputs().slip(k)).head(m.nx()).transpose();  // slips are linear in x
    for (const double against : {1e-2, 1e-9}) {
      ocp::GridTrajectory moved = s.grid;
      const double target = -problem.slipSigns()[k] * against * size;
      moved.X.col(node) += (target - slip) / d.squaredNorm() * d;
      const std::string found = optimizer.slipsAgainstTheirDirections(moved);
      if (against > 1e-6) EXPECT_NE(found.find(name), std::string::npos) << name << ": " << found;
      else EXPECT_EQ(found.find(name), std::string::npos) << name << ": " << found;
    }
  }
}

}  // namespace
}  // namespace atshift

namespace atshift {
namespace {

ShiftSolveOptions syncEnd(int intervals) {
  ShiftSolveOptions options;
  options.end = ShiftEnd::Sync;
  options.intervals = intervals;
  options.settle_intervals = 20;
  return options;
}

TEST(ShiftEndingAtSync, MinTimeSynchronisesThenTheTargetGearHoldsAndSettles) {
  // At the switch the on-coming slips are zero; after it the target gear is locked, every
  // engaged element within its capacity, and the state ends at the target steady point. The
  // synchronisation is no later than the steady-end solution's (which must also settle).
  for (const auto& [from, to, speed] : {std::make_tuple("1", "2", 6.0), std::make_tuple("2", "3", 6.0)}) {
    const ShiftProblem problem(reference().powertrain, reference().shift(from, to), speed);
    SCOPED_TRACE(problem.label());
    const ShiftSolution s = ShiftOptimizer(problem, syncEnd(30)).minTime();
    ASSERT_EQ(s.solver.status, ocp::SolveStatus::Optimal) << s.message;
    const PowertrainDynamics& m = problem.model();
    const int n_off = static_cast<int>(reference().shift(from, to).off_going.size());
    PowertrainDynamicsData data = m.createData();
    m.calc(data, s.grid.X.col(s.grid.X.cols() - 1), s.grid.U.col(s.grid.U.cols() - 1), TableBounds::Extend);
    for (int k = n_off; k < m.state().s; ++k) EXPECT_NEAR(data.values[m.nx() + m.outputs().slip(k)], 0.0, 1e-7);
    EXPECT_DOUBLE_EQ(s.sync_time, s.duration);
    EXPECT_NEAR(s.settling_time, s.duration + s.settle_grid.t_final, 1e-12);
    const PowertrainDynamics& gear = problem.targetModel();
    PowertrainDynamicsData g = gear.createData();
    for (int k = 0; k <= s.settle_grid.U.cols(); ++k) {
      gear.calc(g, s.settle_grid.X.col(k), s.settle_grid.U.col(std::min<Eigen::Index>(k, s.settle_grid.U.cols() - 1)),
                TableBounds::Extend);
      for (int l = 0; l < gear.outputs().L; ++l)
        EXPECT_LE(std::abs(g.values[gear.nx() + gear.outputs().reactionTorque(l)]),
                  reference().powertrain.gearbox().elements[gear.locked()[l]].capacity * (1 + 1e-6));
    }
    EXPECT_LT((s.settle_grid.X.col(s.settle_grid.X.cols() - 1) - problem.end().state).norm(), 1e-6 * problem.end().state.norm());
    // Continuity across the switch, body by body: the inertia phase's end and the target gear's
    // start have the same engine speed, body speeds, shaft torsion and wheel speed.
    const Eigen::VectorXd x0 = s.grid.X.col(s.grid.X.cols() - 1), x1 = s.settle_grid.X.col(0);
    const Eigen::VectorXd w0 = m.speedMap() * x0.segment(1, m.state().d), w1 = gear.speedMap() * x1.segment(1, gear.state().d);
    EXPECT_NEAR(x0[0], x1[0], 1e-6 * x0[0]);
    EXPECT_LT((w0 - w1).cwiseAbs().maxCoeff(), 1e-6 * w0.cwiseAbs().maxCoeff());
    EXPECT_NEAR(x0[m.state().torsion()], x1[gear.state().torsion()], 1e-6 * std::abs(x0[m.state().torsion()]));
    EXPECT_NEAR(x0[m.state().wheelSpeed()], x1[gear.state().wheelSpeed()], 1e-6 * x0[m.state().wheelSpeed()]);
    // The settle samples in the inertia phase's layout carry the on-coming elements' holding
    // torques: under them the inertia phase's dynamics keep every on-coming slip still.
    const int settle_start = static_cast<int>(s.grid.U.cols()) * s.substeps;
    for (std::size_t j = static_cast<std::size_t>(settle_start); j < s.trajectory.t.size(); j += 7) {
      m.calcDiff(data, s.trajectory.x.col(j), s.trajectory.u.col(j), TableBounds::Extend);
      for (int k = n_off; k < m.state().s; ++k) {
        const double rate = data.jacobian.row(m.nx() + m.outputs().slip(k)).head(m.nx()).dot(data.values.head(m.nx()));
        EXPECT_NEAR(rate, 0.0, 1e-6 * x0[0]) << "slip rate of on-coming element " << k << " at t = " << s.trajectory.t[j];
      }
    }
    const ShiftSolution steady = ShiftOptimizer(problem, withIntervals(30)).minTime();
    ASSERT_TRUE(steady.converged());
    EXPECT_LE(s.sync_time, steady.duration);
    // The sampled trajectory covers both phases in the inertia phase's layout, continuously.
    EXPECT_NEAR(s.trajectory.t.back(), s.settling_time, 1e-12);
    EXPECT_GE(s.replay_negative_dissipation.size(), 1u);
    EXPECT_LT(s.worstNegativeDissipationFraction(), 1e-4);
  }
}

TEST(ShiftEndingAtSync, TheFrontEndsWhereTheShiftUpToSynchronisationIsJerkFree) {
  // The settle phase's jerk is the target gear settling with the fuel alone: the front's end is
  // where the jerk up to synchronisation falls below the tolerance, not the longest duration
  // tried. The split of the jerk integral is checked against a trapezoid over the samples.
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.0);
  ShiftOptimizer optimizer(problem, syncEnd(30));
  const ShiftSolution t = optimizer.minTime();
  ASSERT_TRUE(t.converged()) << t.message;
  auto trapezoid = [](const ShiftSolution& s, int jerk, bool settle) {
    double sum = 0.0;
    for (std::size_t j = 1; j < s.trajectory.t.size(); ++j) {
      const bool after = s.trajectory.t[j - 1] >= s.duration - 1e-12;
      if (after != settle) continue;
      const double a = s.trajectory.y(jerk, j - 1), b = s.trajectory.y(jerk, j);
      sum += 0.5 * (a * a + b * b) * (s.trajectory.t[j] - s.trajectory.t[j - 1]);
    }
    return sum;
  };
  const int jerk = problem.model().outputs().jerk();
  EXPECT_GT(t.settle_jerk_integral, 0.0);
  EXPECT_NEAR(t.settle_jerk_integral, trapezoid(t, jerk, true), 0.02 * t.settle_jerk_integral);
  EXPECT_NEAR(t.shiftJerkIntegral(), trapezoid(t, jerk, false), 0.02 * t.shiftJerkIntegral());
  std::string definition;
  const ShiftSolution end = optimizer.endOfFront(t, &definition);
  ASSERT_TRUE(end.converged()) << definition;
  EXPECT_NE(definition.find("up to synchronisation at most the tolerance"), std::string::npos) << definition;
  const double tolerance = ShiftSolveOptions{}.jerk_tolerance_relative * t.shiftJerkIntegral();
  EXPECT_LE(end.shiftJerkIntegral(), tolerance * (1.0 + 1e-4));
  EXPECT_GT(end.duration, 10.0 * t.duration);
  // At the end the settle phase's own jerk is still above the tolerance: a criterion on the
  // total would have ended the front later. And the end is the shortest such shift: 10 %
  // shorter, the jerk up to synchronisation is above the tolerance.
  EXPECT_GT(end.jerk_integral, tolerance);
  const ShiftSolution shorter = optimizer.minJerk(0.9 * end.duration, &end);
  ASSERT_TRUE(shorter.converged()) << shorter.statusName() << " " << shorter.message;
  EXPECT_GT(shorter.shiftJerkIntegral(), tolerance);
}

TEST(ShiftEndingAtSync, ExactDerivativesOfTheTwoPhaseNlpMatchFiniteDifferences) {
  // The sync end's min T and min A, and the steady end in two stages (the settle duration
  // weighed by 1 in min T: its gradient entry differs).
  const ShiftProblem problem(reference().powertrain, reference().shift("1", "2"), 6.0);
  for (const auto& [objective, weight] : {std::pair{ShiftObjective::MinTime, ShiftProblem::kSettleTieBreak},
                                          std::pair{ShiftObjective::MinJerk, ShiftProblem::kSettleTieBreak},
                                          std::pair{ShiftObjective::MinTime, 1.0}}) {
    SCOPED_TRACE(std::string(toString(objective)) + ", settle weight " + std::to_string(weight));
    ocp::MultiPhaseShooting nlp(problem.syncEnded(objective, 0.05, ocp::kInfinity, {3, 2}, {3, 2}, 0.4, weight));
    if (objective == ShiftObjective::MinTime) {
      EXPECT_EQ(nlp.phase(1).problem().time_weight, weight);
    }
    ocp::GridTrajectory first = problem.linearGuess(3, 0.05);
    ocp::GridTrajectory second = problem.settleGuess(3);
    std::mt19937 generator(5);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (auto* g : {&first, &second}) {
      for (int k = 0; k < g->X.cols(); ++k)
        for (int i = 0; i < g->X.rows(); ++i) g->X(i, k) *= 1.0 + 0.02 * uniform(generator);
      for (int k = 0; k < g->U.cols(); ++k)
        for (int i = 0; i < g->U.rows(); ++i) g->U(i, k) += (i == 0 ? 5.0 : 300.0) * uniform(generator);
    }
    second.t_final = 0.4;
    const Eigen::VectorXd w = nlp.pack({first, second});
    Eigen::VectorXd lambda(nlp.numConstraints());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
    const Eigen::VectorXd scales = testing::gridScales(nlp, {first, second});
    testing::DifferenceChecker jacobian("gradient and Jacobian"), hessian("Hessian of the Lagrangian");
    testing::checkGradientAndJacobian(jacobian, nlp, w, scales);
    testing::checkHessian(hessian, nlp, w, 0.7, lambda, scales);
    EXPECT_TRUE(jacobian.notVacuous());
    EXPECT_TRUE(hessian.notVacuous());
  }
  // The weight is in the objective: at the same point, min T in two stages exceeds the sync
  // end's min T by (1 − 1e-5)·T_1.
  ocp::MultiPhaseShooting sync(problem.syncEnded(ShiftObjective::MinTime, 0.05, ocp::kInfinity, {3, 2}, {3, 2}, 0.4));
  ocp::MultiPhaseShooting staged(problem.syncEnded(ShiftObjective::MinTime, 0.05, ocp::kInfinity, {3, 2}, {3, 2}, 0.4, 1.0));
  ocp::GridTrajectory second = problem.settleGuess(3);
  second.t_final = 0.4;
  const Eigen::VectorXd w = sync.pack({problem.linearGuess(3, 0.05), second});
  EXPECT_NEAR(staged.objective(w) - sync.objective(w), (1.0 - ShiftProblem::kSettleTieBreak) * 0.4, 1e-12);
}

}  // namespace
}  // namespace atshift
