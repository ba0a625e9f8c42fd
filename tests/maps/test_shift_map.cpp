// Shift maps (lib/atshift/maps): the grid's chains and its checks, the continuation's start,
// a warm-started cell against the same cell solved from nothing, and the chain record that
// --resume reads back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/continuation_ladder.hpp"
#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/reachable_speed_range.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "atshift/optimization/continuation_start.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using testing::ReferencePowertrainTest;

class ShiftMap : public ReferencePowertrainTest {};

TEST_F(ShiftMap, ChainsRunShiftByShiftThenDemandThenGradeWithSpeedsSortedOnce) {
  ShiftMapRequest r;
  r.shifts = {shift("1", "2"), shift("4", "5")};
  r.pedals = {std::nullopt, 0.5};
  r.grades = {0.0, 2.0};
  r.speeds = {12.0, 8.0, 12.0, 10.0};
  const std::vector<MapChain> chains = mapChains(*powertrain, r);
  ASSERT_EQ(chains.size(), 8u);
  for (std::size_t i = 0; i < chains.size(); ++i) {
    EXPECT_EQ(chains[i].index, static_cast<int>(i));
    EXPECT_EQ(chains[i].speeds, (std::vector<double>{8.0, 10.0, 12.0}));
  }
  EXPECT_EQ(shiftLabel(*powertrain, chains[0].shift), "1-2");
  EXPECT_EQ(shiftLabel(*powertrain, chains[4].shift), "4-5");
  EXPECT_FALSE(chains[1].pedal);
  EXPECT_EQ(chains[1].grade_percent, 2.0);
  EXPECT_EQ(chains[2].pedal, std::optional<double>(0.5));
  EXPECT_EQ(chains[2].grade_percent, 0.0);
  EXPECT_EQ(demandLabel(chains[3].pedal), "0.5");
}

TEST_F(ShiftMap, TheTalliesGroupEveryStatusAsTheRobustnessTableDoes) {
  using S = MapCellStatus;
  EXPECT_EQ(statusGroup(S::Optimal), StatusGroup::Solved);
  EXPECT_EQ(statusGroup(S::AcceptableLevel), StatusGroup::Solved);
  EXPECT_EQ(statusGroup(S::NotRepresentable), StatusGroup::NotRepresentable);
  EXPECT_EQ(statusGroup(S::Infeasible), StatusGroup::Infeasible);
  EXPECT_EQ(statusGroup(S::LocalInfeasibility), StatusGroup::Failed);  // no evidence: a failure of the method
  EXPECT_EQ(statusGroup(S::NoOperatingPoint), StatusGroup::Infeasible);
  EXPECT_EQ(statusGroup(S::LoadLimitBelowEnd), StatusGroup::Infeasible);
  for (S failed : {S::MaximumIterations, S::MaximumTime, S::NumericalFailure, S::AtArtificialBound, S::InvalidProblem,
                   S::Interrupted})
    EXPECT_EQ(statusGroup(failed), StatusGroup::Failed) << toString(failed);
}

TEST_F(ShiftMap, ACountOfSpeedsSpreadsOverEachChainsReachableRange) {
  ShiftMapRequest r;
  r.shifts = {shift("4", "5")};
  r.grades = {0.0, 8.0};
  r.speed_count = 4;
  const std::vector<MapChain> chains = mapChains(*powertrain, r);
  ASSERT_EQ(chains.size(), 2u);
  for (const MapChain& c : chains) {
    const auto [lo, hi] = reachableSpeedRange(*powertrain, c.shift, c.pedal, c.grade_percent);
    ASSERT_GT(hi, lo);
    ASSERT_EQ(c.speeds.size(), 4u);
    EXPECT_NEAR(c.speeds.front(), lo + 0.05 * (hi - lo), 1e-12);
    EXPECT_NEAR(c.speeds.back(), lo + 0.95 * (hi - lo), 1e-12);
  }
  // Uphill the range differs from the level road's: each chain has its own.
  EXPECT_NE(chains[0].speeds, chains[1].speeds);
}

