#include "shift_command_options.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cmath>

#include "stage_policy_option.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "domain_errors.hpp"

namespace atshift::cli {
namespace {

void makeDirectory(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + path + "'");
}

}  // namespace

Powertrain loadShiftPowertrain(const ShiftCommandOptions& o) {
  const Powertrain pt = loadPowertrain(o.powertrain);
  return o.no_load_limits ? withoutLoadLimits(pt) : pt;
}

std::vector<ShiftCase> shiftCases(const Powertrain& powertrain, const GearTable& table, const ShiftCommandOptions& o) {
  return shiftCases(powertrain, table, o.shift, o.speed_kmh, o.speed_option->count() > 0, o.grade,
                    o.grade_option->count() > 0, o.pedal, o.pedal_option->count() > 0);
}

ShiftProblem shiftProblem(const Powertrain& powertrain, const ShiftCase& c, const ShiftCommandOptions& o) {
  ShiftProblem problem = aboutPowertrainFile(
      powertrain, [&] { return ShiftProblem(powertrain, *c.shift, c.speed_kmh, c.grade_percent, c.pedal); });
  if (o.settle_option->count() > 0) problem = problem.withSettleHorizon(o.settle);
  return problem;
}

std::string typeText(const ShiftProblem& problem) { return std::string(toString(problem.type())) + (problem.shift().skip ? ", skip" : ""); }

ShiftSolveOptions solveOptions(const ShiftCommandOptions& o) {
  if (o.intervals < 2 || o.intervals > 5000) throw InputError("command line", 0, "--intervals", "expected 2..5000");
  if (o.substeps_option->count() > 0 && (o.substeps < 1 || o.substeps > 100))
    throw InputError("command line", 0, "--substeps", "expected 1..100");
  if (o.ipopt_print < 0 || o.ipopt_print > 12) throw InputError("command line", 0, "--ipopt-print", "expected 0..12");
  if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "expected a positive count");
  if (!(o.jerk_tolerance > 0.0 && o.jerk_tolerance < 1.0))
    throw InputError("command line", 0, "--jerk-tolerance", "expected a fraction in (0, 1)");
  ShiftSolveOptions s;
  if (o.end != "steady" && o.end != "sync")
    throw InputError("command line", 0, "--end", "expected steady or sync, got '" + o.end + "'");
  s.end = o.end == "sync" ? ShiftEnd::Sync : ShiftEnd::Steady;
  s.stages = stagePolicyOption(o.stages);
  if (o.settle_option->count() > 0 && !(std::isfinite(o.settle) && o.settle > 0.0 && o.settle <= 10.0))
    throw InputError("command line", 0, "--settle", "expected a settle horizon in (0, 10] s");
  if (!o.ipopt_options.empty()) {
    const std::string problem = ocp::checkIpoptOptionsFile(o.ipopt_options);
    if (!problem.empty()) throw InputError("command line", 0, "--ipopt-options", problem);
    s.ipopt.options_file = o.ipopt_options;
  }
  s.intervals = o.intervals;
  s.substeps = o.substeps;
  s.ipopt.print_level = o.ipopt_print;
  s.ipopt.max_iterations = o.max_iterations;
  s.jerk_tolerance_relative = o.jerk_tolerance;
  s.ipopt.stop_requested = [] { return interruptRequested(); };  // Ctrl-C ends the running solve
  return s;
}

ShiftControl controlOption(const std::string& actuators) {
  if (actuators.empty()) return ShiftControl::Auto;
  if (actuators == "pressure") return ShiftControl::Pressure;
  if (actuators == "ideal") return ShiftControl::Torque;
  throw InputError("command line", 0, "--actuators", "expected pressure or ideal, got '" + actuators + "'");
}

InputError commandLineError(const ShiftRequestError& e) {
  return InputError("command line", 0, "--" + e.item,
                    e.item == "actuators" ? std::string(e.what()) + " (--actuators ideal)" : std::string(e.what()));
}

