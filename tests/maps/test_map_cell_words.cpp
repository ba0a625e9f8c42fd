// The words of map.csv (issue 33): every status, type, objective and start a row can hold reads
// back as the value it was written from, by name and through a whole row; the names are the
// table's, fixed (the solver's own for its statuses); and a word that names nothing, read back
// from a chain record on --resume, is an InputError naming the record's file, line and column,
// while a worker's record with one is the worker's bug.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "atshift/core/input_error.hpp"
#include "atshift/maps/map_cell_status.hpp"
#include "atshift/maps/map_store.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "support/cli_runner.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using testing::ReferencePowertrainTest;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class MapCellWords : public ReferencePowertrainTest {
 protected:
  /// A cell of this gearbox that a row can hold, with the words given.
  MapCellResult cell(double speed, std::optional<MapObjective> objective, MapCellStatus status, MapCellType type,
                     MapStart start) const {
    MapCellResult c;
    c.speed_kmh = speed;
    c.objective = objective;
    c.status = status;
    c.type = type;
    c.start = start;
    const std::size_t elements = powertrain->gearbox().elements.size();
    c.energy.assign(elements, kNaN);
    c.peak_reaction = c.peak_element_torque = c.energy;
    c.peak_tooth_force.assign(powertrain->gearbox().gearsets.size(), kNaN);
    c.iterations = 12;
    c.attempts = 1;
    c.stages = 1;
    return c;
  }
  MapChain chain(int index, std::vector<double> speeds) const {
    MapChain c;
    c.index = index;
    c.shift = shift("1", "2");
    c.speeds = std::move(speeds);
    return c;
  }
};

TEST(MapCellStatusWords, EveryStatusReadsBackAsItselfByTheTablesOwnName) {
  // The list is the enum, every value once in its order.
  ASSERT_EQ(std::size(kMapCellStatuses), static_cast<std::size_t>(MapCellStatus::LoadLimitBelowEnd) + 1);
  for (std::size_t i = 0; i < std::size(kMapCellStatuses); ++i)
    EXPECT_EQ(static_cast<std::size_t>(kMapCellStatuses[i]), i);
  // The names map.csv writes, in the enum's order: fixed, since tables on disk hold them.
  const std::vector<std::string> names = {
      "optimal",          "acceptable",       "local_infeasibility", "infeasible",         "iteration_limit",
      "time_limit",       "interrupted",      "numerical_failure",   "invalid_problem",    "at_artificial_bound",
      "not_representable", "no_operating_point", "load_limit_below_end"};
  ASSERT_EQ(names.size(), std::size(kMapCellStatuses));
  std::set<std::string> distinct;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const MapCellStatus s = kMapCellStatuses[i];
    EXPECT_EQ(toString(s), names[i]);
    const std::optional<MapCellStatus> back = parseMapCellStatus(toString(s));
    ASSERT_TRUE(back) << names[i];
    EXPECT_EQ(*back, s) << names[i] << " read back as " << toString(*back);
    distinct.insert(toString(s));
  }
  EXPECT_EQ(distinct.size(), names.size());
  for (const char* bad : {"", "Optimal", "optimal ", " optimal", "unknown", "?", "not representable", "-"})
    EXPECT_FALSE(parseMapCellStatus(bad)) << "'" << bad << "'";
}

TEST(MapCellStatusWords, EachSolverStatusIsOneCellStatusOfTheSolversName) {
  using S = ocp::SolveStatus;
  std::set<MapCellStatus> seen;
  for (S s : {S::Optimal, S::AcceptableLevel, S::LocalInfeasibility, S::Infeasible, S::MaximumIterations,
              S::MaximumTime, S::Interrupted, S::NumericalFailure, S::InvalidProblem, S::AtArtificialBound}) {
    EXPECT_STREQ(toString(mapCellStatus(s)), ocp::toString(s));
    EXPECT_EQ(mapCellStatus(s, false), mapCellStatus(s));
    EXPECT_EQ(mapCellStatus(s, true), MapCellStatus::NotRepresentable) << ocp::toString(s);
    seen.insert(mapCellStatus(s));
  }
  EXPECT_EQ(seen.size(), 10u);  // none shares a cell status with another
  EXPECT_FALSE(seen.count(MapCellStatus::NotRepresentable) || seen.count(MapCellStatus::NoOperatingPoint) ||
               seen.count(MapCellStatus::LoadLimitBelowEnd));
}

