// `atshift operating-point` and `atshift simulate` as a user meets them.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;

TEST(CliOperatingPoint, JsonHasTheDocumentedKeys) {
  const CliRun run = runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "6", "--json"});
  ASSERT_EQ(run.status, 0) << run.err;
  const YAML::Node json = YAML::Load(run.out);
  for (const char* key : {"engine_rpm", "turbine_rpm", "fuel_mg", "phi", "states", "reaction_torques"})
    EXPECT_TRUE(json[key].IsDefined()) << key;
  EXPECT_NEAR(json["engine_rpm"].as<double>(), 1505.0, 15.0);
  EXPECT_NEAR(json["fuel_mg"].as<double>(), 39.6, 0.4);
  EXPECT_EQ(json["reaction_torques"].size(), 3u);
}

TEST(CliOperatingPoint, APedalGivesTheAcceleratingPoint) {
  const CliRun road = runCli({"operating-point", referencePowertrain(), "--gear", "2", "--speed-kmh", "10", "--json"});
  const CliRun full = runCli({"operating-point", referencePowertrain(), "--gear", "2", "--speed-kmh", "10", "--pedal", "1", "--json"});
  const CliRun coast = runCli({"operating-point", referencePowertrain(), "--gear", "2", "--speed-kmh", "10", "--pedal", "0", "--json"});
  ASSERT_EQ(road.status, 0) << road.err;
  ASSERT_EQ(full.status, 0) << full.err;
  ASSERT_EQ(coast.status, 0) << coast.err;
  EXPECT_FALSE(YAML::Load(road.out)["acceleration_m_s2"].IsDefined());  // the steady point, as before
  const YAML::Node f = YAML::Load(full.out), c = YAML::Load(coast.out);
  EXPECT_GT(f["acceleration_m_s2"].as<double>(), 0.0);
  EXPECT_TRUE(f["full_load"].as<bool>());
  EXPECT_LT(c["acceleration_m_s2"].as<double>(), 0.0);
  EXPECT_EQ(c["fuel_mg"].as<double>(), 0.0);
  EXPECT_GT(c["phi"].as<double>(), 1.0);  // coasting: the wheels drive the engine through the converter
}

TEST(CliOperatingPoint, ImpossiblePointsAndBadOptionsExitTwo) {
  expectInvalidInput(runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "60"}));
  expectInvalidInput(runCli({"operating-point", referencePowertrain(), "--gear", "12", "--speed-kmh", "6"}));
  expectInvalidInput(runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "fast"}));
  expectInvalidInput(runCli({"operating-point", referencePowertrain(), "--gear", "1", "--speed-kmh", "-4"}));
  expectInvalidInput(runCli({"operating-point", referenceGearbox(), "--gear", "1", "--speed-kmh", "6"}));
}

TEST(CliSimulate, WritesTrajectoryAndSummaryOfASynchronisedShift) {
  const std::string dir = tempPath("sim12");
  const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--fuel", "cut",
                             "--duration", "0.5", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_TRUE(summary["synchronised"].as<bool>());
  EXPECT_EQ(summary["final_phase"].as<std::string>(), "gear 2");
  EXPECT_LT(summary["energy_J"]["balance_residual_relative"].as<double>(), 1e-6);
  const std::vector<std::string> lines = splitLines(readText(dir + "/trajectory.csv"));
  ASSERT_GT(lines.size(), 1000u);
  EXPECT_EQ(lines[0].rfind("t,phase,w_e,w_turbine", 0), 0u);
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << "left a temporary file";
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, BadShiftsAndOptionsExitTwoAndWriteNothing) {
  const std::string dir = tempPath("sim_bad");
  for (const std::vector<std::string>& extra : std::vector<std::vector<std::string>>{
           {"--shift", "1-R"}, {"--shift", "3-3"}, {"--shift", "12"}, {"--shift", "9-10"}, {"--shift", "1-2", "--fuel", "maybe"},
           {"--shift", "1-2", "--ramp", "-1"}, {"--shift", "1-2", "--oncoming-torque", "1e9"},
           {"--shift", "1-2", "--integrator", "euler"}, {"--shift", "1-2", "--step", "0"},
           {"--shift", "1-2", "--friction", "karnopp"}}) {
    std::vector<std::string> args{"simulate", referencePowertrain(), "--speed-kmh", "6", "--out", dir};
    args.insert(args.end(), extra.begin(), extra.end());
    expectInvalidInput(runCli(args));
    EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  }
}

