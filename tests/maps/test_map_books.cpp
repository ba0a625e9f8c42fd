// The books of a shift map, without a solve (hand-made cells): a row of map.csv reads back to
// the cell it was written from; the summary's tallies and statistics against cells counted by
// hand; the fingerprint that changes with the grid and a setting; the store that refuses a
// second holder of its lock and a resume of another grid, and keeps the records of its own.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "atshift/maps/map_store.hpp"
#include "atshift/maps/map_summary.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "support/cli_runner.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using testing::ReferencePowertrainTest;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class MapBooks : public ReferencePowertrainTest {
 protected:
  /// A cell of this gearbox with every field set, `status` and `start` as given.
  MapCellResult cell(double speed, std::optional<MapObjective> objective, MapCellStatus status, MapStart start) const {
    MapCellResult c;
    c.speed_kmh = speed;
    c.objective = objective;
    c.type = mapCellType(ShiftType::PowerOnUpshift);
    c.status = status;
    c.start = start;
    const std::size_t elements = powertrain->gearbox().elements.size();
    c.energy.assign(elements, kNaN);
    c.peak_reaction.assign(elements, kNaN);
    c.peak_element_torque.assign(elements, 100.0);
    c.peak_tooth_force.assign(powertrain->gearbox().gearsets.size(), 2000.0);
    c.energy[0] = 12.5;
    c.peak_reaction[1] = 345.0;
    c.iterations = 10;
    c.attempts = 1;
    c.stages = 1;
    return c;
  }

  MapChain chain(int index, const Shift& s, std::optional<double> pedal, double grade, std::vector<double> speeds) const {
    MapChain c;
    c.index = index;
    c.shift = s;
    c.pedal = pedal;
    c.grade_percent = grade;
    c.speeds = std::move(speeds);
    return c;
  }
};

/// The same double, NaN included (a NaN is never == itself).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

