// atshift simulate POWERTRAIN --shift 1-2 --speed-kmh 6 [--pedal P] [profile options | --controls CSV]
//                  [--friction coulomb|prescribed] --out DIR
// Any direct shift; the built-in profile is chosen by the shift and the start (shift_profile.hpp:
// upshift, downshift-flare, downshift-pull-up). The start is the steady point of the FROM gear,
// or with --pedal the quasi-steady point under the pedal's fuel, which the profile then holds.
// Writes DIR/trajectory.csv and DIR/summary.json (each written to a temporary name, then renamed;
// summary.json last, so that it exists only for a complete run). Ctrl-C (SIGINT) or SIGTERM
// stops the run at its next step: nothing is written, the exit status is 130 or 143.
#include <sys/stat.h>

#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/control_history_csv.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/reporting/simulation_report.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

// Step and duration bounds: below 1 µs a step resolves nothing the model holds (its fastest
// mode, the drive-shaft torsion, has a period of milliseconds); every step is a recorded
// sample (a few hundred bytes in memory, a CSV row of about as many characters).
constexpr double kMinStep = 1e-6;        // s
constexpr double kMaxDuration = 600.0;   // s
constexpr double kMaxSteps = 2e6;       // about 1 GB of samples and 0.8 GB of CSV

struct Options {
  std::string powertrain, shift, out, controls, integrator = "rk4", friction = "coulomb", actuators;
  double speed_kmh = 0.0, grade = 0.0, step = 1e-4, duration = 1.0;
  double pedal = 0.0;
  CLI::Option* pedal_option = nullptr;  ///< given: start at the quasi-steady point; not given: the steady point
  ShiftProfileOptions profile;
  std::string fuel = "hold";
};

void checkNumericOptions(const Options& options) {
  checkOption(options.speed_kmh, "--speed-kmh", kVehicleSpeedKmh);
  checkOption(options.grade, "--grade", kGradePercent);
  if (options.pedal_option->count() > 0) checkOption(options.pedal, "--pedal", kPedal);
  checkOption(options.step, "--step", {kMinStep, true, 0.01, "s"});
  checkOption(options.duration, "--duration", {0.0, false, kMaxDuration, "s"});
  if (options.duration / options.step > kMaxSteps * (1.0 + 1e-9))  // 600 / 3e-4 is 2e6 to round-off
    throw InputError("command line", 0, "--step",
                     "--duration " + numberText(options.duration) + " s at --step " + numberText(options.step) +
                         " s is " + numberText(options.duration / options.step) + " steps, expected at most " +
                         numberText(kMaxSteps) + " (every step is kept in memory and in trajectory.csv)");
  // The profile's times and torque are checked even with --controls (which ignores them), so
  // that a mistyped value never passes silently.
  checkOption(options.profile.release_at, "--release-at", {0.0, true, kMaxDuration, "s"});
  checkOption(options.profile.release_time, "--release-time", {0.0, false, kMaxDuration, "s"});
  checkOption(options.profile.ramp_time, "--ramp", {0.0, false, kMaxDuration, "s"});
  checkOption(options.profile.oncoming_torque, "--oncoming-torque", {0.0, true, 1.0e7, "N·m"});  // the loader's capacity limit
}