TEST(CliSimulate, FrictionLawsAndTheirSummaryKeys) {
  // The built-in 1→2 profile: under the default Coulomb law B5 holds, breaks away and
  // dissipates, and K3 sticks; as prescribed torques B5 motors (-2.19 J, the old behaviour).
  const std::string dir = tempPath("sim_friction");
  std::vector<std::string> args{"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "0.1",
                                "--out", dir};
  const CliRun coulomb = runCli(args);
  ASSERT_EQ(coulomb.status, 0) << coulomb.err;
  EXPECT_NE(coulomb.out.find("2 stick-slip events"), std::string::npos) << coulomb.out;
  EXPECT_EQ(coulomb.out.find("motors"), std::string::npos) << coulomb.out;
  YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["friction"].as<std::string>(), "coulomb");
  ASSERT_EQ(summary["events"].size(), 2u);
  EXPECT_EQ(summary["events"][0]["element"].as<std::string>(), "B5");
  EXPECT_EQ(summary["events"][0]["kind"].as<std::string>(), "breakaway");
  EXPECT_EQ(summary["events"][1]["element"].as<std::string>(), "K3");
  EXPECT_EQ(summary["events"][1]["kind"].as<std::string>(), "stick");
  EXPECT_EQ(summary["events"][1]["t"].as<double>(), summary["sync_time"]["K3"].as<double>());
  for (const char* key : {"holding_torque", "capacity"}) EXPECT_TRUE(summary["events"][0][key].IsDefined()) << key;
  EXPECT_GT(summary["energy_dissipated_J"]["B5"].as<double>(), 0.0);
  EXPECT_EQ(summary["negative_dissipation_J"]["B5"].as<double>(), 0.0);
  EXPECT_EQ(summary["negative_dissipation_J"]["K3"].as<double>(), 0.0);
  EXPECT_EQ(summary["phases"][0]["label"].as<std::string>(), "gear 1");
  EXPECT_EQ(summary["phases"][0]["slipping"][0].as<std::string>(), "K3");
  EXPECT_FALSE(summary["locked_reaction"]["K1"]["exceeds_capacity"].as<bool>());
  EXPECT_EQ(summary["locked_reaction"]["K1"]["capacity"].as<double>(), 8000.0);
  EXPECT_EQ(summary["capacity_exceeded"].size(), 0u);
  EXPECT_LT(summary["energy_J"]["balance_residual_relative"].as<double>(), 1e-9);

  args.insert(args.end(), {"--friction", "prescribed"});
  const CliRun prescribed = runCli(args);
  ASSERT_EQ(prescribed.status, 0) << prescribed.err;
  EXPECT_NE(prescribed.out.find("B5 motors (negative dissipation -2.19 J)"), std::string::npos) << prescribed.out;
  summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["friction"].as<std::string>(), "prescribed");
  EXPECT_NEAR(summary["energy_dissipated_J"]["B5"].as<double>(), -2.19, 0.005);
  EXPECT_NEAR(summary["negative_dissipation_J"]["B5"].as<double>(), -2.19, 0.005);
  ASSERT_EQ(summary["events"].size(), 1u);
  EXPECT_EQ(summary["events"][0]["kind"].as<std::string>(), "stick");
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, ADownshiftFromAPedalFlaresAndTheSummarySaysSo) {
  // 2→1 at 6 km/h from the quasi-steady point of pedal 1 (full load): the built-in downshift
  // profile flares the engine and B5 engages at its sync. 0.3 s: in gear 1 at full load the
  // engine reaches its speed limit at about 0.4 s.
  const std::string dir = tempPath("sim21_pedal");
  const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "2-1", "--speed-kmh", "6", "--pedal", "1",
                             "--duration", "0.3", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["profile"].as<std::string>(), "downshift-flare");
  EXPECT_EQ(summary["pedal"].as<double>(), 1.0);
  EXPECT_TRUE(summary["synchronised"].as<bool>());
  EXPECT_EQ(summary["final_phase"].as<std::string>(), "gear 1");
  EXPECT_TRUE(summary["sync_time"]["B5"].IsScalar());
  EXPECT_EQ(summary["negative_dissipation_J"]["B5"].as<double>(), 0.0);
  EXPECT_LT(summary["energy_J"]["balance_residual_relative"].as<double>(), 1e-9);
  // The run starts at the quasi-steady point: the fuel column holds its capped fuel (below
  // fuel_max = 300 mg), not the steady 48.5 mg.
  const std::vector<std::string> lines = splitLines(readText(dir + "/trajectory.csv"));
  ASSERT_GT(lines.size(), 2u);
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out(1);
    for (char ch : line) {
      if (ch == ',') out.emplace_back();
      else out.back().push_back(ch);
    }
    return out;
  };
  const std::vector<std::string> header = cells(lines[0]);
  const std::size_t u_f = static_cast<std::size_t>(std::find(header.begin(), header.end(), "u_f") - header.begin());
  ASSERT_LT(u_f, header.size());
  const double fuel = std::stod(cells(lines[1])[u_f]);
  EXPECT_GT(fuel, 250.0);
  EXPECT_LT(fuel, 300.0);
  EXPECT_EQ(std::stod(cells(lines.back())[u_f]), fuel);  // held

  // The same shift power-off (fuel cut) and an upshift: their profiles, and no pedal.
  const CliRun cut = runCli({"simulate", referencePowertrain(), "--shift", "2-1", "--speed-kmh", "6", "--fuel", "cut",
                             "--duration", "0.3", "--out", dir});
  ASSERT_EQ(cut.status, 0) << cut.err;
  summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["profile"].as<std::string>(), "downshift-pull-up");
  EXPECT_TRUE(summary["pedal"].IsNull());
  EXPECT_TRUE(summary["synchronised"].as<bool>());
  const CliRun up = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "0.1",
                            "--out", dir});
  ASSERT_EQ(up.status, 0) << up.err;
  summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["profile"].as<std::string>(), "upshift");
  EXPECT_TRUE(summary["pedal"].IsNull());
  std::filesystem::remove_all(dir);
}