TEST_F(MapBooks, ARowReadsBackToTheCellItWasWrittenFromToTheBit) {
  MapCellResult c = cell(0.1 + 0.2, MapObjective::ZeroJerk, MapCellStatus::AcceptableLevel, MapStart::ColdAfterWarm);
  c.type = mapCellTypeWithoutEndPoints(false);
  c.message = "first, \"second\"\nthird";  // a comma, quotes and a newline
  c.duration = 0.23109876543210987;
  c.sync_time = 0.2;
  c.jerk_integral = 1.0 / 3.0;
  c.negative_dissipation_fraction = -0.0;
  c.replay_node_error = 7.03e-307;
  c.peak_shaft_torque = std::numeric_limits<double>::infinity();  // written empty: reads back NaN
  c.peak_shaft_torque_time = 1e300;
  c.shaft_torque_min = -5.5;
  c.output_speed_drop = kNaN;
  c.iterations = 742;
  c.attempts = 3;
  c.stages = 0;  // written empty
  c.finite = false;
  c.wall_time = 1.25;
  c.cpu_time = kNaN;
  const MapChain ch = chain(3, shift("4", "5"), 0.5, 2.0, {12.0});
  const std::string row = mapTableRow(*powertrain, ch, c);
  const std::optional<MapCellResult> back = readMapTableRow(*powertrain, row);
  ASSERT_TRUE(back) << row;
  EXPECT_EQ(mapTableRow(*powertrain, ch, *back), row);
  EXPECT_TRUE(same(back->speed_kmh, c.speed_kmh));
  EXPECT_EQ(back->objective, MapObjective::ZeroJerk);
  EXPECT_EQ(back->type, c.type);
  EXPECT_EQ(toString(back->type), "no end points: downshift");
  EXPECT_EQ(back->status, MapCellStatus::AcceptableLevel);
  EXPECT_EQ(back->start, MapStart::ColdAfterWarm);
  EXPECT_EQ(back->message, "first, \"second\" third");
  EXPECT_TRUE(same(back->duration, c.duration));
  EXPECT_TRUE(same(back->sync_time, 0.2));
  EXPECT_TRUE(same(back->jerk_integral, c.jerk_integral));
  EXPECT_TRUE(same(back->replay_node_error, c.replay_node_error));
  EXPECT_TRUE(std::isnan(back->peak_shaft_torque));
  EXPECT_TRUE(same(back->peak_shaft_torque_time, 1e300));
  EXPECT_TRUE(same(back->shaft_torque_min, -5.5));
  EXPECT_EQ(back->iterations, 742);
  EXPECT_EQ(back->attempts, 3);
  EXPECT_EQ(back->stages, 0);
  EXPECT_FALSE(back->finite);
  ASSERT_EQ(back->energy.size(), c.energy.size());
  for (std::size_t e = 0; e < c.energy.size(); ++e) {
    EXPECT_TRUE(same(back->energy[e], c.energy[e])) << e;
    EXPECT_TRUE(same(back->peak_reaction[e], c.peak_reaction[e])) << e;
    EXPECT_TRUE(same(back->peak_element_torque[e], 100.0)) << e;
  }
  ASSERT_EQ(back->peak_tooth_force.size(), c.peak_tooth_force.size());
  // The times come from the timings row.
  MapCellResult timed = *back;
  ASSERT_TRUE(readMapTimingRow(mapTimingRow(ch, c), timed));
  EXPECT_EQ(timed.wall_time, 1.25);
  EXPECT_TRUE(std::isnan(timed.cpu_time));
  // What is not a row of this table does not read back.
  EXPECT_FALSE(readMapTableRow(*powertrain, row + ",1"));                       // a field too many
  EXPECT_FALSE(readMapTableRow(*powertrain, row.substr(0, row.rfind(','))));    // one too few
  std::string word = row;
  word.replace(word.find(",742,"), 5, ",74x,");
  EXPECT_FALSE(readMapTableRow(*powertrain, word));
  EXPECT_FALSE(readMapTableRow(*powertrain, "\"unclosed," + row));
  EXPECT_FALSE(readMapTimingRow("3,12,min-time,fast,1", timed));
}

