// Ctrl-C and `kill` during `atshift simulate`: the run stops at its next step, says on
// stderr (one line) that it was interrupted, when, and that nothing was written; it exits
// 128 + the signal (130 for SIGINT, 143 for SIGTERM) and leaves no file behind: no
// .partial-* temporary, no trajectory.csv, no summary.json (README, "Exit status").
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;
using namespace std::chrono_literals;

/// True once the process catches `signal` (its SigCgt mask in /proc/<pid>/status), i.e. the
/// CLI has installed its handler and started the run.
bool catchesSignal(pid_t pid, int signal) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("SigCgt:", 0) != 0) continue;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    return (mask >> (signal - 1)) & 1ULL;
  }
  return false;
}

/// waitpid with a deadline; kills the process and returns -1 when it does not end in time.
int waitWithTimeout(pid_t pid, std::chrono::seconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int raw = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    const pid_t done = ::waitpid(pid, &raw, WNOHANG);
    if (done == pid) return raw;
    std::this_thread::sleep_for(20ms);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &raw, 0);
  return -1;
}

struct InterruptedRun {
  int raw_status = -1;
  std::string out, err;
};

/// Runs the CLI with `args`, sends `signal` a second after it has installed its handler.
InterruptedRun interruptCommand(const std::vector<std::string>& args, int signal) {
  const std::string out = tempPath("int_out.txt"), err = tempPath("int_err.txt");
  const pid_t pid = startCli(args, out, err);
  InterruptedRun run;
  if (pid < 0) {
    ADD_FAILURE() << "fork failed";
    return run;
  }
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  bool exited = false;
  while (!catchesSignal(pid, signal) && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &run.raw_status, WNOHANG) == pid) {
      exited = true;  // it failed before starting the run: the checks below say how
      break;
    }
    std::this_thread::sleep_for(10ms);
  }
  if (!exited) {
    EXPECT_TRUE(catchesSignal(pid, signal)) << "the CLI never installed its handler";
    std::this_thread::sleep_for(1s);
    ::kill(pid, signal);
    run.raw_status = waitWithTimeout(pid, 60s);
  }
  run.out = readText(out);
  run.err = readText(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return run;
}

/// A long simulate (600 s at 5e-4 s steps, 1.2e6 steps: far longer than the test) into `dir`.
InterruptedRun interruptSimulate(const std::string& dir, int signal) {
  return interruptCommand({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "600",
                           "--step", "5e-4", "--out", dir},
                          signal);
}

std::vector<std::string> filesIn(const std::string& dir) {
  std::vector<std::string> names;
  if (!std::filesystem::exists(dir)) return names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  return names;
}

void expectCleanInterrupt(const InterruptedRun& run, int expected_status, const std::string& signal_name) {
  ASSERT_NE(run.raw_status, -1) << "the interrupted run did not stop within 60 s";
  ASSERT_TRUE(WIFEXITED(run.raw_status)) << "killed by the signal instead of stopping cleanly; stderr: " << run.err;
  EXPECT_EQ(WEXITSTATUS(run.raw_status), expected_status) << run.err;
  EXPECT_EQ(run.out, "") << "nothing may look like a result on stdout";
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("interrupted by " + signal_name + " at t = "), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("of 600 s; nothing written to "), std::string::npos) << run.err;
}

TEST(CliInterrupt, SigintStopsTheSimulationWritesNothingAndExits130) {
  const std::string dir = tempPath("interrupted");
  const InterruptedRun run = interruptSimulate(dir, SIGINT);
  expectCleanInterrupt(run, 130, "SIGINT");
  EXPECT_TRUE(filesIn(dir).empty()) << "left files in " << dir;
  std::filesystem::remove_all(dir);
}

TEST(CliInterrupt, SigtermStopsTheSimulationWritesNothingAndExits143) {
  const std::string dir = tempPath("terminated");
  const InterruptedRun run = interruptSimulate(dir, SIGTERM);
  expectCleanInterrupt(run, 143, "SIGTERM");
  EXPECT_TRUE(filesIn(dir).empty()) << "left files in " << dir;
  std::filesystem::remove_all(dir);
}

TEST(CliInterrupt, AnInterruptedRunLeavesAnEarlierRunsResultsAsTheyWere) {
  // The directory holds the complete pair of an earlier run; the interrupted one neither
  // replaces nor removes them, and adds nothing.
  const std::string dir = tempPath("earlier_results");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/trajectory.csv") << "earlier trajectory\n";
  std::ofstream(dir + "/summary.json") << "{\"earlier\": true}\n";
  const InterruptedRun run = interruptSimulate(dir, SIGINT);
  expectCleanInterrupt(run, 130, "SIGINT");
  std::vector<std::string> files = filesIn(dir);
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"summary.json", "trajectory.csv"}));
  EXPECT_EQ(readText(dir + "/summary.json"), "{\"earlier\": true}\n");
  EXPECT_EQ(readText(dir + "/trajectory.csv"), "earlier trajectory\n");
  std::filesystem::remove_all(dir);
}

TEST(CliInterrupt, SigintStopsAParetoFrontAndWritesNoPartialFront) {
  // Both scenarios' fronts take several seconds; the first is interrupted a second in.
  const std::string dir = tempPath("interrupted_front");
  const InterruptedRun run =
      interruptCommand({"pareto", referencePowertrain(), "--points", "20", "--no-plots", "--out", dir}, SIGINT);
  ASSERT_NE(run.raw_status, -1) << "the interrupted front did not stop within 60 s";
  ASSERT_TRUE(WIFEXITED(run.raw_status)) << run.err;
  EXPECT_EQ(WEXITSTATUS(run.raw_status), 130) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find("interrupted by SIGINT during the front of 1-2; 0 of 2 fronts written"), std::string::npos) << run.err;
  for (const std::string& name : filesIn(dir)) {
    EXPECT_EQ(name.find(".partial"), std::string::npos) << name;
    EXPECT_FALSE(std::filesystem::exists(dir + "/" + name + "/summary.json")) << name << " looks complete";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atshift