int run(const Options& options) {
  checkNumericOptions(options);
  if (options.fuel != "hold" && options.fuel != "cut")
    throw InputError("command line", 0, "--fuel", "expected hold or cut, got '" + options.fuel + "'");
  if (options.integrator != "rk4" && options.integrator != "adaptive")
    throw InputError("command line", 0, "--integrator", "expected rk4 or adaptive, got '" + options.integrator + "'");
  if (options.friction != "coulomb" && options.friction != "prescribed")
    throw InputError("command line", 0, "--friction", "expected coulomb or prescribed, got '" + options.friction + "'");
  const InterruptScope interrupts;  // from here on Ctrl-C stops the run cleanly (core/interrupt.hpp)
  const Powertrain powertrain = loadPowertrain(options.powertrain);
  const GearTable& table = powertrain.gearTable();
  const Shift& shift = parseShift(powertrain, table, options.shift);
  const bool pedal = options.pedal_option->count() > 0;
  const OperatingPoint start = aboutPowertrainFile(powertrain, [&] {
    return pedal ? quasiSteadyOperatingPoint(powertrain, shift.from, options.speed_kmh, pedalFuel(powertrain, options.pedal),
                                             options.grade)
                 : steadyOperatingPoint(powertrain, shift.from, options.speed_kmh, options.grade);
  });
  ShiftProfileOptions profile = options.profile;
  profile.cut_fuel = options.fuel == "cut";
  const bool built_in = options.controls.empty();
  // The built-in profile in pressure commands where the shift's elements have actuators (unless
  // --actuators ideal), under the Coulomb law; a history file says by its columns what it holds.
  const ShiftControl asked = controlOption(options.actuators);
  const bool pressures = built_in && aboutRequest(powertrain, [&] {
                           return resolveControl(powertrain.gearbox(), shift, asked) == ShiftControl::Pressure;
                         });
  if (pressures && options.friction != "coulomb")
    throw InputError("command line", 0, "--friction",
                     "the built-in profile under pressure control needs the Coulomb law (or --actuators ideal)");
  const BuiltInShift built = !built_in ? BuiltInShift{}
                             : pressures ? builtInPressureShift(powertrain, shift, start, profile)
                                         : builtInShift(powertrain, shift, start, profile);
  const ControlHistory history = built_in ? built.history
                                          : readControlHistoryCsv(options.controls, powertrain.gearbox(),
                                                                  powertrain.engine.fuelMax());
  // A history of pressure commands (<element>_pressure columns) runs under pressure control from
  // the actuated start: the off-going elements at p_max, the on-coming ones vented and filling.
  if (history.pressure_commands && options.friction != "coulomb")
    throw InputError(options.controls, 0, "--friction",
                     "pressure commands need the Coulomb law: an element's torque is its actuator's capacity");
  SimulationSetup setup;
  try {
    setup = built_in                   ? built.setup
            : history.pressure_commands ? pressureControlSetup(powertrain.gearbox(), shift, start)
                                        : shiftSetup(shift, start);
  } catch (const std::invalid_argument& e) {  // a slipping element of the shift without an actuator
    throw InputError(options.controls, 0, "header", std::string("pressure commands for shift ") + options.shift + ": " + e.what());
  }
  SimulationOptions sim;
  sim.integrator = options.integrator == "rk4" ? Integrator::RK4 : Integrator::Adaptive;
  sim.step = options.step;
  sim.duration = options.duration;
  sim.grade_percent = options.grade;
  sim.friction = options.friction == "coulomb" ? FrictionLaw::Coulomb : FrictionLaw::Prescribed;
  SimulationResult result;
  try {
    result = simulate(powertrain, setup, history, sim);
  } catch (const std::domain_error& e) {
    throw InputError(options.powertrain, 0, "simulation of " + options.shift, e.what());
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {  // the adaptive step underflowed: a solver outcome
    std::cerr << "atshift: simulation of " << options.shift << " did not complete: " << e.what() << "; nothing written\n";
    return kExitNotConverged;
  }
  if (result.interrupted)
    return reportInterrupted("at t = " + numberText(result.interrupted_at) + " s of " + numberText(options.duration) +
                       " s; nothing written to " + options.out);

  // summary.json is the mark of a complete run: it is removed first and written last, so it
  // exists only beside the trajectory.csv of the same, finished run (each file is written
  // atomically, io/atomic_file.hpp).
  if (::mkdir(options.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + options.out + "'");
  const std::string trajectory_path = options.out + "/trajectory.csv", summary_path = options.out + "/summary.json";
  if (std::remove(summary_path.c_str()) != 0 && errno != ENOENT)
    throw InputError("command line", 0, "--out", "cannot replace '" + summary_path + "'");
  try {
    writeSimulationTrajectoryCsv(trajectory_path, powertrain, history, result);
  } catch (const SimulationWriteInterrupted&) {
    return reportInterrupted("while writing " + trajectory_path + " (left as it was before this run); no summary.json in " +
                       options.out);
  }
  // From here the run completes: the summary is small and marks the trajectory just written.
  writeSimulationSummary(summary_path,
                         {options.shift, options.speed_kmh, options.grade, options.integrator, options.step, options.duration,
                          built_in ? toString(built.kind) : "", pedal, options.pedal, history.pressure_commands},
                         powertrain, shift, result);
  std::printf("%s %s at %g km/h: %s", powertrain.name.c_str(), options.shift.c_str(), options.speed_kmh,
              result.synchronised ? "synchronised" : "did NOT synchronise");
  for (std::size_t k = 0; k < shift.on_coming.size(); ++k)
    if (!std::isnan(result.sync_times[k]))
      std::printf(", %s locked at %.4f s", powertrain.gearbox().elements[shift.on_coming[k]].name.c_str(), result.sync_times[k]);
  std::printf("; ends in %s; %zu stick-slip event%s", result.phases.back().label.c_str(), result.events.size(),
              result.events.size() == 1 ? "" : "s");
  const Gearbox& box = powertrain.gearbox();
  const Eigen::VectorXd negative = negativeDissipation(result);
  // Under Coulomb the quadrature's truncation at zero crossings leaves about 1e-8 of the
  // dissipated energy; motoring from prescribed torques is of the order of joules.
  const double motoring = -1e-6 * std::max(1.0, result.element_dissipation.cwiseAbs().maxCoeff());
  for (int e = 0; e < box.numElements(); ++e)
    if (negative[e] < motoring)
      std::printf("; %s motors (negative dissipation %.3g J)", box.elements[e].name.c_str(), negative[e]);
  for (int e : result.capacity_exceeded)
    std::printf("; %s exceeds its capacity (peak reaction %.0f N·m > %.0f N·m)", box.elements[e].name.c_str(),
                result.peak_locked_torque[e], box.elements[e].capacity);
  std::printf("; energy balance residual %.1e; wrote %s/trajectory.csv, %s/summary.json\n", result.energyResidualRelative(),
              options.out.c_str(), options.out.c_str());
  return kExitOk;
}

}  // namespace

void registerSimulate(CLI::App& app, Action& action) {
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("simulate", "Simulate a shift for a built-in profile or a control history");
  command->add_option("POWERTRAIN", options->powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shift", options->shift, "direct shift FROM-TO, e.g. 1-2 or 2-1")->required();
  command->add_option("--speed-kmh", options->speed_kmh, "vehicle speed of the initial point [km/h]")->required();
  options->pedal_option = command->add_option("--pedal", options->pedal,
                      "pedal position in [0, 1]: start at the quasi-steady point under the fuel p·fuel_max (capped at "
                      "full load) and hold that fuel (default: the steady point at road load)");
  command->add_option("--grade", options->grade, "road grade [%] (default 0)");
  command->add_option("--out", options->out, "output directory")->required();
  command->add_option("--controls", options->controls,
                      "control history CSV: t,u_f,<element>,... (torques) or t,u_f,<element>_pressure,... (pressure "
                      "commands [bar], e.g. optimize's commands.csv), instead of the profile");
  command->add_option("--release-at", options->profile.release_at, "profile: time the off-going elements start to release [s]");
  command->add_option("--release-time", options->profile.release_time, "profile: off-going ramp to zero [s] (default 0.01)");
  command->add_option("--oncoming-torque", options->profile.oncoming_torque,
                      "profile: on-coming torque magnitude [N·m] (default half capacity; a power-on downshift's at sync)");
  command->add_option("--ramp", options->profile.ramp_time,
                      "profile: on-coming ramp time [s] (default 0.05; a power-on downshift engages at sync instead)");
  command->add_option("--fuel", options->fuel,
                      "profile: hold the start's fuel or cut it at release (default hold; a downshift with the fuel cut "
                      "is power-off: the on-coming element pulls the input up)");
  command->add_option("--actuators", options->actuators,
                      "the built-in profile: pressure (commands to the shift elements' actuators, the default where the "
                      "gearbox has them; --release-at then counts from the end of the fill) or ideal (capacities)");
  command->add_option("--integrator", options->integrator, "rk4 (fixed step) or adaptive (Dormand-Prince 5(4))");
  command->add_option("--friction", options->friction,
                      "coulomb (stick-slip; the history gives capacities) or prescribed (torques as given)");
  command->add_option("--step", options->step, "RK4 step / adaptive initial step [s] (default 1e-4)");
  command->add_option("--duration", options->duration, "simulated time [s] (default 1)");
  command->callback([options, &action] { action = [options] { return run(*options); }; });
}

}  // namespace atshift::cli