TEST(MapCellStatusWords, EveryTypeObjectiveAndStartReadsBackAsItself) {
  const std::vector<std::pair<MapCellType, std::string>> types = {
      {mapCellType(ShiftType::PowerOnUpshift), "power-on upshift"},
      {mapCellType(ShiftType::PowerOnDownshift), "power-on downshift"},
      {mapCellType(ShiftType::PowerOffUpshift), "power-off upshift"},
      {mapCellType(ShiftType::PowerOffDownshift), "power-off downshift"},
      {mapCellTypeWithoutEndPoints(true), "no end points: upshift"},
      {mapCellTypeWithoutEndPoints(false), "no end points: downshift"}};
  for (const auto& [type, name] : types) {
    EXPECT_EQ(toString(type), name);
    const std::optional<MapCellType> back = parseMapCellType(name);
    ASSERT_TRUE(back) << name;
    EXPECT_EQ(toString(*back), name);
    EXPECT_TRUE(*back == type) << name;
  }
  EXPECT_TRUE(mapCellType(ShiftType::PowerOffUpshift).upshift);
  EXPECT_FALSE(mapCellType(ShiftType::PowerOnDownshift).upshift);
  EXPECT_FALSE(mapCellTypeWithoutEndPoints(true).type);
  for (const char* bad : {"", "upshift", "no end points: ", "no end points: sideways", "power-on  upshift"})
    EXPECT_FALSE(parseMapCellType(bad)) << "'" << bad << "'";
  for (MapObjective m : {MapObjective::MinTime, MapObjective::ZeroJerk}) EXPECT_EQ(parseMapObjective(toString(m)), m);
  EXPECT_FALSE(parseMapObjective("-"));  // the table's "no objective", not an objective
  EXPECT_FALSE(parseMapObjective("min-jerk"));
  for (MapStart s : {MapStart::Cold, MapStart::Warm, MapStart::ColdAfterWarm, MapStart::WarmRetry, MapStart::None})
    EXPECT_EQ(parseMapStart(toString(s)), s) << toString(s);
  EXPECT_FALSE(parseMapStart("hot"));
}

TEST_F(MapCellWords, EveryStatusAndTypeReadsBackThroughARowOfTheTable) {
  const MapChain ch = chain(0, {8.0});
  const MapCellType types[] = {mapCellType(ShiftType::PowerOnUpshift), mapCellType(ShiftType::PowerOffDownshift),
                               mapCellTypeWithoutEndPoints(true), mapCellTypeWithoutEndPoints(false)};
  std::size_t k = 0;
  for (MapCellStatus s : kMapCellStatuses) {
    const MapCellType type = types[k++ % std::size(types)];
    const MapCellResult c = cell(8.0, MapObjective::ZeroJerk, s, type, MapStart::WarmRetry);
    const std::string row = mapTableRow(*powertrain, ch, c);
    EXPECT_NE(row.find(std::string(",zero-jerk,") + toString(s) + ",warm_retry,"), std::string::npos) << row;
    const std::optional<MapCellResult> back = readMapTableRow(*powertrain, row);
    ASSERT_TRUE(back) << row;
    EXPECT_EQ(back->status, s) << toString(s) << " read back as " << toString(back->status);
    EXPECT_TRUE(back->type == type) << toString(type) << " read back as " << toString(back->type);
    EXPECT_EQ(back->objective, MapObjective::ZeroJerk);
    EXPECT_EQ(back->start, MapStart::WarmRetry);
    EXPECT_EQ(mapTableRow(*powertrain, ch, *back), row);
  }
  // The row of a chain without speeds: objective "-", none read back; so in timings.csv.
  const MapChain none = chain(1, {});
  MapCellResult c =
      cell(kNaN, std::nullopt, MapCellStatus::NoOperatingPoint, mapCellTypeWithoutEndPoints(true), MapStart::None);
  const std::string row = mapTableRow(*powertrain, none, c);
  EXPECT_EQ(row.rfind("1-2,no end points: upshift,road,0,,-,no_operating_point,-,", 0), 0u) << row;
  const std::optional<MapCellResult> back = readMapTableRow(*powertrain, row);
  ASSERT_TRUE(back) << row;
  EXPECT_FALSE(back->objective);
  EXPECT_EQ(mapTimingRow(none, c), "1,,-,0,0");
  EXPECT_TRUE(readMapTimingRow(mapTimingRow(none, c), c));
}