TEST_F(MapBooks, TheSummaryCountsHandMadeCellsAsTheyWereCountedByHand) {
  MapSummary s;
  MapCellResult warm = cell(8, MapObjective::MinTime, MapCellStatus::Optimal, MapStart::Warm);
  warm.negative_dissipation_fraction = 1e-7;
  warm.cpu_time = 1.5;
  MapCellResult cold = cell(12, MapObjective::MinTime, MapCellStatus::Optimal, MapStart::Cold);
  cold.iterations = 30;
  cold.negative_dissipation_fraction = 4e-7;
  cold.cpu_time = 2.0;
  // Not warm: among the others.
  MapCellResult retry = cell(10, MapObjective::MinTime, MapCellStatus::Optimal, MapStart::WarmRetry);
  retry.iterations = 50;
  retry.negative_dissipation_fraction = kNaN;
  retry.cpu_time = kNaN;  // left empty in timings.csv: no time
  // Solved, but not optimal.
  MapCellResult acceptable = cell(6, MapObjective::MinTime, MapCellStatus::AcceptableLevel, MapStart::Cold);
  acceptable.iterations = 1000;
  acceptable.negative_dissipation_fraction = 2e-6;  // solved: counts in the worst
  MapCellResult front = cell(8, MapObjective::ZeroJerk, MapCellStatus::Optimal, MapStart::None);  // not min T
  front.iterations = 400;
  MapCellResult failed = cell(4, MapObjective::MinTime, MapCellStatus::MaximumIterations, MapStart::ColdAfterWarm);
  failed.negative_dissipation_fraction = 0.5;  // not solved: not its worst
  failed.iterations = 3000;
  MapCellResult infeasible = cell(4, MapObjective::ZeroJerk, MapCellStatus::Infeasible, MapStart::None);
  infeasible.type = mapCellType(ShiftType::PowerOffUpshift);
  MapCellResult unrepresentable = cell(4, MapObjective::MinTime, MapCellStatus::NotRepresentable, MapStart::Cold);
  unrepresentable.finite = false;
  for (const MapCellResult* c : {&warm, &cold, &retry, &acceptable, &front}) s.add("1-2", *c);
  for (const MapCellResult* c : {&failed, &infeasible, &unrepresentable}) s.add("4-5 pedal 0.5", *c);

  // By name: summary.json's order, not the enum's.
  std::vector<std::pair<std::string, int>> statuses;
  for (const auto& [status, count] : s.statuses) statuses.emplace_back(toString(status), count);
  EXPECT_EQ(statuses, (std::vector<std::pair<std::string, int>>{
                          {"acceptable", 1}, {"infeasible", 1}, {"iteration_limit", 1}, {"not_representable", 1}, {"optimal", 4}}));
  ASSERT_EQ(s.by_shift.keys(), (std::vector<std::string>{"1-2", "4-5 pedal 0.5"}));
  const MapStatusTally& low = s.by_shift.at("1-2");
  EXPECT_EQ(low.solved, 5);
  EXPECT_EQ(low.not_representable + low.infeasible + low.failed, 0);
  const MapStatusTally& high = s.by_shift.at("4-5 pedal 0.5");
  EXPECT_EQ(high.solved, 0);
  EXPECT_EQ(high.failed, 1);
  EXPECT_EQ(high.infeasible, 1);
  EXPECT_EQ(high.not_representable, 1);
  ASSERT_EQ(s.by_type.keys(), (std::vector<std::string>{"power-on upshift", "power-off upshift"}));
  EXPECT_EQ(s.by_type.at("power-on upshift").solved, 5);
  EXPECT_EQ(s.by_type.at("power-off upshift").infeasible, 1);
  // min T's optimal cells only: 10 (warm), 30 and 50 (the others).
  EXPECT_EQ(s.min_time_iterations, (std::vector<double>{10, 30, 50}));
  EXPECT_EQ(s.warm_iterations, (std::vector<double>{10}));
  EXPECT_EQ(s.cold_iterations, (std::vector<double>{30, 50}));
  EXPECT_EQ(median(s.min_time_iterations), 30.0);
  EXPECT_EQ(median(s.cold_iterations), 40.0);
  EXPECT_FALSE(s.all_outputs_finite);
  EXPECT_EQ(s.worst_negative_dissipation_fraction, 2e-6);
  EXPECT_EQ(s.solver_cpu_time, 3.5);
  // The nearest rank: of 1..20, p95 is the 19th value; of none, NaN.
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);
  EXPECT_EQ(nearestRankQuantile(twenty, 0.95), 19.0);
  EXPECT_EQ(nearestRankQuantile(twenty, 0.0), 1.0);
  EXPECT_TRUE(std::isnan(median({})));
  // The key of a chain's cells: its demand and grade where they are not road load and level.
  EXPECT_EQ(mapTallyKey(*powertrain, chain(0, shift("1", "2"), std::nullopt, 0.0, {8.0})), "1-2");
  EXPECT_EQ(mapTallyKey(*powertrain, chain(1, shift("4", "5"), 0.5, 0.0, {8.0})), "4-5 pedal 0.5");
  EXPECT_EQ(mapTallyKey(*powertrain, chain(2, shift("4", "5"), 0.5, -2.5, {8.0})), "4-5 pedal 0.5 grade -2.5 %");
}

