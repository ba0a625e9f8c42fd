// `atshift map`: the table does not depend on the schedule (one worker or two, and a run
// resumed after an interruption gives the same bytes), --resume runs only what is missing and
// refuses another grid or a record holding a word the table does not write, and bad grid values
// are rejected by name.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;
using namespace std::chrono_literals;

/// Four chains (1-2 and 4-5, road load and pedal 0.5) of two speeds, min T: eight problems.
std::vector<std::string> smallMap(const std::string& out, const std::string& jobs) {
  return {"map", referencePowertrain(), "--shifts", "1-2,4-5", "--pedal", "road,0.5", "--speeds", "2",
          "--objectives", "min-time", "--jobs", jobs, "--out", out};
}

/// The map of smallMap with one worker, computed once for the suite.
const std::string& serialTable() {
  static const std::string table = [] {
    const std::string dir = tempPath("map-serial");
    const CliRun run = runCli(smallMap(dir, "1"));
    EXPECT_EQ(run.status, 0) << run.err;
    std::string text = readText(dir + "/map.csv");
    std::filesystem::remove_all(dir);
    return text;
  }();
  return table;
}

TEST(CliMap, TheTableIsTheSameToTheByteForOneWorkerAndForTwo) {
  const std::string& serial = serialTable();
  const std::vector<std::string> lines = splitLines(serial);
  ASSERT_EQ(lines.size(), 9u);  // the header and eight rows
  EXPECT_EQ(lines[0].rfind("shift,type,pedal,grade_percent,speed_kmh,objective,status,start,", 0), 0u);
  int warm = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_NE(lines[i].find(",min-time,optimal,"), std::string::npos) << lines[i];
    warm += lines[i].find(",optimal,warm,") != std::string::npos;
  }
  EXPECT_EQ(warm, 4);  // the second cell of each chain converges from its neighbour
  const std::string dir = tempPath("map-two");
  const CliRun run = runCli(smallMap(dir, "2"));
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(readText(dir + "/map.csv"), serial);
  EXPECT_NE(run.err.find("map: 8/8 problems"), std::string::npos) << run.err;  // the progress line
  const std::string summary = readText(dir + "/summary.json");
  EXPECT_NE(summary.find("\"workers\": 2"), std::string::npos) << summary;
  // The tallies: per shift and demand (each of the four chains solved), and per type.
  const YAML::Node tallies = YAML::LoadFile(dir + "/summary.json");
  ASSERT_EQ(tallies["shifts"].size(), 4u);
  const char* keys[] = {"1-2", "1-2 pedal 0.5", "4-5", "4-5 pedal 0.5"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(tallies["shifts"][i]["shift"].as<std::string>(), keys[i]);
    EXPECT_EQ(tallies["shifts"][i]["solved"].as<int>(), 2) << keys[i];
  }
  int typed = 0;
  for (const YAML::Node& type : tallies["types"]) typed += type["solved"].as<int>() + type["failed"].as<int>();
  EXPECT_EQ(typed, 8);
  // Four chains, four records, and the timings beside the table.
  int records = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir + "/chains"))
    records += e.path().filename().string().rfind("chain-", 0) == 0;
  EXPECT_EQ(records, 4);
  EXPECT_EQ(splitLines(readText(dir + "/timings.csv")).size(), 9u);
  // One grade, two demands: a speed x pedal heat map per shift, and the index of them.
  const std::string index = readText(dir + "/plots/index.html");
  EXPECT_NE(index.find("<img src=\"1-2-min-time.png\""), std::string::npos) << index;
  EXPECT_NE(index.find("<img src=\"4-5-min-time.png\""), std::string::npos) << index;
  EXPECT_GT(std::filesystem::file_size(dir + "/plots/1-2-min-time.png"), 1000u);
  std::filesystem::remove_all(dir);
}

TEST(CliMap, ResumeRunsOnlyTheMissingChainsAndGivesTheSameTable) {
  const std::string dir = tempPath("map-resume");
  ASSERT_EQ(runCli(smallMap(dir, "2")).status, 0);
  // As if the run had stopped before chains 1 and 3 were written.
  std::filesystem::remove(dir + "/chains/chain-00001.txt");
  std::filesystem::remove(dir + "/chains/chain-00003.txt");
  std::filesystem::remove(dir + "/map.csv");
  std::vector<std::string> args = smallMap(dir, "2");
  args.push_back("--resume");
  const CliRun run = runCli(args);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("(4 already done)"), std::string::npos) << run.err;
  EXPECT_NE(readText(dir + "/summary.json").find("\"chains_solved\": 2"), std::string::npos);
  EXPECT_EQ(readText(dir + "/map.csv"), serialTable());
  // A resume with nothing missing solves nothing and writes the same table.
  const CliRun again = runCli(args);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(readText(dir + "/summary.json").find("\"chains_solved\": 0"), std::string::npos);
  EXPECT_EQ(readText(dir + "/map.csv"), serialTable());
  // A record whose status names none (edited by hand): refused by its file, line and column.
  const std::string record_path = dir + "/chains/chain-00000.txt";
  std::string record = readText(record_path);
  const std::size_t status = record.find(",min-time,optimal,");
  ASSERT_NE(status, std::string::npos) << record;
  record.replace(status, 18, ",min-time,optimum,");
  std::ofstream(record_path, std::ios::binary | std::ios::trunc) << record;
  const CliRun edited = runCli(args);
  expectInvalidInput(edited);
  EXPECT_NE(edited.err.find("chain-00000.txt:2: status: column 7: "), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("got 'optimum'"), std::string::npos) << edited.err;
  std::filesystem::remove_all(dir);
}

