// Bad numbers on the command line: NaN, infinities, overflowing, negative, zero and absurd
// values of every numeric option of every command exit 2 with one line on stderr that names
// the option and shows the value, print nothing, and (simulate) write nothing. CLI11 parses
// numbers with strtold, which accepts "nan", "inf" and turns "1e999" into inf: the commands
// range-check every value themselves (apps/commands.hpp, checkOption).
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;

const std::string kNineRatios = "3.8667,2.6667,2.4297,1.6757,1.3086,1.1398,1,0.793,0.5469";

struct BadOption {
  std::string option;               ///< as it must appear in the message
  std::vector<std::string> values;  ///< each is invalid for this option
};

/// Runs `base` + "OPTION=VALUE" for every bad value; checks the one-line message names the option
/// and shows what was given (for the non-finite ones, which CLI11 lets through as numbers).
void expectEveryValueRejected(const std::vector<std::string>& base, const BadOption& bad,
                              const std::string& out_dir = "") {
  for (const std::string& value : bad.values) {
    std::vector<std::string> args = base;
    args.push_back(bad.option + "=" + value);
    const CliRun run = runCli(args);
    SCOPED_TRACE(run.command);
    expectInvalidInput(run);
    EXPECT_NE(run.err.find(bad.option), std::string::npos) << "the message names the option: " << run.err;
    if (value == "nan" || value == "NaN") {
      EXPECT_NE(run.err.find("got nan"), std::string::npos) << run.err;
    } else if (value == "inf" || value == "1e999") {
      EXPECT_NE(run.err.find("got inf"), std::string::npos) << run.err;
    } else if (value == "-inf") {
      EXPECT_NE(run.err.find("got -inf"), std::string::npos) << run.err;
    }
    if (!out_dir.empty()) {
      EXPECT_FALSE(std::filesystem::exists(out_dir)) << "a rejected run created " << out_dir;
    }
  }
}

const std::vector<std::string> kNonFinite = {"nan", "NaN", "inf", "-inf", "1e999"};

std::vector<std::string> with(std::vector<std::string> values, const std::vector<std::string>& more) {
  values.insert(values.end(), more.begin(), more.end());
  return values;
}

TEST(CliBadNumbers, FitRingRadius) {
  expectEveryValueRejected({"fit", referenceGearbox(), "--ratios", kNineRatios},
                           {"--ring-radius", with(kNonFinite, {"0", "-0.1", "1e30", "10.5"})});
}

TEST(CliBadNumbers, FitRatios) {
  // One bad entry among nine; the message names the gear and shows the value.
  for (const std::string& bad : with(kNonFinite, {"0", "1e30", "-1e30", "1000.5"})) {
    const CliRun run = runCli({"fit", referenceGearbox(), "--ratios=" + bad + ",2.6667,2.4297,1.6757,1.3086,1.1398,1,0.793,0.5469"});
    SCOPED_TRACE(run.command);
    expectInvalidInput(run);
    EXPECT_NE(run.err.find("--ratios"), std::string::npos) << run.err;
    EXPECT_NE(run.err.find("ratio of gear 1"), std::string::npos) << run.err;
  }
}

TEST(CliBadNumbers, OperatingPointSpeedAndGrade) {
  const std::vector<std::string> base = {"operating-point", referencePowertrain(), "--gear", "1"};
  expectEveryValueRejected(with(base, {"--grade", "0"}), {"--speed-kmh", with(kNonFinite, {"0", "-6", "1e30", "500.1"})});
  expectEveryValueRejected(with(base, {"--speed-kmh", "6"}), {"--grade", with(kNonFinite, {"1e30", "-1e30", "40.5", "-41"})});
  expectEveryValueRejected(with(base, {"--speed-kmh", "6"}), {"--pedal", with(kNonFinite, {"-1", "-0.1", "1.01", "1e30"})});
}

// One test per simulate option, so that ctest runs them in parallel (each value is a process).
class CliBadSimulateOption : public ::testing::TestWithParam<BadOption> {};

TEST_P(CliBadSimulateOption, EveryBadValueExitsTwoAndWritesNothing) {
  const std::string dir = tempPath("bad_numbers_sim");
  std::vector<std::string> base = {"simulate", referencePowertrain(), "--shift", "1-2", "--out", dir};
  if (GetParam().option != "--speed-kmh") base = with(base, {"--speed-kmh", "6"});
  expectEveryValueRejected(base, GetParam(), dir);
}

INSTANTIATE_TEST_SUITE_P(
    Simulate, CliBadSimulateOption,
    ::testing::Values(BadOption{"--speed-kmh", with(kNonFinite, {"0", "-6", "1e30"})},
                      BadOption{"--grade", with(kNonFinite, {"1e30", "-1e30", "40.5"})},
                      BadOption{"--step", with(kNonFinite, {"0", "-1e-4", "1e-9", "0.02", "1e30"})},
                      BadOption{"--duration", with(kNonFinite, {"0", "-1", "600.5", "1e30"})},
                      BadOption{"--release-at", with(kNonFinite, {"-0.1", "1e30"})},
                      BadOption{"--release-time", with(kNonFinite, {"0", "-0.01", "1e30"})},
                      BadOption{"--ramp", with(kNonFinite, {"0", "-0.05", "1e30"})},
                      BadOption{"--oncoming-torque", with(kNonFinite, {"-1", "1e30"})}),
    [](const ::testing::TestParamInfo<BadOption>& info) {
      std::string name;
      for (char c : info.param.option) if (std::isalnum(static_cast<unsigned char>(c))) name += c;
      return name;
    });

TEST(CliBadNumbers, SimulateControlsFileValues) {
  // --controls: every value finite, fuel in [0, fuel_max = 300 mg], torques within capacity.
  const std::string dir = tempPath("bad_controls_sim");
  for (const char* row : {"0.1,nan,0,0", "0.1,-5,0,0", "0.1,301,0,0", "0.1,40,0,8001", "0.1,40,-1e30,0"}) {
    const std::string csv = tempPath("controls.csv");
    std::ofstream(csv) << "t,u_f,B5,K3\n0,40,0,0\n" << row << "\n";
    const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--controls", csv,
                               "--duration", "0.1", "--out", dir});
    SCOPED_TRACE(row);
    expectInvalidInput(run);
    EXPECT_EQ(run.err.rfind(csv + ":3: ", 0), 0u) << "names the file and the line: " << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir));
    std::remove(csv.c_str());
  }
}

TEST(CliBadNumbers, SimulateRejectsMoreStepsThanItCanKeep) {
  // 600 s at the default 1e-4 s step would be 6e6 recorded samples (about 3 GB).
  const std::string dir = tempPath("too_many_steps");
  const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "600",
                             "--out", dir});
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("steps, expected at most 2e+06"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CliBadNumbers, NegativeValuesAsSeparateWordsAreValuesToo) {
  // "--grade -200": CLI11 takes a negative number after an option as its value.
  const CliRun run = runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "6", "--grade", "-200"});
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("--grade"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("got -200"), std::string::npos) << run.err;
}

TEST(CliBadNumbers, GoodValuesAtTheEndsOfTheRangesAreAccepted) {
  EXPECT_EQ(runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "6", "--grade", "0"}).status, 0);
  EXPECT_EQ(runCli({"fit", referenceGearbox(), "--ratios", kNineRatios, "--ring-radius", "10"}).status, 0);
  const std::string dir = tempPath("edge_values");
  const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "0.05",
                             "--step", "0.01", "--release-at", "0", "--oncoming-torque", "0", "--out", dir});
  EXPECT_EQ(run.status, 0) << run.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atshift