TEST(CliSimulate, APedalOutsideZeroToOneExitsTwoNamingIt) {
  const std::string dir = tempPath("sim_bad_pedal");
  for (const char* pedal : {"1.5", "-0.1", "nan"}) {
    SCOPED_TRACE(pedal);
    const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "2-1", "--speed-kmh", "6", "--pedal", pedal,
                               "--out", dir});
    expectInvalidInput(run);
    EXPECT_NE(run.err.find("--pedal"), std::string::npos) << run.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  }
}

TEST(CliSimulate, ABadFrictionLawNamesTheOption) {
  const std::string dir = tempPath("sim_bad_friction");
  const CliRun run = runCli({"simulate", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--friction", "sticky",
                             "--out", dir});
  expectInvalidInput(run);
  EXPECT_NE(run.err.find("--friction: expected coulomb or prescribed, got 'sticky'"), std::string::npos) << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

}  // namespace
}  // namespace atshift

namespace atshift {
namespace {

using namespace atshift::testing;

TEST(CliPowertrainFiles, EveryMalformedPowertrainExitsTwoWithOneLine) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dataPath("malformed_powertrain"))) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const std::string path = entry.path().string();
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"operating-point", path, "--gear", "1", "--speed-kmh", "6"},
             {"simulate", path, "--shift", "1-2", "--speed-kmh", "6", "--out", tempPath("never")}}) {
      const CliRun run = runCli(args);
      expectInvalidInput(run);
      // The message names a file (the powertrain, or the gearbox it names).
      EXPECT_NE(run.err.find(".yaml"), std::string::npos) << run.err;
    }
  }
  EXPECT_GE(files, 10);
}

}  // namespace
}  // namespace atshift

