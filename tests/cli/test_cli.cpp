// The command-line program as a user meets it: the built `atshift` binary is run through the
// shell with stdout captured through a pipe, stderr redirected to a file of its own and the
// exit status checked (0 success, 2 invalid input with exactly one line on stderr).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "support/cli_runner.hpp"

namespace atshift {
namespace {

namespace fs = std::filesystem;
using namespace atshift::testing;

const std::string kReferenceName = "Nine-speed heavy-duty AT (Nezhadali and Eriksson 2015)";

std::string referenceGearbox() { return std::string(ATSHIFT_GEARBOX_DIR) + "/nezhadali2015-9speed.yaml"; }


void expectSuccess(const CliRun& run) {
  SCOPED_TRACE(run.command);
  EXPECT_EQ(run.status, 0) << "stderr: " << run.err;
  EXPECT_EQ(run.err, "");
  EXPECT_FALSE(run.out.empty());
}

std::string fourDecimals(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.4f", value);
  return text;
}

std::string fullPrecision(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// The reference gear ratios, as `ratios --json` reports them, joined with commas.
std::string referenceRatiosArgument() {
  const CliRun run = runCli({"ratios", "--json", referenceGearbox()});
  EXPECT_EQ(run.status, 0) << run.err;
  const YAML::Node json = YAML::Load(run.out);
  std::string joined;
  for (const YAML::Node& gear : json["gears"])
    joined += (joined.empty() ? "" : ",") + fullPrecision(gear["ratio"].as<double>());
  return joined;
}

// --- ratios -------------------------------------------------------------------------------

TEST(CliRatios, TablePrintsEveryGearWithFourDecimalRatios) {
  const CliRun run = runCli({"ratios", referenceGearbox()});
  expectSuccess(run);
  const Gearbox gearbox = loadGearbox(referenceGearbox());
  const std::vector<std::string> lines = splitLines(run.out);
  ASSERT_GE(lines.size(), 2u + gearbox.gears.size()) << run.out;
  EXPECT_EQ(lines[0], kReferenceName);
  // Exactly four decimals, -?[0-9]+\.[0-9]{4}, checked by hand: std::regex draws a false
  // -Wmaybe-uninitialized from GCC 12's libstdc++ in the sanitizer build.
  const auto hasFourDecimals = [](const std::string& text) {
    const std::size_t start = !text.empty() && text[0] == '-' ? 1 : 0, dot = text.find('.');
    if (dot == std::string::npos || dot == start || text.size() != dot + 5) return false;
    for (std::size_t i = start; i < text.size(); ++i)
      if (i != dot && !std::isdigit(static_cast<unsigned char>(text[i]))) return false;
    return true;
  };
  for (const Gear& gear : gearbox.gears) {
    SCOPED_TRACE("gear " + gear.name);
    // The row whose first word is the gear name, then its engaged elements, then the ratio.
    const auto row = std::find_if(lines.begin() + 1, lines.end(), [&](const std::string& line) {
      const std::vector<std::string> w = words(line);
      return !w.empty() && w[0] == gear.name;
    });
    ASSERT_NE(row, lines.end()) << run.out;
    const std::vector<std::string> w = words(*row);
    ASSERT_GT(w.size(), gear.engaged.size() + 1);
    for (std::size_t l = 0; l < gear.engaged.size(); ++l) EXPECT_EQ(w[1 + l], gearbox.elements[gear.engaged[l]].name);
    const std::string ratio = w[1 + gear.engaged.size()];
    EXPECT_TRUE(hasFourDecimals(ratio)) << ratio;
    EXPECT_EQ(ratio, fourDecimals(gearKinematics(gearbox, gear.engaged).ratio));
  }
  // Gear 1 of the reference is 58/15 = 3.8667.
  const std::vector<std::string> first = words(*std::find_if(lines.begin() + 1, lines.end(), [](const std::string& l) {
    return l.rfind("1 ", 0) == 0;
  }));
  ASSERT_GE(first.size(), 5u);
  EXPECT_EQ(first[4], "3.8667");
}

TEST(CliRatios, JsonHasTheDocumentedShapeAndFullPrecision) {
  const CliRun run = runCli({"ratios", "--json", referenceGearbox()});
  expectSuccess(run);
  // Strict enough for a JSON document: one object, nothing after it.
  const std::size_t first = run.out.find_first_not_of(" \t\r\n");
  const std::size_t last = run.out.find_last_not_of(" \t\r\n");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(run.out[first], '{');
  EXPECT_EQ(run.out[last], '}');
  YAML::Node json;
  ASSERT_NO_THROW(json = YAML::Load(run.out)) << run.out;
  ASSERT_TRUE(json.IsMap());
  ASSERT_TRUE(json["gearbox"].IsScalar());
  EXPECT_EQ(json["gearbox"].as<std::string>(), kReferenceName);
  const YAML::Node gears = json["gears"];
  ASSERT_TRUE(gears.IsSequence());
  ASSERT_EQ(gears.size(), 9u);
  const Gearbox gearbox = loadGearbox(referenceGearbox());
  double previous = 1e300;
  for (std::size_t g = 0; g < gears.size(); ++g) {
    SCOPED_TRACE("gear index " + std::to_string(g));
    const YAML::Node gear = gears[g];
    ASSERT_TRUE(gear.IsMap());
    ASSERT_TRUE(gear["name"].IsScalar());
    EXPECT_EQ(gear["name"].as<std::string>(), std::to_string(g + 1));
    ASSERT_TRUE(gear["engaged"].IsSequence());
    ASSERT_EQ(gear["engaged"].size(), gearbox.gears[g].engaged.size());
    for (std::size_t l = 0; l < gear["engaged"].size(); ++l)
      EXPECT_EQ(gear["engaged"][l].as<std::string>(), gearbox.elements[gearbox.gears[g].engaged[l]].name);
    ASSERT_TRUE(gear["ratio"].IsScalar());
    const double ratio = gear["ratio"].as<double>();
    EXPECT_NEAR(ratio, gearKinematics(gearbox, gearbox.gears[g].engaged).ratio, 1e-12);
    EXPECT_GT(ratio, 0.0);
    EXPECT_LT(ratio, previous) << "forward gears in file order have decreasing ratios";
    previous = ratio;
  }
  EXPECT_EQ(gears[0]["name"].as<std::string>(), "1");
  ASSERT_EQ(gears[0]["engaged"].size(), 3u);
  EXPECT_EQ(gears[0]["engaged"][0].as<std::string>(), "K1");
  EXPECT_EQ(gears[0]["engaged"][1].as<std::string>(), "B4");
  EXPECT_EQ(gears[0]["engaged"][2].as<std::string>(), "B5");
  EXPECT_NEAR(gears[0]["ratio"].as<double>(), 58.0 / 15.0, 1e-12);
  EXPECT_NEAR(gears[6]["ratio"].as<double>(), 1.0, 1e-12) << "gear 7 is direct drive";
}

// --- check --------------------------------------------------------------------------------

TEST(CliCheck, ReferenceListsEveryOrderedPairOfGearsAsADirectShift) {
  const CliRun run = runCli({"check", referenceGearbox()});
  expectSuccess(run);
  EXPECT_NE(run.out.find("valid gearbox"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("72 direct shifts"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("every ordered pair of forward gears is a direct shift"), std::string::npos) << run.out;
  // The elements of three shifts, from the gear table of the file by hand (gear 2 = K1 K3 B4,
  // 3 = K1 B3 B5, 5 = K1 K3 B1, 6 = K1 K3 B2, 9 = K2 K3 B2).
  EXPECT_NE(run.out.find("2-3     up        K3 B4 -> B3 B5, held K1, d = 3"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("6-3     skip down K3 B2 -> B3 B5, held K1, d = 3"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("9-5     skip down K2 B2 -> K1 B1, held K3, d = 3"), std::string::npos) << run.out;
  // Lines "  FROM-TO KIND OFF... -> ON..., held ..., d = D": every ordered pair once, and the
  // kinds by the ratios' order (the file lists its gears from the lowest gear up).
  std::set<std::string> pairs;
  std::map<std::string, int> kinds;
  for (const std::string& line : splitLines(run.out)) {
    std::istringstream in(line);
    std::string head, first, second;
    in >> head >> first >> second;
    const std::size_t dash = head.find('-');
    if (dash == std::string::npos || line.find(" -> ") == std::string::npos || line.find(", held ") == std::string::npos)
      continue;
    const int from = std::stoi(head.substr(0, dash)), to = std::stoi(head.substr(dash + 1));
    const std::string kind = first == "skip" ? first + " " + second : first;
    const bool adjacent = std::abs(from - to) == 1;
    EXPECT_EQ(kind, std::string(adjacent ? "" : "skip ") + (to > from ? "up" : "down")) << line;
    pairs.insert(head);
    ++kinds[kind];
  }
  EXPECT_EQ(pairs.size(), 72u) << run.out;
  EXPECT_EQ(kinds["up"], 8);
  EXPECT_EQ(kinds["down"], 8);
  EXPECT_EQ(kinds["skip up"], 28);
  EXPECT_EQ(kinds["skip down"], 28);
}

TEST(CliCheck, EveryGearboxInGearboxesChecksAndHasRatios) {
  int gearboxes = 0;
  for (const auto& entry : fs::directory_iterator(ATSHIFT_GEARBOX_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    if (readText(entry.path().string()).find("format: atshift-gearbox/1") == std::string::npos) continue;
    ++gearboxes;
    expectSuccess(runCli({"check", entry.path().string()}));
    expectSuccess(runCli({"ratios", entry.path().string()}));
    expectSuccess(runCli({"ratios", "--json", entry.path().string()}));
  }
  EXPECT_GE(gearboxes, 3);
}

// --- invalid input: every malformed gearbox -----------------------------------------------

std::vector<std::string> malformedFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(std::string(ATSHIFT_TEST_DATA_DIR) + "/malformed"))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

class CliMalformed : public ::testing::TestWithParam<std::string> {};

TEST_P(CliMalformed, RatiosAndCheckExitTwoWithOneLineOnStderr) {
  const std::string& file = GetParam();
  for (const std::vector<std::string>& args : {std::vector<std::string>{"ratios", file},
                                               std::vector<std::string>{"ratios", "--json", file},
                                               std::vector<std::string>{"check", file}}) {
    const CliRun run = runCli(args);
    expectInvalidInput(run);
    EXPECT_EQ(run.err.rfind(file + ":", 0), 0u) << "the message starts with the file: " << run.err;
  }
}

std::string stem(const ::testing::TestParamInfo<std::string>& info) {
  std::string name = fs::path(info.param).stem().string();
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllMalformed, CliMalformed, ::testing::ValuesIn(malformedFiles()), stem);

TEST(CliMalformedFiles, ThereAreAtLeastTwenty) { EXPECT_GE(malformedFiles().size(), 20u); }

// --- invalid input: bad command lines -----------------------------------------------------

TEST(CliOptions, BadCommandLinesExitTwoWithOneLineOnStderr) {
  const std::string ref = referenceGearbox();
  const std::string nine = "3.8667,2.6667,2.4297,1.6757,1.3086,1.1398,1.0,0.7930,0.5469";
  const std::vector<std::vector<std::string>> cases = {
      {},                                            // no subcommand
      {"frobnicate", ref},                           // unknown subcommand
      {"ratios", "--frobnicate", ref},               // unknown option
      {"check", "--json", ref},                      // option of another subcommand
      {"ratios"},                                    // missing gearbox argument
      {"ratios", ref, "extra"},                      // one argument too many
      {"ratios", "/nonexistent/dir/gearbox.yaml"},   // missing file
      {"check", "/nonexistent/dir/gearbox.yaml"},    // missing file
      {"fit", ref},                                  // fit without --ratios
      {"fit", ref, "--ratios", "3.8667,2.6667"},     // too few ratios
      {"fit", ref, "--ratios", nine + ",0.4"},       // too many ratios
      {"fit", ref, "--ratios", "3.8667,abc,2.4297,1.6757,1.3086,1.1398,1.0,0.7930,0.5469"},  // non-numeric
      {"fit", ref, "--ratios", "0,2.6667,2.4297,1.6757,1.3086,1.1398,1.0,0.7930,0.5469"},    // zero ratio
      {"fit", ref, "--ratios", nine, "--ring-radius", "-1"},                                  // bad radius
      {"fit", "/nonexistent/dir/gearbox.yaml", "--ratios", nine},                             // missing file
  };
  for (const std::vector<std::string>& args : cases) expectInvalidInput(runCli(args));
}

TEST(CliOptions, ShiftEndSettleGradeAndIpoptOptionsAreValidatedByName) {
  const std::string pt = testing::referencePowertrain();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"optimize", pt, "--shift", "1-2", "--speed-kmh", "6", "--end", "sideways", "--out", "/tmp/x"}, "--end"},
      {{"optimize", pt, "--shift", "1-2", "--speed-kmh", "6", "--end", "sync", "--settle", "-1", "--out", "/tmp/x"}, "--settle"},
      {{"pareto", pt, "--shift", "1-2", "--speed-kmh", "6", "--ipopt-options", "/nonexistent/ipopt.opt", "--out", "/tmp/x"},
       "--ipopt-options"},
      // The grade is checked as an option, not blamed on the powertrain file.
      {{"optimize", pt, "--shift", "1-2", "--speed-kmh", "6", "--grade", "45", "--out", "/tmp/x"}, "--grade"},
      {{"pareto", pt, "--grade", "-40.5", "--out", "/tmp/x"}, "--grade"},
  };
  for (const auto& [args, option] : cases) {
    const CliRun run = runCli(args);
    expectInvalidInput(run);
    EXPECT_NE(run.err.find(option), std::string::npos) << run.err;
  }
}

TEST(CliOptions, WrongRatioCountNamesTheExpectedCount) {
  const CliRun run = runCli({"fit", referenceGearbox(), "--ratios", "3.8667,2.6667"});
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("--ratios"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("expected 9 ratios"), std::string::npos) << run.err;
}

// --- fit ----------------------------------------------------------------------------------

TEST(CliFit, RecoversTheReferenceAlphasFromTheReferenceRatios) {
  const CliRun run = runCli({"fit", referenceGearbox(), "--ratios", referenceRatiosArgument(), "--json"});
  expectSuccess(run);
  YAML::Node json;
  ASSERT_NO_THROW(json = YAML::Load(run.out)) << run.out;
  ASSERT_TRUE(json.IsMap()) << run.out;
  EXPECT_EQ(json["gearbox"].as<std::string>(), kReferenceName);
  EXPECT_TRUE(json["converged"].as<bool>());
  EXPECT_LT(json["rms_relative_residual"].as<double>(), 1e-10);
  const YAML::Node alpha = json["alpha"];
  ASSERT_TRUE(alpha.IsMap());
  ASSERT_EQ(alpha.size(), 5u);
  const char* sets[5] = {"P1", "P2", "P3", "P4", "P5"};
  const double expected[5] = {0.45, 0.5, 0.55, 0.6, 0.45};
  for (int j = 0; j < 5; ++j) {
    ASSERT_TRUE(alpha[sets[j]]) << sets[j];
    EXPECT_NEAR(alpha[sets[j]].as<double>(), expected[j], 1e-8) << sets[j];
  }
  ASSERT_TRUE(json["gears"].IsSequence());
  EXPECT_EQ(json["gears"].size(), 9u);
}

TEST(CliFit, OutWritesALoadableGearboxWithTheFittedRatios) {
  const std::string out = tempPath("fitted.yaml");
  const CliRun run = runCli({"fit", referenceGearbox(), "--ratios", referenceRatiosArgument(), "--out", out});
  expectSuccess(run);
  EXPECT_NE(run.out.find("wrote " + out), std::string::npos) << run.out;
  ASSERT_TRUE(fs::exists(out));
  Gearbox fitted;
  ASSERT_NO_THROW(fitted = loadGearbox(out)) << readText(out);
  const Gearbox reference = loadGearbox(referenceGearbox());
  ASSERT_EQ(fitted.numGears(), reference.numGears());
  for (int j = 0; j < reference.numGearsets(); ++j)
    EXPECT_NEAR(fitted.gearsets[j].alpha(), reference.gearsets[j].alpha(), 1e-8) << reference.gearsets[j].name;
  for (int g = 0; g < reference.numGears(); ++g)
    EXPECT_NEAR(gearKinematics(fitted, fitted.gears[g].engaged).ratio,
                gearKinematics(reference, reference.gears[g].engaged).ratio, 1e-8)
        << "gear " << reference.gears[g].name;
  // The written file is a gearbox the CLI itself accepts.
  expectSuccess(runCli({"check", out}));
  std::remove(out.c_str());
}

TEST(CliFit, OutForAGearboxGivenByTeethIsLoadable) {
  const std::string source = std::string(ATSHIFT_GEARBOX_DIR) + "/zf-8hp70.yaml";
  if (!fs::exists(source)) GTEST_SKIP() << "no " << source;
  const CliRun ratios = runCli({"ratios", "--json", source});
  ASSERT_EQ(ratios.status, 0) << ratios.err;
  std::string joined;
  for (const YAML::Node& gear : YAML::Load(ratios.out)["gears"])
    joined += (joined.empty() ? "" : ",") + fullPrecision(gear["ratio"].as<double>());
  const std::string out = tempPath("fitted-8hp.yaml");
  const CliRun run = runCli({"fit", source, "--ratios", joined, "--ring-radius", "0.12", "--out", out, "--json"});
  expectSuccess(run);
  Gearbox fitted;
  ASSERT_NO_THROW(fitted = loadGearbox(out)) << readText(out);
  const Gearbox original = loadGearbox(source);
  for (int g = 0; g < original.numGears(); ++g)
    EXPECT_NEAR(gearKinematics(fitted, fitted.gears[g].engaged).ratio,
                gearKinematics(original, original.gears[g].engaged).ratio, 1e-8)
        << "gear " << original.gears[g].name;
  std::remove(out.c_str());
}

TEST(CliFit, FailedFitWritesNoFile) {
  const std::string out = tempPath("never-written.yaml");
  const CliRun run = runCli({"fit", referenceGearbox(), "--ratios", "3.8667,2.6667", "--out", out});
  expectInvalidInput(run);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace atshift