TEST_F(ShiftMap, BadGridValuesAreRejectedByName) {
  const auto rejects = [&](ShiftMapRequest r, const std::string& item) {
    try {
      mapChains(*powertrain, r);
      ADD_FAILURE() << "accepted a bad " << item;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(item + ": ", 0), 0u) << e.what();
    }
  };
  ShiftMapRequest good;
  good.shifts = {shift("1", "2")};
  ShiftMapRequest r = good;
  r.pedals = {1.5};
  rejects(r, "pedal");
  r = good;
  r.grades = {45.0};
  rejects(r, "grade");
  r = good;
  r.speeds = {10.0, -1.0};
  rejects(r, "speeds");
  r = good;
  r.speeds = {std::nan("")};
  rejects(r, "speeds");
  r = good;
  r.speed_count = 0;
  rejects(r, "speeds");
  r = good;
  r.shifts.clear();
  rejects(r, "shifts");
  r = good;
  r.objectives.clear();
  rejects(r, "objectives");
}

TEST_F(ShiftMap, TheContinuationStartMeetsTheNewCellsEndsExactly) {
  const ShiftProblem from(*powertrain, shift("4", "5"), 12.0), to(*powertrain, shift("4", "5"), 10.0);
  ShiftSolveOptions options;
  options.intervals = 20;
  const ShiftSolution solved = ShiftOptimizer(from, options).minTime();
  ASSERT_TRUE(solved.converged());
  const ShiftSolution start = continuationStart(from, solved, to);
  const int N = static_cast<int>(start.grid.U.cols());
  const Eigen::VectorXd scale = to.stateScale();
  for (Eigen::Index i = 0; i < scale.size(); ++i) {
    EXPECT_NEAR(start.grid.X(i, 0), to.initialState()[i], 1e-12 * scale[i]) << "state " << i;
    EXPECT_NEAR(start.grid.X(i, N), to.finalState()[i], 1e-12 * scale[i]) << "state " << i;
    // Half way, half of each end's change: the correction is linear in time.
    const double expected = solved.grid.X(i, N / 2) + 0.5 * (to.initialState()[i] - from.initialState()[i]) +
                            0.5 * (to.finalState()[i] - from.finalState()[i]);
    EXPECT_NEAR(start.grid.X(i, N / 2), expected, 1e-12 * scale[i]) << "state " << i;
  }
  EXPECT_EQ(start.grid.t_final, solved.grid.t_final);
  // A solution of another layout is refused.
  ShiftSolution other = solved;
  other.grid.X.conservativeResize(other.grid.X.rows() + 1, Eigen::NoChange);
  EXPECT_THROW(continuationStart(from, other, to), std::invalid_argument);
}

TEST_F(ShiftMap, AWarmStartedCellsOptimumIsTheColdOnesWithinSolverTolerance) {
  MapChain chain;
  chain.shift = shift("4", "5");
  chain.speeds = {10.0, 12.0};
  MapSolveOptions warm, cold;
  cold.continuation = false;
  const MapChainResult w = solveMapChain(*powertrain, chain, {MapObjective::MinTime}, warm);
  const MapChainResult c = solveMapChain(*powertrain, chain, {MapObjective::MinTime}, cold);
  ASSERT_EQ(w.cells.size(), 2u);
  ASSERT_EQ(c.cells.size(), 2u);
  // Rows by speed ascending; the chain ran from 12 km/h down, so 10 km/h started from 12's.
  EXPECT_EQ(w.cells[0].speed_kmh, 10.0);
  EXPECT_EQ(w.cells[0].start, MapStart::Warm);
  EXPECT_EQ(w.cells[1].start, MapStart::Cold);
  EXPECT_EQ(c.cells[0].start, MapStart::Cold);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(w.cells[k].status, MapCellStatus::Optimal);
    EXPECT_EQ(c.cells[k].status, MapCellStatus::Optimal);
    EXPECT_NEAR(w.cells[k].duration, c.cells[k].duration, 1e-6 * c.cells[k].duration) << k;
    EXPECT_NEAR(w.cells[k].jerk_integral, c.cells[k].jerk_integral, 1e-3 * c.cells[k].jerk_integral) << k;
    for (std::size_t e = 0; e < c.cells[k].energy.size(); ++e) {
      EXPECT_EQ(std::isfinite(w.cells[k].energy[e]), std::isfinite(c.cells[k].energy[e]));
      if (std::isfinite(c.cells[k].energy[e])) {
        EXPECT_NEAR(w.cells[k].energy[e], c.cells[k].energy[e], 1e-3 * std::abs(c.cells[k].energy[e]) + 1e-9) << e;
      }
    }
  }
  // The 12 km/h cell is solved the same way in both: the same numbers, to the bit.
  EXPECT_EQ(w.cells[1].duration, c.cells[1].duration);
  // The point of the continuation: the warm cell takes fewer iterations than from nothing.
  EXPECT_LT(w.cells[0].iterations, c.cells[0].iterations);
}