namespace atshift {
namespace {

using namespace atshift::testing;

TEST(CliOptimize, APedalDownshiftSaysItsTypeAndEndsAtAFreeSpeed) {
  const std::string dir = tempPath("opt_kickdown");
  const CliRun run = runCli({"optimize", referencePowertrain(), "--shift", "2-1", "--speed-kmh", "6", "--pedal", "1",
                             "--no-plots", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("2-1 (power-on downshift) at 6 km/h with pedal 1: min-time optimal"), std::string::npos) << run.out;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["type"].as<std::string>(), "power-on downshift");
  EXPECT_FALSE(summary["skip"].as<bool>());
  EXPECT_DOUBLE_EQ(summary["pedal"].as<double>(), 1.0);
  EXPECT_EQ(summary["status"].as<std::string>(), "optimal");
  // Full pedal on the hauler: the end speed is the vehicle's own, not the scenario's.
  const double end = summary["end_speed_kmh"].as<double>();
  EXPECT_GT(std::abs(end - 6.0), 1e-3);
  EXPECT_GT(end, 5.0);
  EXPECT_LT(end, 8.0);
  std::filesystem::remove_all(dir);
}

TEST(CliOptimize, APowerOffUpshiftSaysItsEngineIsFreeAndWhatItsAttemptsCost) {
  // Pedal 0 upshift: the engine ends free and above its coasting speed (engine_end,
  // end_engine_excess_rad_s), no settling time is claimed, and the totals cover every attempt.
  const std::string dir = tempPath("opt_coast_up");
  const CliRun run = runCli({"optimize", referencePowertrain(), "--shift", "1-2", "--speed-kmh", "6", "--pedal", "0",
                             "--no-plots", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("1-2 (power-off upshift) at 6 km/h with pedal 0: min-time optimal"), std::string::npos) << run.out;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["engine_end"].as<std::string>(), "free");
  EXPECT_GT(summary["end_engine_excess_rad_s"].as<double>(), 1.0);
  EXPECT_TRUE(summary["settling_time_s"].IsNull());
  EXPECT_FALSE(summary["in_two_stages"].as<bool>());
  EXPECT_FALSE(summary["settle_duration_s"]) << "one phase";
  EXPECT_FALSE(summary["settle_peak_reaction_torque_Nm"]) << "one phase";
  EXPECT_GE(summary["total_ipopt_iterations"].as<int>(), summary["ipopt_iterations"].as<int>());
  EXPECT_GE(summary["total_solve_wall_time_s"].as<double>(), summary["solve_wall_time_s"].as<double>());
  std::filesystem::remove_all(dir);
}

TEST(CliOptimize, ASkipShiftThatOnePhaseDoesNotSwapIsMadeInStagesAndSaysSoByName) {
  // The hauler's 9-5 at road load (K2 B2 -> K1 B1, held K3): the one-phase form fails from its
  // first two starts, and the shift is made in stages through gear 7 (9-7: B2 for K1, then 7-5:
  // K2 for B1; docs/model.md §17). Its duration is the time to the steady point.
  const std::string dir = tempPath("opt_in_stages");
  const CliRun run = runCli({"optimize", referencePowertrain(), "--shift", "9-5", "--speed-kmh", "15", "--no-plots", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("9-5 (power-on downshift, skip) at 15 km/h: min-time optimal"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("one inertia phase did not swap K2 B2 for K1 B1 at once"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("in stages through gear 7: 9-7 (B2 for K1)"), std::string::npos) << run.out;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["end"].as<std::string>(), "steady");
  EXPECT_FALSE(summary["in_two_stages"].as<bool>());
  ASSERT_TRUE(summary["stages"].IsMap());
  EXPECT_EQ(summary["stages"]["through_gear"].as<std::string>(), "7");
  const double duration = summary["shift_duration_s"].as<double>(), lock = summary["stages"]["switch_time_s"].as<double>();
  EXPECT_DOUBLE_EQ(duration, summary["settling_time_s"].as<double>());
  EXPECT_GT(lock, 0.0);
  EXPECT_LT(lock, duration);
  EXPECT_GT(summary["attempts"].as<int>(), 2);
  // Every element of the whole shift is in the replay's account, none motoring.
  for (const char* element : {"K2", "B2", "K1", "B1"})
    EXPECT_GE(summary["replay"]["negative_dissipation_J"][element].as<double>(), -1e-6) << element;
  std::filesystem::remove_all(dir);
}

TEST(CliOptimize, BadPedalsShiftsAndEndsAreRejectedByName) {
  const std::string pt = referencePowertrain();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"optimize", pt, "--shift", "2-1", "--speed-kmh", "6", "--pedal", "1.5", "--out", "/tmp/x"}, "--pedal"},
      {{"pareto", pt, "--shift", "2-1", "--speed-kmh", "6", "--pedal", "-0.1", "--out", "/tmp/x"}, "--pedal"},
      {{"optimize", pt, "--shift", "2-1", "--speed-kmh", "6", "--pedal", "0.5", "--end", "soon", "--out", "/tmp/x"}, "--end"},
      {{"optimize", pt, "--shift", "9-5", "--speed-kmh", "15", "--stages", "sometimes", "--out", "/tmp/x"}, "--stages"},
      {{"optimize", pt, "--shift", "3-3", "--speed-kmh", "6", "--out", "/tmp/x"}, "--shift"},
      {{"optimize", pt, "--shift", "1-R", "--speed-kmh", "6", "--out", "/tmp/x"}, "--shift"},
  };
  for (const auto& [args, option] : cases) {
    const CliRun run = runCli(args);
    expectInvalidInput(run);
    EXPECT_NE(run.err.find(option), std::string::npos) << run.err;
  }
}

TEST(CliSweep, DownshiftsUnderPedalsCountEveryRunByType) {
  const std::string dir = tempPath("sweep_down");
  // The tallies are the subject, not the loads: the paper's problem (the binding tooth-force
  // limits of these kickdowns would add a solve each, 15 s against 8 s in Release).
  const CliRun run = runCli({"sweep", referencePowertrain(), "--shifts", "down", "--pedal", "1", "--speeds", "1",
                             "--objectives", "min-time", "--no-load-limits", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["problems"].as<int>(), 8);  // the 8 downshifts between neighbours, one speed each
  int counted = 0;
  for (const YAML::Node& type : summary["types"]) {
    EXPECT_EQ(type["type"].as<std::string>(), "power-on downshift");
    counted += type["solved"].as<int>() + type["not_representable"].as<int>() + type["infeasible"].as<int>() +
               type["failed"].as<int>();
  }
  EXPECT_EQ(counted, 8);
  // The tally against the table's own rows: solved = the rows whose status is optimal.
  const std::vector<std::string> lines = splitLines(readText(dir + "/map.csv"));
  ASSERT_EQ(lines.size(), 9u);
  int optimal = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) optimal += lines[i].find(",optimal,cold,") != std::string::npos;
  int solved = 0;
  for (const YAML::Node& type : summary["types"]) solved += type["solved"].as<int>();
  EXPECT_EQ(solved, optimal);
  EXPECT_GE(solved, 6) << "the downshifts at full pedal solve";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace atshift