/// `text` with the first `from` after `after` replaced by `to` (the test fails where there is none).
std::string replaced(std::string text, const std::string& from, const std::string& to, std::size_t after = 0) {
  const std::size_t at = text.find(from, after);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

/// The position of line `line` (1-based) in `text`.
std::size_t lineStart(const std::string& text, int line) {
  std::size_t at = 0;
  for (int i = 1; i < line; ++i) at = text.find('\n', at) + 1;
  return at;
}

TEST_F(MapCellWords, ABadWordReadBackFromAChainRecordIsAnInputErrorNamingTheFileLineAndColumn) {
  const std::string dir = testing::tempPath("map-words");
  const std::vector<MapChain> chains = {chain(0, {6.0, 8.0})};
  const std::string grid = mapFingerprint(*powertrain, chains, {MapObjective::MinTime}, {}, true);
  MapChainResult result;
  result.chain = 0;
  for (double v : chains[0].speeds)
    result.cells.push_back(
        cell(v, MapObjective::MinTime, MapCellStatus::Optimal, mapCellType(ShiftType::PowerOnUpshift), MapStart::Cold));
  const std::string record = encodeChainRecord(*powertrain, chains[0], result);
  {
    MapStore store(dir, *powertrain, chains, 1);
    store.begin(grid, false);
    ASSERT_EQ(store.keep(0, record), 2);
  }
  const std::string path = dir + "/chains/chain-00000.txt";
  // Lines: 1 the record's own, 2 and 3 the rows of map.csv, 4 and 5 their timings.
  struct Case {
    int line;
    std::string from, word, item, column;
  };
  const std::vector<Case> cases = {
      {3, "optimal", "optimum", "status", "column 7"},
      {2, "optimal", "Optimal", "status", "column 7"},
      {2, "min-time", "min-tme", "objective", "column 6"},
      {3, "power-on upshift", "power-on sideshift", "type", "column 2"},
      {2, "cold", "hot", "start", "column 8"},
      {5, "min-time", "zero", "objective", "column 3"},
  };
  for (const Case& k : cases) {
    // The word as a whole field (between commas, or first after the shift).
    const std::string bad = replaced(record, k.from + ",", k.word + ",", lineStart(record, k.line));
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      out << bad;
    }
    try {
      MapStore store(dir, *powertrain, chains, 1);
      store.begin(grid, true);
      ADD_FAILURE() << "a record with " << k.word << " was read back";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path) << e.what();
      EXPECT_EQ(e.line(), k.line) << e.what();
      EXPECT_EQ(e.item(), k.item) << e.what();
      EXPECT_NE(e.detail().find(k.column + ": expected "), std::string::npos) << e.what();
      EXPECT_NE(e.detail().find("got '" + k.word + "'"), std::string::npos) << e.what();
    }
    // A worker's record with the same word is the worker's bug, not the user's input.
    MapStore fresh(dir, *powertrain, chains, 1);
    fresh.begin(grid, false);
    try {
      fresh.keep(0, bad);
      ADD_FAILURE() << "a worker's record with " << k.word << " was kept";
    } catch (const InputError& e) {
      ADD_FAILURE() << "an InputError for a worker's record: " << e.what();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("malformed record for chain 0"), std::string::npos) << e.what();
    }
    ASSERT_EQ(fresh.keep(0, record), 2);  // the good record, for the next case's resume
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atshift