class MapStoreTest : public MapBooks {
 protected:
  void SetUp() override {
    dir = testing::tempPath("map-store");
    chains = {chain(0, shift("1", "2"), std::nullopt, 0.0, {6.0, 8.0}), chain(1, shift("4", "5"), std::nullopt, 0.0, {12.0})};
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  /// Chain `index`'s record, as a worker returns it (one objective: a cell per speed).
  std::string record(int index) const {
    const MapChain& c = chains[static_cast<std::size_t>(index)];
    MapChainResult result;
    result.chain = index;
    for (double v : c.speeds)
      result.cells.push_back(cell(v, MapObjective::MinTime, MapCellStatus::Optimal, MapStart::Cold));
    return encodeChainRecord(*powertrain, c, result);
  }
  std::string fingerprint(const MapSolveOptions& options = {}) const {
    return mapFingerprint(*powertrain, chains, {MapObjective::MinTime}, options, true);
  }

  std::string dir;
  std::vector<MapChain> chains;
};

TEST_F(MapStoreTest, ASecondStoreOnTheDirectoryIsRefusedWhileTheFirstHoldsTheLock) {
  {
    MapStore first(dir, *powertrain, chains, 1);
    try {
      MapStore second(dir, *powertrain, chains, 1);
      ADD_FAILURE() << "a second store took the lock";
    } catch (const MapStoreError& e) {
      EXPECT_EQ(e.about(), MapStoreError::About::Directory);
      EXPECT_NE(std::string(e.what()).find("chains/.lock is held"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(MapStore(dir, *powertrain, chains, 1));  // released with the first
}

TEST_F(MapStoreTest, AResumeGoesOnOnlyWithTheSameFingerprintAndKeepsItsRecords) {
  const std::string grid = fingerprint();
  {
    MapStore store(dir, *powertrain, chains, 1);
    EXPECT_EQ(store.begin(grid, false), MapStore::Start::NewMap);
    EXPECT_EQ(store.rows(), 3);
    EXPECT_EQ(store.keep(0, record(0)), 2);
    EXPECT_THROW(store.keep(1, record(0)), std::runtime_error);  // another chain's record
    EXPECT_EQ(store.missingChains(), (std::vector<int>{1}));
  }
  // Another grid (a speed more) or another setting: refused, whatever is on disk.
  MapSolveOptions fewer_intervals;
  fewer_intervals.shift.intervals = 40;
  std::vector<MapChain> other = chains;
  other[1].speeds.push_back(14.0);
  for (const std::string& changed :
       {mapFingerprint(*powertrain, other, {MapObjective::MinTime}, {}, true), fingerprint(fewer_intervals),
        mapFingerprint(*powertrain, chains, {MapObjective::MinTime}, {}, false)}) {
    ASSERT_NE(changed, grid);
    MapStore store(dir, *powertrain, chains, 1);
    try {
      store.begin(changed, true);
      ADD_FAILURE() << "a resume of another fingerprint went on";
    } catch (const MapStoreError& e) {
      EXPECT_EQ(e.about(), MapStoreError::About::Resume);
      EXPECT_NE(std::string(e.what()).find("another grid, settings or input files"), std::string::npos) << e.what();
    }
  }
  // The same: chain 0 is kept from disk, chain 1 is what is left to run.
  MapStore store(dir, *powertrain, chains, 1);
  EXPECT_EQ(store.begin(grid, true), MapStore::Start::Resumed);
  ASSERT_TRUE(store.records()[0]);
  EXPECT_EQ(store.records()[0]->cells.size(), 2u);
  EXPECT_EQ(store.missingChains(), (std::vector<int>{1}));
  EXPECT_EQ(store.rowsKept(), 2);
}

TEST_F(MapStoreTest, ANewMapRemovesTheRecordsOfTheEarlierOne) {
  {
    MapStore store(dir, *powertrain, chains, 1);
    store.begin(fingerprint(), false);
    store.keep(0, record(0));
  }
  MapStore store(dir, *powertrain, chains, 1);
  EXPECT_EQ(store.begin(fingerprint(), false), MapStore::Start::NewMap);
  EXPECT_FALSE(std::filesystem::exists(dir + "/chains/chain-00000.txt"));
  EXPECT_EQ(store.missingChains(), (std::vector<int>{0, 1}));
}

}  // namespace
}  // namespace atshift
