// The files of a solved shift and of a front (shift_solution_files.hpp), written from a
// ShiftResult alone: summary.json read back says what the result says (duration, sync, energies
// by element, end speed, status, what it cost), the trajectory has a row per sample, a result
// that did not converge leaves its last iterate under a name that says so and no trajectory.csv,
// and a front leaves every point, front.csv and a summary of each point and of min T.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "atshift/optimization/solve_shift.hpp"
#include "atshift/reporting/shift_solution_files.hpp"
#include "support/reference_powertrain.hpp"
#include "support/temporary_directory.hpp"

namespace atshift {
namespace {

std::size_t lineCount(const std::string& path) {
  std::ifstream in(path);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines;
}

class ShiftResultFilesTest : public testing::ReferencePowertrainTest {
 protected:
  ShiftRequest coarse() const {
    ShiftRequest r;
    r.options.intervals = 10;
    return r;
  }
};

TEST_F(ShiftResultFilesTest, TheSummaryReadBackSaysWhatTheResultSays) {
  const ShiftResult r = solveShift(ShiftProblem(*powertrain, shift("1", "2"), 6.0), coarse());
  ASSERT_TRUE(r.optimal());
  const testing::TemporaryDirectory dir("shift-result");
  writeShiftResult(dir.path().string(), r, false);
  const YAML::Node summary = YAML::LoadFile(dir.file("summary.json"));  // JSON is YAML's flow style
  EXPECT_EQ(summary["shift"].as<std::string>(), "1-2");
  EXPECT_EQ(summary["type"].as<std::string>(), "power-on upshift");
  EXPECT_EQ(summary["status"].as<std::string>(), r.statusName());
  EXPECT_TRUE(summary["converged"].as<bool>());
  EXPECT_DOUBLE_EQ(summary["shift_duration_s"].as<double>(), r.timing.duration);
  EXPECT_DOUBLE_EQ(summary["sync_time_s"].as<double>(), r.timing.sync);
  EXPECT_DOUBLE_EQ(summary["settling_time_s"].as<double>(), *r.timing.steady);
  EXPECT_DOUBLE_EQ(summary["jerk_integral"].as<double>(), r.metrics.jerk_integral);
  EXPECT_DOUBLE_EQ(summary["end_speed_kmh"].as<double>(), *r.end.speed_kmh);
  ASSERT_EQ(summary["energy_dissipated_J"].size(), r.metrics.dissipated_energy.size());
  for (const NamedValue& e : r.metrics.dissipated_energy)
    EXPECT_DOUBLE_EQ(summary["energy_dissipated_J"][e.name].as<double>(), e.value) << e.name;
  for (const NamedValue& e : r.metrics.peak_reaction)
    EXPECT_DOUBLE_EQ(summary["peak_reaction_torque_Nm"][e.name].as<double>(), e.value) << e.name;
  EXPECT_EQ(summary["total_ipopt_iterations"].as<int>(), r.statistics.total_iterations);
  EXPECT_EQ(summary["intervals"].as<int>(), 10);
  EXPECT_FALSE(summary["end_definition"]) << "min T has no end of the front";
  EXPECT_EQ(lineCount(dir.file("trajectory.csv")), r.torque->trajectory.t.size() + 1) << "a header and a row per sample";
  EXPECT_FALSE(std::filesystem::exists(dir.file("controls.png"))) << "no plots asked for";
}

TEST_F(ShiftResultFilesTest, AResultThatDidNotConvergeLeavesItsLastIterateAndItsStatus) {
  ShiftRequest request = coarse();
  request.options.ipopt.max_iterations = 2;
  request.options.time_budget = 1.0;  // the ladder and the continuation stop early too
  const ShiftResult r = solveShift(ShiftProblem(*powertrain, shift("1", "2"), 6.0), request);
  ASSERT_FALSE(r.converged());
  const testing::TemporaryDirectory dir("shift-result-failed");
  writeShiftResult(dir.path().string(), r, true);
  EXPECT_TRUE(std::filesystem::exists(dir.file("last-iterate-trajectory.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("trajectory.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("controls.png"))) << "no plots of what is not a solution";
  const YAML::Node summary = YAML::LoadFile(dir.file("summary.json"));
  EXPECT_FALSE(summary["converged"].as<bool>());
  EXPECT_EQ(summary["status"].as<std::string>(), ocp::toString(r.statistics.solver_status));
}

TEST(ShiftResultFiles, AResultWithoutItsControlsSolutionIsRefusedAndNothingIsWritten) {
  const testing::TemporaryDirectory dir("shift-result-empty");
  EXPECT_THROW(writeShiftResult(dir.path().string(), ShiftResult{}, false), std::invalid_argument);
  EXPECT_THROW(writeShiftFront(dir.path().string(), ShiftFront{}, false), std::invalid_argument);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST_F(ShiftResultFilesTest, AFrontLeavesEveryPointItsCsvAndASummaryOfEachPointAndOfMinT) {
  const ShiftFront front = solveFront(ShiftProblem(*powertrain, shift("1", "2"), 6.0), 3, coarse());
  ASSERT_TRUE(front.allConverged());
  ASSERT_EQ(front.points.size(), 3u);
  const testing::TemporaryDirectory dir("shift-front");
  writeShiftFront(dir.path().string(), front, false);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::filesystem::exists(dir.file("point-" + std::to_string(i) + "-trajectory.csv"))) << i;
  EXPECT_EQ(lineCount(dir.file("front.csv")), 4u);
  const YAML::Node summary = YAML::LoadFile(dir.file("summary.json"));
  EXPECT_TRUE(summary["complete"].as<bool>());
  EXPECT_EQ(summary["compromise"].as<int>(), front.compromise);
  ASSERT_EQ(summary["points"].size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_DOUBLE_EQ(summary["points"][i]["shift_duration_s"].as<double>(), front.points[i].timing.duration) << i;
  EXPECT_DOUBLE_EQ(summary["min_time"]["shift_duration_s"].as<double>(), front.min_time->timing.duration);
  EXPECT_LT(front.points.front().timing.duration, front.points.back().timing.duration);
  EXPECT_GT(front.points.front().metrics.jerk_integral, front.points.back().metrics.jerk_integral);
}

}  // namespace
}  // namespace atshift