TEST(CliMap, AnInterruptedMapLeavesNoTableAndResumesToTheSameOne) {
  const std::string dir = tempPath("map-interrupt"), out = tempPath("map-out"), err = tempPath("map-err");
  const int pid = startCli(smallMap(dir, "2"), out, err);
  // Interrupt once the first chain is on disk (before the last one is).
  const auto deadline = std::chrono::steady_clock::now() + 600s;
  while (!std::filesystem::exists(dir + "/chains/chain-00000.txt") && !std::filesystem::exists(dir + "/chains/chain-00001.txt") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(20ms);
  ::kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  const std::string message = readText(err);
  if (WEXITSTATUS(status) == 0) {
    GTEST_SKIP() << "the map finished before the interrupt arrived";
  }
  EXPECT_EQ(WEXITSTATUS(status), 130) << message;
  EXPECT_NE(message.find("--resume runs the rest"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(dir + "/map.csv"));
  for (const auto& e : std::filesystem::directory_iterator(dir + "/chains"))
    EXPECT_EQ(e.path().filename().string().find(".partial-"), std::string::npos) << e.path();
  std::vector<std::string> args = smallMap(dir, "2");
  args.push_back("--resume");
  const CliRun run = runCli(args);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(readText(dir + "/map.csv"), serialTable());
  std::filesystem::remove_all(dir);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
}

TEST(CliMap, ResumeRefusesAnotherGridAndStartsAMapWhereThereIsNone) {
  const std::string dir = tempPath("map-other");
  std::vector<std::string> args = {"map", referencePowertrain(), "--shifts", "4-5", "--speeds", "12.0",
                                   "--objectives", "min-time", "--jobs", "1", "--resume", "--out", dir};
  CliRun run = runCli(args);  // nothing to resume: a new map
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("nothing to resume"), std::string::npos) << run.err;
  EXPECT_EQ(splitLines(readText(dir + "/map.csv")).size(), 2u);
  std::vector<std::string> other = args;
  other[5] = "14.0";
  run = runCli(other);
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("--resume"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("another grid"), std::string::npos) << run.err;
  // Nor does a changed setting pass.
  other = args;
  other.insert(other.end() - 2, {"--intervals", "40"});
  run = runCli(other);
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("another grid, settings"), std::string::npos) << run.err;
  std::filesystem::remove_all(dir);
}

TEST(CliMap, ResumeRefusesAMapWhoseGearboxFileChanged) {
  // The powertrain named by a relative path, its gearbox relative to it: the case where a
  // fingerprint that resolved the gearbox twice would read nothing and see no change.
  namespace fs = std::filesystem;
  const fs::path copies = tempPath("map-files");
  fs::create_directories(copies);
  fs::copy_file(referencePowertrain(), copies / "a40g-hauler.yaml");
  fs::copy_file(referenceGearbox(), copies / "nezhadali2015-9speed.yaml");
  const std::string powertrain = fs::relative(copies / "a40g-hauler.yaml", fs::current_path()).string();
  const std::string dir = tempPath("map-edited");
  std::vector<std::string> args = {"map", powertrain, "--shifts", "4-5", "--speeds", "12.0", "--objectives", "min-time",
                                   "--jobs", "1", "--out", dir};
  ASSERT_EQ(runCli(args).status, 0);
  {
    std::ofstream gearbox(copies / "nezhadali2015-9speed.yaml", std::ios::app);
    gearbox << "# edited after the map started\n";
  }
  args.push_back("--resume");
  const CliRun run = runCli(args);
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("another grid, settings or input files"), std::string::npos) << run.err;
  fs::remove_all(dir);
  fs::remove_all(copies);
}

TEST(CliMap, BadGridValuesAreRejectedByName) {
  const std::string dir = tempPath("map-bad");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--speeds", "0"}, "--speeds"},          {{"--speeds", "10,-5"}, "--speeds"},
      {{"--speeds", "fast"}, "--speeds"},       {{"--speeds", "10,nan"}, "--speeds"},
      {{"--pedal", "1.5"}, "--pedal"},          {{"--pedal", "full"}, "--pedal"},
      {{"--grade", "50"}, "--grade"},           {{"--grade", ""}, "--grade"},
      {{"--objectives", "min-jerk"}, "--objectives"}, {{"--jobs", "-1"}, "--jobs"},
      {{"--shifts", "1-12"}, "--shifts"},       {{"--shifts", "2-2"}, "--shifts"},
      {{"--intervals", "1"}, "--intervals"},    {{"--time-budget", "-1"}, "--time-budget"},
  };
  for (const auto& [extra, option] : cases) {
    std::vector<std::string> args = {"map", referencePowertrain(), "--out", dir};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliRun run = runCli(args);
    expectInvalidInput(run);
    EXPECT_NE(run.err.find(option), std::string::npos) << extra[0] << " " << extra[1] << ": " << run.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/map.csv"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atshift