TEST_F(ShiftMap, AWarmStartReachesPastTheDurationBoundOfTheTimeScaleEstimate) {
  // 7-8 at 8.7 km/h, near converter stall: the time scale estimated at the start point bounds the
  // duration at 0.12 s, and the shortest shift takes 0.19 s. From its neighbour at 15.6 km/h
  // (0.13 s) the continuation converges there because the bound admits three times the start's
  // duration (ShiftOptimizer::kWarmStartReach); cut to the problem's own bound it failed, and the
  // cell was solved again from nothing through the whole ladder.
  ShiftSolveOptions options;
  options.intervals = 30;
  const ShiftProblem from(*powertrain, shift("7", "8"), 15.625), to(*powertrain, shift("7", "8"), 8.70625);
  const ShiftSolution neighbour = ShiftOptimizer(from, options).minTime();
  ASSERT_TRUE(neighbour.converged()) << neighbour.message;
  ASSERT_LT(neighbour.duration, 1.5 * to.durationUpper());
  const ShiftSolution warm = ShiftOptimizer(to, options).minTimeFrom(continuationStart(from, neighbour, to), 200);
  ASSERT_EQ(warm.solver.status, ocp::SolveStatus::Optimal) << warm.message;
  EXPECT_GT(warm.duration, 1.3 * to.durationUpper());
  // Independently, from a long smooth shift (min A at three times the bound, from nothing):
  // min T from it finds the same shift.
  ShiftOptimizer optimizer(to, options);
  const ShiftSolution smooth = optimizer.minJerk(3.0 * to.durationUpper());
  ASSERT_TRUE(smooth.converged()) << smooth.message;
  const ShiftSolution other = optimizer.minTimeFrom(smooth, 3000);
  ASSERT_EQ(other.solver.status, ocp::SolveStatus::Optimal) << other.message;
  EXPECT_NEAR(warm.duration, other.duration, 1e-6 * other.duration);
  EXPECT_NEAR(warm.jerk_integral, other.jerk_integral, 1e-3 * other.jerk_integral);
}

