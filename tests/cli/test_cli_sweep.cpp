// The robustness sweep on a reduced grid: every run ends with a status, no output is
// non-finite, and the table counts every run (the full sweep is `atshift sweep` with its
// defaults, README "Robustness"). The sweep is a preset of `atshift map` (every cell from
// nothing, a level road): its table is the map's map.csv, its tallies in the map's summary.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;

TEST(CliSweep, ReducedGridEndsEveryRunWithAStatusAndFiniteOutputs) {
  const std::string dir = tempPath("sweep");
  const CliRun run = runCli({"sweep", referencePowertrain(), "--shifts", "1-2,3-4,5-6", "--speeds", "2",
                             "--objectives", "min-time", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_TRUE(summary["all_outputs_finite"].as<bool>());
  EXPECT_EQ(summary["problems"].as<int>(), 6);
  // The replay's worst motoring friction over the solved runs, far below the bound of 1e-4 (and
  // the largest of the rows', below).
  const double worst = summary["worst_negative_dissipation_fraction"].as<double>();
  EXPECT_LT(worst, 1e-4);
  int counted = 0;
  for (const YAML::Node& shift : summary["shifts"])
    counted += shift["solved"].as<int>() + shift["not_representable"].as<int>() + shift["infeasible"].as<int>() +
               shift["failed"].as<int>();
  EXPECT_EQ(counted, 6);
  int typed = 0;
  for (const YAML::Node& type : summary["types"]) {
    EXPECT_EQ(type["type"].as<std::string>(), "power-on upshift");  // road load on a level road: the engine drives
    typed += type["solved"].as<int>() + type["not_representable"].as<int>() + type["infeasible"].as<int>() +
             type["failed"].as<int>();
  }
  EXPECT_EQ(typed, 6);
  const std::set<std::string> known{"optimal", "acceptable", "infeasible", "local_infeasibility", "iteration_limit", "time_limit",
                                    "numerical_failure", "invalid_problem", "no_operating_point", "not_representable"};
  const std::vector<std::string> lines = splitLines(readText(dir + "/map.csv"));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0].rfind("shift,type,pedal,grade_percent,speed_kmh,objective,status,start,duration_s,sync_time_s,"
                           "jerk_integral,iterations,attempts,stages,negative_dissipation_fraction,replay_node_error,finite,",
                           0),
            0u)
      << lines[0];
  double worst_row = 0.0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> fields;
    std::stringstream row(lines[i]);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_GE(fields.size(), 17u) << lines[i];
    if (fields[6] == "optimal" || fields[6] == "acceptable") worst_row = std::max(worst_row, std::stod(fields[14]));
    EXPECT_EQ(fields[1], "power-on upshift") << lines[i];
    EXPECT_EQ(fields[2], "road") << lines[i];
    EXPECT_EQ(fields[3], "0") << lines[i];  // a level road
    EXPECT_TRUE(known.count(fields[6])) << lines[i];
    EXPECT_EQ(fields[7], "cold") << lines[i];  // every run from nothing
    EXPECT_EQ(fields[13], "1") << lines[i];  // stages: the adjacent upshifts solve in one phase
    EXPECT_EQ(fields[16], "yes") << lines[i];  // finite
    EXPECT_EQ(lines[i].find("nan"), std::string::npos) << lines[i];
  }
  EXPECT_GT(worst_row, 0.0);  // the replay's round-off: the check is not vacuous
  EXPECT_NEAR(worst, worst_row, 1e-12 * worst_row);
  std::filesystem::remove_all(dir);
}

TEST(CliSweep, TheSpeedsSpanTheLongestRangeWithEndPointsNotALonePointAtACrawl) {
  // The hauler's 8-9 coasting (pedal 0): both gears have a quasi-steady point at 0.25 km/h (the
  // converter near stall, phi 0.012), none from 0.5 up to 19 km/h, and all of them from 19.25 to 42.75 km/h.
  // The sweep spreads its speeds over the latter (it once ran the lone point three times).
  const std::string dir = tempPath("sweep_range");
  const CliRun run = runCli({"sweep", referencePowertrain(), "--shifts", "8-9", "--pedal", "0", "--speeds", "3",
                             "--objectives", "min-time", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  const std::vector<std::string> lines = splitLines(readText(dir + "/map.csv"));
  ASSERT_EQ(lines.size(), 4u);
  std::set<double> speeds;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> fields;
    std::stringstream row(lines[i]);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_GE(fields.size(), 7u);
    speeds.insert(std::stod(fields[4]));
    EXPECT_EQ(fields[6], "optimal") << lines[i];
  }
  ASSERT_EQ(speeds.size(), 3u);
  EXPECT_GT(*speeds.begin(), 19.0);
  EXPECT_LT(*speeds.rbegin(), 43.0);
  std::filesystem::remove_all(dir);
}

TEST(CliSweep, BadOptionsExitTwo) {
  expectInvalidInput(runCli({"sweep", referencePowertrain(), "--speeds", "0", "--out", tempPath("never")}));
  expectInvalidInput(runCli({"sweep", referencePowertrain(), "--objectives", "fastest", "--out", tempPath("never")}));
  expectInvalidInput(runCli({"sweep", referencePowertrain(), "--shifts", "1-R", "--out", tempPath("never")}));
  expectInvalidInput(runCli({"sweep", referencePowertrain(), "--time-budget", "-1", "--out", tempPath("never")}));
  expectInvalidInput(runCli({"sweep", referencePowertrain(), "--shifts", "sideways", "--out", tempPath("never")}));
  for (const char* pedal : {"1.5", "-0.1", "full", "road,2"})
    expectInvalidInput(runCli({"sweep", referencePowertrain(), "--pedal", pedal, "--out", tempPath("never")}));
}

}  // namespace
}  // namespace atshift