ShiftRequest shiftRequest(const ShiftCommandOptions& o) {
  ShiftRequest r;
  r.options = solveOptions(o);
  r.control = controlOption(o.actuators);
  if (o.objective == "min-time") r.objective = ShiftObjective::MinTime;
  else if (o.objective == "min-jerk") r.objective = ShiftObjective::MinJerk;
  else if (o.objective == "zero-jerk") r.objective = ShiftObjective::ZeroJerk;
  else throw InputError("command line", 0, "--objective", "expected min-time, min-jerk or zero-jerk, got '" + o.objective + "'");
  r.duration = o.duration;
  try {
    checkShiftRequest(r);
  } catch (const ShiftRequestError& e) {
    throw commandLineError(e);
  }
  // Each line of a search or a front as it is solved.
  r.progress = [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  };
  return r;
}

std::string caseDirectory(const ShiftCommandOptions& o, const ShiftCase& c, std::size_t cases) {
  makeDirectory(o.out);
  if (cases == 1) return o.out;
  const std::string dir = o.out + "/" + c.label;
  makeDirectory(dir);
  return dir;
}

void addShiftCommandOptions(CLI::App* command, ShiftCommandOptions& o) {
  command->add_option("POWERTRAIN", o.powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shift", o.shift, "shift FROM-TO, any direct shift: up, down or skip (default: the file's scenarios)");
  o.speed_option = command->add_option("--speed-kmh", o.speed_kmh, "vehicle speed [km/h] (with --shift)");
  o.grade_option = command->add_option("--grade", o.grade,
                                       "road grade [%], positive uphill (default: each scenario's grade_percent, or 0)");
  o.pedal_option = command->add_option("--pedal", o.pedal,
                                       "pedal position in [0, 1]: quasi-steady ends under pedal x fuel_max, 0 a power-off "
                                       "shift (default: each scenario's pedal, or road load: steady ends)");
  command->add_option("--intervals", o.intervals,
                      "multiple-shooting intervals N (default 50; under pressure control the inertia phase's, with 10 "
                      "for the fill and 20 for the torque phase)");
  o.substeps_option = command->add_option(
      "--substeps", o.substeps, "RK4 steps per interval M (default: at least 4, and enough for the fastest mode)");
  command->add_option("--ipopt-print", o.ipopt_print, "Ipopt log level 0..12 (default 0)");
  command->add_option("--ipopt-options", o.ipopt_options,
                      "an Ipopt options file, read after atshift's settings (default: none; ./ipopt.opt is never read)");
  command->add_option("--max-iterations", o.max_iterations, "Ipopt iteration limit (default 3000)");
  command->add_option("--jerk-tolerance", o.jerk_tolerance,
                      "end of the front: the shortest shift whose jerk integral is at most this fraction of the min-T jerk "
                      "(default 1e-4)");
  command->add_option("--end", o.end,
                      "steady: the shift ends at the target gear's steady point (default, the paper's); "
                      "sync: it ends at synchronisation, then the target gear settles (see --settle)");
  command->add_option("--stages", o.stages, kStagesHelp);
  o.settle_option = command->add_option("--settle", o.settle,
                                        "with --end sync: the settle horizon after synchronisation [s] (default: the shift's time scale)");
  command->add_option("--out", o.out, "output directory")->required();
  command->add_option("--actuators", o.actuators,
                      "pressure: the shift elements' hydraulic actuators, with fill, torque and inertia phases (the "
                      "default where the gearbox has actuators); ideal: element torques as controls (the paper's)");
  command->add_flag("--no-plots", o.no_plots, "write CSV and JSON only (no gnuplot PNGs)");
  command->add_flag("--no-load-limits", o.no_load_limits,
                    "drop the files' load limits (driveline.shaft_torque_limit, gearsets' tooth_force_limit): the "
                    "paper's unconstrained problem");
}

}  // namespace atshift::cli