TEST_F(ShiftMap, AfterAnEndAtAJerkFloorTheChainLooksAtTheFloorFirstAndEndsTheSame) {
  // 6-7 has a jerk floor at every speed (docs/model.md §16). Down the chain, the cell after one
  // whose end lay at its floor starts the end search with the floor (FrontEndFirst::AtFloor):
  // the same end as from nothing, where the search starts with a bounded solve the floor makes
  // infeasible, in fewer iterations.
  MapChain chain;
  chain.shift = shift("6", "7");
  chain.speeds = {13.875, 20.0};
  MapSolveOptions warm, cold;
  warm.shift.intervals = cold.shift.intervals = 20;
  cold.continuation = false;
  const std::vector<MapObjective> both{MapObjective::MinTime, MapObjective::ZeroJerk};
  const MapChainResult w = solveMapChain(*powertrain, chain, both, warm);
  const MapChainResult c = solveMapChain(*powertrain, chain, both, cold);
  ASSERT_EQ(w.cells.size(), 4u);
  ASSERT_EQ(c.cells.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    ASSERT_EQ(w.cells[k].status, MapCellStatus::Optimal) << k << ": " << w.cells[k].message;
    ASSERT_EQ(c.cells[k].status, MapCellStatus::Optimal) << k << ": " << c.cells[k].message;
  }
  // Rows by speed, min T then the end: the ends are rows 1 (13.875 km/h, the second solved) and 3.
  for (std::size_t k : {1u, 3u}) {
    EXPECT_NE(w.cells[k].message.find("within tolerance of its floor"), std::string::npos) << w.cells[k].message;
    EXPECT_NEAR(w.cells[k].duration, c.cells[k].duration, 1e-5 * c.cells[k].duration) << k;
    EXPECT_NEAR(w.cells[k].jerk_integral, c.cells[k].jerk_integral, 1e-4 * c.cells[k].jerk_integral) << k;
  }
  EXPECT_EQ(w.cells[3].iterations, c.cells[3].iterations);  // the chain's first cell: the same solves
  EXPECT_EQ(w.cells[3].attempts, 3);  // the bounded min T, the floor, the end at the floor
  EXPECT_EQ(c.cells[1].attempts, 3);
  EXPECT_EQ(w.cells[1].attempts, 2);  // the floor, the end at the floor
  EXPECT_LT(w.cells[1].iterations, c.cells[1].iterations);
}

