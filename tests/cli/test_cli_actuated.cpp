// `atshift optimize` and `atshift simulate` on a powertrain whose gearbox has actuators
// (docs/model.md §19): the shift runs under pressure control, its commands come out as a
// control history that `simulate --controls` replays to the same breakaway and lock, and
// `--actuators ideal` keeps torque control.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <cstdio>
#include <fstream>
#include <string>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;

std::string actuatedHauler() { return gearboxPath("a40g-hauler-actuated.yaml"); }

bool hasColumn(const std::string& header, const std::string& name) {
  return ("," + header + ",").find("," + name + ",") != std::string::npos;
}

TEST(CliActuated, OptimizeWritesThePressuresAndSimulateReplaysItsCommandsToTheSameBreakawayAndLock) {
  const std::string dir = tempPath("act45"), sim = tempPath("act45sim");
  const CliRun run = runCli({"optimize", actuatedHauler(), "--shift", "4-5", "--speed-kmh", "15", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err << run.out;
  EXPECT_NE(run.out.find("under pressure control"), std::string::npos) << run.out;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["actuators"].as<std::string>(), "pressure");
  EXPECT_TRUE(summary["converged"].as<bool>());
  const double T = summary["shift_duration_s"].as<double>();
  const double breakaway = summary["breakaway_time_s"].as<double>();
  ASSERT_EQ(summary["phases"].size(), 3u);
  EXPECT_EQ(summary["phases"][0]["name"].as<std::string>(), "fill");
  EXPECT_EQ(summary["phases"][2]["name"].as<std::string>(), "inertia");
  EXPECT_DOUBLE_EQ(summary["phases"][2]["start_s"].as<double>(), breakaway);
  EXPECT_GT(T, summary["torque_controlled_min_time_s"].as<double>() + summary["fill_time_s"].as<double>());
  // The optimizer's own replay.
  EXPECT_NEAR(summary["replay"]["breakaway_time_s"].as<double>(), breakaway, 1e-4 * T);
  EXPECT_NEAR(summary["replay"]["lock_time_s"].as<double>(), T, 1e-4 * T);
  EXPECT_LT(summary["replay"]["node_state_error"].as<double>(), 1e-4);
  // The end as physics (ActuatedEndCheck), as summary.json reports it: B3 open at the end and in the
  // replay's settle window, B1 holding with its margin and locked in it.
  EXPECT_EQ(summary["status"].as<std::string>(), "optimal");
  EXPECT_TRUE(summary["end_holds"].as<bool>());
  const YAML::Node end = summary["end"];
  EXPECT_TRUE(end["holds"].as<bool>());
  EXPECT_EQ(end["window_stick_slip_events"].as<int>(), 0);
  const YAML::Node b3 = end["elements"]["B3"], b1 = end["elements"]["B1"];
  EXPECT_EQ(b3["role"].as<std::string>(), "off-going");
  EXPECT_LE(b3["torque_Nm"].as<double>(), b3["released_torque_Nm"].as<double>() * (1 + 1e-3));
  EXPECT_LE(b3["window_peak_torque_Nm"].as<double>(), b3["released_torque_Nm"].as<double>() * (1 + 1e-3));
  EXPECT_EQ(b1["role"].as<std::string>(), "on-coming");
  EXPECT_GE(b1["holding_margin"].as<double>(), -1e-3);
  EXPECT_EQ(b1["window_peak_slip_rad_s"].as<double>(), 0.0);
  EXPECT_EQ(summary["phases"][2]["substeps"].as<int>(), 4);  // the bundled lags: the grid's own steps
  const std::vector<std::string> lines = splitLines(readText(dir + "/trajectory.csv"));
  ASSERT_GT(lines.size(), 50u);
  for (const char* column : {"phase", "u_f", "p_cmd_B3", "p_B3", "C_B3", "tau_B3", "slip_B1", "p_B1", "a", "da_dt"})
    EXPECT_TRUE(hasColumn(lines[0], column)) << column << " in " << lines[0];
  if (std::filesystem::exists(dir + "/controls.png")) {  // gnuplot is there
    EXPECT_TRUE(std::filesystem::exists(dir + "/pressures.png"));
  }

  // commands.csv through `simulate`: the simulator's own lags and stick-slip law, nothing imposed.
  const std::vector<std::string> commands = splitLines(readText(dir + "/commands.csv"));
  ASSERT_GT(commands.size(), 2u);
  EXPECT_EQ(commands[1], "t,u_f,B3_pressure,B1_pressure");
  const CliRun replay = runCli({"simulate", actuatedHauler(), "--shift", "4-5", "--speed-kmh", "15", "--controls",
                                dir + "/commands.csv", "--integrator", "adaptive", "--duration", std::to_string(1.1 * T),
                                "--out", sim});
  ASSERT_EQ(replay.status, 0) << replay.err;
  const YAML::Node simulated = YAML::LoadFile(sim + "/summary.json");
  EXPECT_EQ(simulated["controls"].as<std::string>(), "pressure");
  EXPECT_TRUE(simulated["synchronised"].as<bool>());
  EXPECT_NEAR(simulated["sync_time"]["B1"].as<double>(), T, 1e-4 * T);
  const YAML::Node events = simulated["events"];
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0]["element"].as<std::string>(), "B3");
  EXPECT_EQ(events[0]["kind"].as<std::string>(), "breakaway");
  EXPECT_NEAR(events[0]["t"].as<double>(), breakaway, 1e-4 * T);
  EXPECT_LT(simulated["energy_J"]["balance_residual_relative"].as<double>(), 1e-6);
  const std::string header = splitLines(readText(sim + "/trajectory.csv"))[0];
  for (const char* column : {"p_cmd_B3", "p_B3", "C_B3", "p_cmd_B1", "p_B1", "C_B1"})
    EXPECT_TRUE(hasColumn(header, column)) << column << " in " << header;
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(sim);
}

