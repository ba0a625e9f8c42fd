// Shift maps (lib/atshift/maps): the grid's chains and its checks, the continuation's start,
// a warm-started cell against the same cell solved from nothing, and the chain record that
// --resume reads back.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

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
  EXPECT_EQ(statusGroup("optimal"), StatusGroup::Solved);
  EXPECT_EQ(statusGroup("acceptable"), StatusGroup::Solved);
  EXPECT_EQ(statusGroup("not_representable"), StatusGroup::NotRepresentable);
  EXPECT_EQ(statusGroup("infeasible"), StatusGroup::Infeasible);
  EXPECT_EQ(statusGroup("local_infeasibility"), StatusGroup::Failed);  // no evidence: a failure of the method
  EXPECT_EQ(statusGroup("no_operating_point"), StatusGroup::Infeasible);
  for (const char* failed : {"iteration_limit", "time_limit", "numerical_failure", "at_artificial_bound",
                             "invalid_problem", "interrupted", ""})
    EXPECT_EQ(statusGroup(failed), StatusGroup::Failed) << failed;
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
    EXPECT_EQ(w.cells[k].status, "optimal");
    EXPECT_EQ(c.cells[k].status, "optimal");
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
  // 6-7 has a jerk floor at every speed (docs/model.md §15). Down the chain, the cell after one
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
    ASSERT_EQ(w.cells[k].status, "optimal") << k << ": " << w.cells[k].message;
    ASSERT_EQ(c.cells[k].status, "optimal") << k << ": " << c.cells[k].message;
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

TEST_F(ShiftMap, AChainRecordReadsBackAndOneCutShortIsNotARecord) {
  MapChain chain;
  chain.index = 7;
  chain.shift = shift("1", "2");
  MapChainResult result = solveMapChain(*powertrain, chain, {MapObjective::MinTime}, MapSolveOptions{});  // no speeds
  ASSERT_EQ(result.cells.size(), 1u);
  EXPECT_EQ(result.cells[0].status, "no_operating_point");
  const std::string text = encodeChainRecord(*powertrain, chain, result);
  const std::optional<MapChainRecord> r = decodeChainRecord(text);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->chain, 7);
  ASSERT_EQ(r->rows.size(), 1u);
  EXPECT_EQ(r->rows[0], mapTableRow(*powertrain, chain, result.cells[0]));
  ASSERT_EQ(r->timings.size(), 1u);
  EXPECT_FALSE(decodeChainRecord(text.substr(0, text.size() - 1)));  // the last newline missing
  EXPECT_FALSE(decodeChainRecord(text.substr(0, text.find('\n') + 1)));
  EXPECT_FALSE(decodeChainRecord(text + "extra\n"));
  EXPECT_FALSE(decodeChainRecord(""));
  EXPECT_FALSE(decodeChainRecord("atshift-map-chain 7 -1\n"));
  // Text with commas or quotes is quoted as RFC 4180 has it, and kept on one line.
  EXPECT_EQ(csvText("plain"), "plain");
  EXPECT_EQ(csvText("a, \"b\"\nc"), "\"a, \"\"b\"\" c\"");
  // Every column of the header has its field in the row (the message quoted, the loads after it).
  const std::string header = mapTableHeader(*powertrain);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(r->rows[0].begin(), r->rows[0].end(), ','));
}

}  // namespace
}  // namespace atshift