TEST_F(ShiftMap, AFailedCellIsRetriedFromEveryConvergedCellNearestFirstInBothDirections) {
  // Speeds ascending; converged at 6, 8 and 14 km/h.
  const std::vector<double> v{6.0, 8.0, 10.0, 12.0, 14.0};
  const std::vector<bool> converged{true, true, false, false, true};
  // 12 km/h: 14 and 10 are 2 away (10 has not converged), then 8, then 6; the faster first on a tie.
  EXPECT_EQ(mapRetrySources(v, converged, 3), (std::vector<std::size_t>{4, 1, 0}));
  // 10 km/h: 8 and 14... 8 is 2 away, 14 4 away, 6 4 away: the faster of the tie first.
  EXPECT_EQ(mapRetrySources(v, converged, 2), (std::vector<std::size_t>{1, 4, 0}));
  EXPECT_EQ(mapRetrySources(v, {false, false, false, false, false}, 2), std::vector<std::size_t>{});
  // Uneven speeds: by speed, not by index.
  EXPECT_EQ(mapRetrySources({1.0, 9.0, 10.0, 30.0}, {true, false, true, true}, 1), (std::vector<std::size_t>{2, 0, 3}));
  // The cells: nearest to a converged cell first, faster on a tie; only those to retry.
  EXPECT_EQ(mapRetryCells(v, converged, {false, false, true, true, false}), (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(mapRetryCells({1.0, 2.0, 4.0, 8.0}, {false, false, false, true}, {true, true, true, false}),
            (std::vector<std::size_t>{2, 1, 0}));
  EXPECT_EQ(mapRetryCells(v, {false, false, false, false, false}, {true, true, true, true, true}),
            std::vector<std::size_t>{});  // nothing converged: nothing to retry from
  // What is retried: a failure of the method, not a verdict, a stop or a spent budget.
  ShiftSolution s;
  for (auto [status, worth] : {std::pair{ocp::SolveStatus::MaximumIterations, true}, {ocp::SolveStatus::LocalInfeasibility, true},
                               {ocp::SolveStatus::NumericalFailure, true}, {ocp::SolveStatus::AtArtificialBound, true},
                               {ocp::SolveStatus::Infeasible, false}, {ocp::SolveStatus::Interrupted, false},
                               {ocp::SolveStatus::MaximumTime, false}, {ocp::SolveStatus::Optimal, false},
                               {ocp::SolveStatus::AcceptableLevel, false}}) {
    s.solver.status = status;
    EXPECT_EQ(worthAContinuation(s), worth) << ocp::toString(status);
  }
  s.solver.status = ocp::SolveStatus::MaximumIterations;
  s.not_representable = true;
  EXPECT_FALSE(worthAContinuation(s));
  // The march's steps: the rest of the way where it lies within the step, else one step on.
  EXPECT_EQ(ContinuationLadder::nextSpeed(17.5, 14.0, -3.5), 14.0);
  EXPECT_EQ(ContinuationLadder::nextSpeed(17.5, 14.0, -1.75), 15.75);
  EXPECT_EQ(ContinuationLadder::nextSpeed(15.75, 14.0, -1.75), 14.0);
  EXPECT_EQ(ContinuationLadder::nextSpeed(10.5, 14.0, 1.75), 12.25);
}

namespace {
/// The hauler's 4-5 on 10 intervals with Ipopt capped at `cap` iterations a solve: cheap solves
/// whose ladder from nothing fails at some speeds while a warm start converges.
MapSolveOptions capped(int cap) {
  MapSolveOptions o;
  o.shift.intervals = 10;
  o.shift.ipopt.max_iterations = cap;
  return o;
}
}  // namespace

TEST_F(ShiftMap, ACellThatFailedInThePassIsSolvedFromItsSlowerConvergedNeighbourAsWithoutTheCap) {
  // Capped at 25 iterations, 4-5 at 16 km/h (the chain's first cell) fails from nothing: every
  // rung of min T's ladder stops at the cap. 15 km/h, next, has no converged neighbour to start
  // from and converges from nothing. After the pass 16 km/h is retried from 15 (the slower side,
  // the only converged cell) and converges below the cap:
  // the same optimum as min T from nothing without the cap. (Min T only: the end of the front
  // follows from a retried min T by the same code as from any, and would double the test's time.)
  // The paper's problem (no load limits): where a limit binds its rows' solve is a second run,
  // and the caps below count runs.
  const Powertrain plain = withoutLoadLimits(*powertrain);
  MapChain chain;
  chain.shift = shift("4", "5");
  chain.speeds = {15.0, 16.0};
  const MapChainResult r = solveMapChain(plain, chain, {MapObjective::MinTime}, capped(25));
  ASSERT_EQ(r.cells.size(), 2u);
  const MapCellResult &slower = r.cells[0], &cell = r.cells[1];
  EXPECT_EQ(slower.start, MapStart::Cold);
  ASSERT_EQ(slower.status, MapCellStatus::Optimal);
  ASSERT_EQ(cell.status, MapCellStatus::Optimal) << cell.message;
  EXPECT_EQ(cell.start, MapStart::WarmRetry);
  EXPECT_STREQ(toString(cell.start), "warm_retry");
  EXPECT_EQ(cell.message.rfind("from the converged cell at 15 km/h, retried after min T from nothing ended iteration_limit", 0), 0u)
      << cell.message;
  // Every solve counted: the failed ladder's attempts, each stopped at the cap, and the retry,
  // which converged below it.
  EXPECT_GE(cell.attempts, 3);
  EXPECT_GT(cell.iterations, 25 * (cell.attempts - 1));
  EXPECT_LT(cell.iterations, 25 * cell.attempts);
  // Independently: min T from nothing without the cap.
  ShiftSolveOptions uncapped_options = capped(25).shift;
  uncapped_options.ipopt.max_iterations = 3000;
  const ShiftSolution uncapped = ShiftOptimizer(ShiftProblem(plain, chain.shift, 16.0), uncapped_options).minTime();
  ASSERT_TRUE(uncapped.converged()) << uncapped.message;
  EXPECT_NEAR(cell.duration, uncapped.shiftDuration(), 1e-6 * uncapped.shiftDuration());
  EXPECT_NEAR(cell.jerk_integral, uncapped.jerk_integral, 1e-3 * uncapped.jerk_integral);
}

TEST_F(ShiftMap, MinTimeThatFailsFromNothingIsFoundByContinuationFromAFasterCell) {
  // Capped at 25 iterations, 4-5 at 14 km/h fails from nothing (iteration_limit after every
  // attempt); 1.25 times the speed, 17.5 km/h, converges from nothing, and one step of the
  // continuation carries it back. Against min T from nothing without the cap: the same optimum.
  ShiftSolveOptions options = capped(25).shift;
  const ShiftProblem problem(withoutLoadLimits(*powertrain), shift("4", "5"), 14.0);  // as above: runs counted
  ShiftOptimizer optimizer(problem, options);
  double from = 0.0;
  const ShiftSolution s = minTimeWithContinuation(optimizer, {}, &from);
  ASSERT_TRUE(s.converged()) << s.message;
  EXPECT_EQ(from, 17.5);
  EXPECT_EQ(s.message.rfind("from 17.5 km/h by continuation in 1 step (min T from nothing: iteration_limit after ", 0), 0u)
      << s.message;
  // Every solve counted: the failed ladder's attempts (8, each stopped at the cap), the easier
  // cell's from nothing (at least one), the step.
  const std::size_t after = s.message.find("after ") + 6;
  const int failed_attempts = std::atoi(s.message.c_str() + after);
  EXPECT_GE(failed_attempts, 2);
  EXPECT_GE(s.attempts, failed_attempts + 2);
  EXPECT_GT(s.total_iterations, 25 * failed_attempts);
  EXPECT_GT(s.total_cpu_time, s.solver.cpu_time);
  options.ipopt.max_iterations = 3000;
  const ShiftSolution uncapped = ShiftOptimizer(problem, options).minTime();
  ASSERT_TRUE(uncapped.converged()) << uncapped.message;
  EXPECT_NEAR(s.shiftDuration(), uncapped.shiftDuration(), 1e-6 * uncapped.shiftDuration());
  EXPECT_NEAR(s.jerk_integral, uncapped.jerk_integral, 1e-3 * uncapped.jerk_integral);
  // Converged from nothing: no continuation, and nothing said of one.
  double none = 0.0;
  ShiftOptimizer plain(problem, options);
  const ShiftSolution direct = minTimeWithContinuation(plain, {}, &none);
  EXPECT_TRUE(std::isnan(none));
  EXPECT_EQ(direct.total_iterations, uncapped.total_iterations);
}

TEST_F(ShiftMap, AChainRecordReadsBackAndOneCutShortIsNotARecord) {
  MapChain chain;
  chain.index = 7;
  chain.shift = shift("1", "2");
  MapChainResult result = solveMapChain(*powertrain, chain, {MapObjective::MinTime}, MapSolveOptions{});  // no speeds
  ASSERT_EQ(result.cells.size(), 1u);
  EXPECT_EQ(result.cells[0].status, MapCellStatus::NoOperatingPoint);
  EXPECT_FALSE(result.cells[0].objective);  // written "-"
  EXPECT_EQ(result.cells[0].type, mapCellTypeWithoutEndPoints(true));
  const std::string text = encodeChainRecord(*powertrain, chain, result);
  const std::optional<MapChainRecord> r = decodeChainRecord(*powertrain, text);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->chain, 7);
  ASSERT_EQ(r->rows.size(), 1u);
  EXPECT_EQ(r->rows[0], mapTableRow(*powertrain, chain, result.cells[0]));
  ASSERT_EQ(r->timings.size(), 1u);
  EXPECT_FALSE(decodeChainRecord(*powertrain, text.substr(0, text.size() - 1)));  // the last newline missing
  EXPECT_FALSE(decodeChainRecord(*powertrain, text.substr(0, text.find('\n') + 1)));
  EXPECT_FALSE(decodeChainRecord(*powertrain, text + "extra\n"));
  EXPECT_FALSE(decodeChainRecord(*powertrain, ""));
  EXPECT_FALSE(decodeChainRecord(*powertrain, "atshift-map-chain 7 -1\n"));
  // Text with commas or quotes is quoted as RFC 4180 has it, and kept on one line.
  EXPECT_EQ(csvText("plain"), "plain");
  EXPECT_EQ(csvText("a, \"b\"\nc"), "\"a, \"\"b\"\" c\"");
  // Every column of the header has its field in the row (the message quoted, the loads after it).
  const std::string header = mapTableHeader(*powertrain);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(r->rows[0].begin(), r->rows[0].end(), ','));
}

}  // namespace
}  // namespace atshift