TEST(CliActuated, ParetoWritesAFrontOfPressureControlledShiftsAndOptimizeSolvesMinJerkOnIt) {
  const std::string dir = tempPath("par45"), jerk = tempPath("minjerk45");
  const CliRun run = runCli({"pareto", actuatedHauler(), "--shift", "4-5", "--speed-kmh", "15", "--points", "3", "--no-plots",
                             "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err << run.out;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["actuators"].as<std::string>(), "pressure");
  EXPECT_TRUE(summary["complete"].as<bool>());
  ASSERT_EQ(summary["points"].size(), 3u);
  EXPECT_EQ(summary["points"][0]["objective"].as<std::string>(), "min-time");
  EXPECT_EQ(summary["points"][2]["objective"].as<std::string>(), "min-jerk");
  const double A0 = summary["points"][0]["jerk_integral"].as<double>();
  EXPECT_LE(summary["points"][2]["jerk_integral"].as<double>(), 1e-4 * A0);  // the end of the front, --jerk-tolerance
  const std::vector<std::string> front = splitLines(readText(dir + "/front.csv"));
  ASSERT_EQ(front.size(), 4u);
  EXPECT_EQ(front[0], "point,duration_s,jerk_integral,status,compromise");
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/point-" + std::to_string(i) + "-trajectory.csv")) << i;
    EXPECT_TRUE(std::filesystem::exists(dir + "/point-" + std::to_string(i) + "-commands.csv")) << i;
  }
  // Min A through optimize, 5 % longer than min T: the jerk below min T's.
  const double T0 = summary["points"][0]["shift_duration_s"].as<double>();
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.17g", 1.05 * T0);
  const CliRun minjerk = runCli({"optimize", actuatedHauler(), "--shift", "4-5", "--speed-kmh", "15", "--objective", "min-jerk",
                                 "--duration", duration, "--no-plots", "--out", jerk});
  ASSERT_EQ(minjerk.status, 0) << minjerk.err << minjerk.out;
  const YAML::Node solved = YAML::LoadFile(jerk + "/summary.json");
  EXPECT_EQ(solved["objective"].as<std::string>(), "min-jerk");
  EXPECT_NEAR(solved["shift_duration_s"].as<double>(), 1.05 * T0, 1e-8);
  EXPECT_LT(solved["jerk_integral"].as<double>(), 0.01 * A0);
  EXPECT_LT(solved["replay"]["node_state_error"].as<double>(), 1e-4);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(jerk);
}

TEST(CliActuated, SimulatesTheBuiltInProfileInPressureCommandsAfterTheFill) {
  // The 1-2 at 6 km/h from the built-in profile: K3 held at its kiss point through its 0.15 s
  // fill, B5 released from the fill's end: B5 breaks away only after the fill, and K3 locks after.
  const std::string dir = tempPath("profile12");
  const CliRun run = runCli({"simulate", actuatedHauler(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "0.6", "--out", dir});
  ASSERT_EQ(run.status, 0) << run.err;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_EQ(summary["controls"].as<std::string>(), "pressure");
  EXPECT_EQ(summary["profile"].as<std::string>(), "upshift");
  EXPECT_TRUE(summary["synchronised"].as<bool>());
  const YAML::Node events = summary["events"];
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events[0]["element"].as<std::string>(), "B5");
  EXPECT_EQ(events[0]["kind"].as<std::string>(), "breakaway");
  EXPECT_GT(events[0]["t"].as<double>(), 0.15);
  EXPECT_GT(summary["sync_time"]["K3"].as<double>(), events[0]["t"].as<double>());
  EXPECT_LT(summary["energy_J"]["balance_residual_relative"].as<double>(), 1e-6);
  std::filesystem::remove_all(dir);
  // --actuators ideal: the capacity profile of torque control.
  const CliRun ideal = runCli({"simulate", actuatedHauler(), "--shift", "1-2", "--speed-kmh", "6", "--duration", "0.3",
                               "--actuators", "ideal", "--out", dir});
  ASSERT_EQ(ideal.status, 0) << ideal.err;
  EXPECT_EQ(YAML::LoadFile(dir + "/summary.json")["controls"].as<std::string>(), "torque");
  std::filesystem::remove_all(dir);
  // A power-on downshift's profile engages at sync, which pressure commands cannot say.
  const CliRun flare = runCli({"simulate", actuatedHauler(), "--shift", "2-1", "--speed-kmh", "6", "--out", dir});
  expectInvalidInput(flare);
  EXPECT_NE(flare.err.find("downshift-flare"), std::string::npos) << flare.err;
}

TEST(CliActuated, IdealKeepsTorqueControlAndWhatPressureControlCannotDoExitsTwo) {
  const std::string dir = tempPath("act12ideal");
  const CliRun ideal = runCli({"optimize", actuatedHauler(), "--shift", "1-2", "--speed-kmh", "6", "--actuators", "ideal",
                               "--no-plots", "--out", dir});
  ASSERT_EQ(ideal.status, 0) << ideal.err;
  const YAML::Node summary = YAML::LoadFile(dir + "/summary.json");
  EXPECT_FALSE(summary["actuators"].IsDefined());
  EXPECT_TRUE(hasColumn(splitLines(readText(dir + "/trajectory.csv"))[0], "tau_K3"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/commands.csv"));
  std::filesystem::remove_all(dir);

  const std::vector<std::string> shift{"--shift", "1-2", "--speed-kmh", "6", "--out", tempPath("act_bad")};
  auto with = [&](std::vector<std::string> args) {
    args.insert(args.end(), shift.begin(), shift.end());
    return args;
  };
  expectInvalidInput(runCli(with({"optimize", actuatedHauler(), "--actuators", "hydraulic"})));
  expectInvalidInput(runCli(with({"optimize", referencePowertrain(), "--actuators", "pressure"})));
  expectInvalidInput(runCli(with({"optimize", actuatedHauler(), "--objective", "zero-jerk"})));
  expectInvalidInput(runCli(with({"optimize", actuatedHauler(), "--objective", "min-jerk", "--duration", "0.1"})));  // within the fill
  expectInvalidInput(runCli(with({"optimize", actuatedHauler(), "--end", "sync"})));
  // Pressure commands: the Coulomb law only, elements with actuators only, within [0, p_max].
  const std::string csv = tempPath("pressures") + ".csv";
  const auto write = [&](const std::string& text) { std::ofstream(csv) << text; };
  write("t,u_f,B5_pressure,K3_pressure\n0,39.58,18,0\n0.2,39.58,0,5\n");
  expectInvalidInput(runCli(with({"simulate", actuatedHauler(), "--controls", csv, "--friction", "prescribed"})));
  const CliRun plain = runCli(with({"simulate", referencePowertrain(), "--controls", csv}));
  expectInvalidInput(plain);
  EXPECT_NE(plain.err.find("no actuator"), std::string::npos) << plain.err;
  write("t,u_f,B5_pressure,K3_pressure\n0,39.58,18,0\n0.2,39.58,0,18.5\n");
  const CliRun high = runCli(with({"simulate", actuatedHauler(), "--controls", csv}));
  expectInvalidInput(high);
  EXPECT_NE(high.err.find(":3: K3_pressure"), std::string::npos) << high.err;
  write("t,u_f,B5_pressure,K3\n0,39.58,18,0\n");
  const CliRun mixed = runCli(with({"simulate", actuatedHauler(), "--controls", csv}));
  expectInvalidInput(mixed);
  EXPECT_NE(mixed.err.find("not both"), std::string::npos) << mixed.err;
  std::filesystem::remove(csv);
}

}  // namespace
}  // namespace atshift
