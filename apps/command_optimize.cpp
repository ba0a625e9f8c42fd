// atshift optimize POWERTRAIN [--shift 1-2 --speed-kmh 6] --objective min-time|min-jerk|zero-jerk
//                  [--duration S] [--intervals N] [--substeps M] --out DIR
// atshift pareto   POWERTRAIN [--shift 1-2 --speed-kmh 6] --points K --out DIR
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/powertrain/powertrain_loader.hpp"
#include "atshift/shift/shift_optimizer.hpp"
#include "atshift/shift/shift_report.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"

namespace atshift::cli {
namespace {

struct Options {
  std::string powertrain, shift, out, objective = "min-time", ipopt_options, end = "steady";
  double settle = 0.0;
  CLI::Option* settle_option = nullptr;
  double speed_kmh = 0.0, grade = 0.0, duration = 0.0;
  int intervals = 50, substeps = 0, points = 8, ipopt_print = 0, max_iterations = 3000;
  double jerk_tolerance = 1e-4;
  bool no_plots = false;
  CLI::Option* speed_option = nullptr;
  CLI::Option* substeps_option = nullptr;
};

void makeDirectory(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + path + "'");
}

ShiftSolveOptions solveOptions(const Options& o) {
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

// A fixed duration that the --substeps given cannot resolve is the user's request to change.
template <class Solve>
void withSubstepsChecked(Solve&& solve) {
  try {
    solve();
  } catch (const UnsafeStepError& e) {
    throw InputError("command line", 0, "--substeps", e.what());
  }
}

std::string caseDirectory(const Options& o, const ShiftCase& c, std::size_t cases) {
  makeDirectory(o.out);
  if (cases == 1) return o.out;
  const std::string dir = o.out + "/" + c.label;
  makeDirectory(dir);
  return dir;
}

void writeSolution(const std::string& dir, const std::string& stem, const ShiftProblem& problem, const ShiftSolution& s,
                   const ShiftSolveOptions& options, const std::string& end_definition, bool plots) {
  // A solve that did not converge leaves its status in summary.json and its last iterate under
  // a name that says so; no plots, nothing that looks like an optimal transient.
  const std::string trajectory = s.converged() ? "trajectory.csv" : "last-iterate-trajectory.csv";
  writeShiftTrajectoryCsv(dir + "/" + stem + trajectory, problem, s);
  writeFileAtomically(dir + "/" + stem + "summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    if (end_definition.empty()) {
      writeShiftSummary(json, problem, s, options);
    } else {
      json.beginObject().key("end_definition").value(end_definition).key("solution");
      writeShiftSummary(json, problem, s, options);
      json.endObject();
    }
  });
  if (s.converged() && plots)
    plotShiftSolutions(dir + "/" + stem, problem, {dir + "/" + stem + trajectory}, {""}, {{s.sync_time, "sync"}});
}

int runOptimize(const Options& o) {
  const ShiftSolveOptions options = solveOptions(o);  // the command line first, then the files
  const Powertrain pt = loadPowertrain(o.powertrain);
  const GearTable table = buildGearTable(pt.gearbox, assembleGearbox(pt.gearbox));
  if (o.objective != "min-time" && o.objective != "min-jerk" && o.objective != "zero-jerk")
    throw InputError("command line", 0, "--objective", "expected min-time, min-jerk or zero-jerk, got '" + o.objective + "'");
  if (o.objective == "min-jerk" && !(std::isfinite(o.duration) && o.duration > 0.0 && o.duration <= 10.0))
    throw InputError("command line", 0, "--duration", "min-jerk needs a shift duration in (0, 10] s");
  const auto cases = shiftCases(pt, table, o.shift, o.speed_kmh, o.speed_option->count() > 0);
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished shifts stay written
  bool all_converged = true;
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    ShiftProblem problem = aboutPowertrainFile(pt, [&] { return ShiftProblem(pt, *c.shift, c.speed_kmh, o.grade); });
    if (o.settle_option->count() > 0) problem.setSettleHorizon(o.settle);
    ShiftOptimizer optimizer(problem, options);
    std::string definition;
    ShiftSolution solution;
    withSubstepsChecked([&] {
      if (o.objective == "min-time") {
        solution = optimizer.minTime();
      } else {
        const ShiftSolution min_time = optimizer.minTime();
        // A fixed duration is its own problem: it starts from min T where that converged, and
        // from the linear guess where it did not (min T failing says nothing of a longer shift).
        if (o.objective == "min-jerk") solution = optimizer.minJerk(o.duration, min_time.converged() ? &min_time : nullptr);
        else if (!min_time.converged()) solution = min_time;
        else
          solution = optimizer.endOfFront(min_time, &definition, [](const std::string& line) {
            std::printf("  %s\n", line.c_str());
            std::fflush(stdout);
          });
      }
    });
    if (interruptRequested())
      return reportInterrupted("during " + problem.label() + "; " + std::to_string(done) + " of " +
                               std::to_string(cases.size()) + " shifts written under " + o.out + ", this one not");
    const std::string dir = caseDirectory(o, c, cases.size());
    writeSolution(dir, "", problem, solution, options, definition, !o.no_plots);
    ++done;
    // The problem that produced the result, which for zero-jerk can be a min-jerk solve (the
    // end of the front by its tolerance definition).
    std::printf("%s %s at %g km/h: %s %s, duration %.5f s (sync %.5f s), jerk integral %.4g, %d iterations, %.3f s%s%s\n",
                pt.name.c_str(), problem.label().c_str(), c.speed_kmh, toString(solution.objective),
                ocp::toString(solution.solver.status), solution.duration, solution.sync_time, solution.jerk_integral,
                solution.solver.iterations, solution.solver.wall_time,
                definition.empty() ? "" : "; asked for zero-jerk, end of the front: ", definition.c_str());
    all_converged = all_converged && solution.converged();
  }
  return all_converged ? kExitOk : kExitNotConverged;
}

struct FrontRow {
  std::string label;
  TradeOffFront front;
};

void printPaperTable(const std::vector<FrontRow>& rows, const std::vector<const ShiftProblem*>& problems) {
  std::printf("\n%-12s %-11s %10s %10s %12s  %s\n", "shift", "solution", "duration", "sync", "jerk",
              "energy dissipated per element [J]");
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const TradeOffFront& f = rows[r].front;
    if (f.points.empty()) continue;
    const Gearbox& box = problems[r]->powertrain().gearbox;
    const PowertrainPhaseModel& m = problems[r]->model();
    const std::pair<const char*, const ShiftSolution*> lines[] = {
        {"min T", &f.points.front()}, {"compromise", &f.points[f.compromise]}, {"min A", &f.points.back()}};
    for (const auto& [name, s] : lines) {
      std::string energies;
      for (int k = 0; k < m.state().s; ++k) {
        char cell[48];
        std::snprintf(cell, sizeof cell, "%s%s %.1f", k ? ", " : "", box.elements[m.slipping()[k]].name.c_str(), s->dissipated_energy[k]);
        energies += cell;
      }
      std::printf("%-12s %-11s %9.5fs %9.5fs %12.4g  %s\n", rows[r].label.c_str(), name, s->duration, s->sync_time,
                  s->jerk_integral, energies.c_str());
    }
    const ShiftSolution& t = f.points.front();
    const ShiftSolution& c = f.points[f.compromise];
    std::printf("%-12s compromise: duration %+.2f %%, jerk %+.1f %% against min T (paper: +0.22 %%/-64.7 %% for 1-2, +4 %%/-55.9 %% for 4-5)\n",
                rows[r].label.c_str(), 100.0 * (c.duration / t.duration - 1.0), 100.0 * (c.jerk_integral / t.jerk_integral - 1.0));
  }
}

int runPareto(const Options& o) {
  const ShiftSolveOptions options = solveOptions(o);  // the command line first, then the files
  const Powertrain pt = loadPowertrain(o.powertrain);
  const GearTable table = buildGearTable(pt.gearbox, assembleGearbox(pt.gearbox));
  if (o.points < 3 || o.points > 100) throw InputError("command line", 0, "--points", "expected 3..100 front points");
  const auto cases = shiftCases(pt, table, o.shift, o.speed_kmh, o.speed_option->count() > 0);
  std::vector<std::unique_ptr<ShiftProblem>> problems;
  std::vector<FrontRow> rows;
  bool complete = true;
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished fronts stay written
  for (const ShiftCase& c : cases) {
    problems.push_back(std::make_unique<ShiftProblem>(pt, *c.shift, c.speed_kmh, o.grade));
    if (o.settle_option->count() > 0) problems.back()->setSettleHorizon(o.settle);
    const ShiftProblem& problem = *problems.back();
    ShiftOptimizer optimizer(problem, options);
    std::printf("%s %s at %g km/h: trade-off front of %d points\n", pt.name.c_str(), problem.label().c_str(), c.speed_kmh, o.points);
    std::fflush(stdout);
    TradeOffFront front;
    withSubstepsChecked([&] {
      front = optimizer.tradeOff(o.points, [](const std::string& line) {
        std::printf("  %s\n", line.c_str());
        std::fflush(stdout);
      });
    });
    if (interruptRequested())
      return reportInterrupted("during the front of " + problem.label() + "; " + std::to_string(rows.size()) + " of " +
                               std::to_string(cases.size()) + " fronts written under " + o.out + ", this one not");
    const std::string dir = caseDirectory(o, c, cases.size());
    std::vector<std::string> csv, labels;
    for (std::size_t i = 0; i < front.points.size(); ++i) {
      const std::string stem = "point-" + std::to_string(i) + "-";
      if (!front.points[i].converged()) {
        writeShiftTrajectoryCsv(dir + "/" + stem + "last-iterate-trajectory.csv", problem, front.points[i]);
        continue;
      }
      writeShiftTrajectoryCsv(dir + "/" + stem + "trajectory.csv", problem, front.points[i]);
      if (i == 0 || static_cast<int>(i) == front.compromise || i + 1 == front.points.size()) {
        csv.push_back(dir + "/" + stem + "trajectory.csv");
        labels.push_back(i == 0 ? "min T" : i + 1 == front.points.size() ? "min A" : "compromise");
      }
    }
    if (front.complete) writeFrontCsv(dir + "/front.csv", front);
    if (front.complete && !o.no_plots) {
      plotFront(dir + "/front.png", dir + "/front.csv", pt.name + ", " + problem.label() + ": time/jerk trade-off");
      std::vector<PlotMarker> markers;
      for (std::size_t i = 0; i < front.points.size(); ++i)
        if (i == 0 || static_cast<int>(i) == front.compromise || i + 1 == front.points.size())
          markers.push_back({front.points[i].sync_time,
                             std::string("sync ") + (i == 0 ? "min T" : i + 1 == front.points.size() ? "min A" : "compromise")});
      plotShiftSolutions(dir + "/", problem, csv, labels, markers);
    }
    writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
      JsonWriter json(out);
      json.beginObject().key("shift").value(problem.label()).key("speed_kmh").value(c.speed_kmh);
      json.key("complete").value(front.complete).key("end_definition").value(front.end_definition);
      json.key("compromise").value(front.compromise).key("points").beginArray();
      for (const ShiftSolution& s : front.points) writeShiftSummary(json, problem, s, options);
      json.endArray().key("min_time");
      writeShiftSummary(json, problem, front.min_time, options);
      json.endObject();
    });
    complete = complete && front.complete && front.min_time.converged();
    rows.push_back({c.label, std::move(front)});
  }
  std::vector<const ShiftProblem*> views;
  for (const auto& p : problems) views.push_back(p.get());
  printPaperTable(rows, views);
  return complete ? kExitOk : kExitNotConverged;
}

void addCommonOptions(CLI::App* command, Options& o) {
  command->add_option("POWERTRAIN", o.powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shift", o.shift, "upshift FROM-TO (default: the file's scenarios)");
  o.speed_option = command->add_option("--speed-kmh", o.speed_kmh, "vehicle speed [km/h] (with --shift)");
  command->add_option("--grade", o.grade, "road grade [%] (default 0)");
  command->add_option("--intervals", o.intervals, "multiple-shooting intervals N (default 50)");
  o.substeps_option = command->add_option(
      "--substeps", o.substeps, "RK4 steps per interval M (default: at least 4, and enough for the fastest mode)");
  command->add_option("--ipopt-print", o.ipopt_print, "Ipopt log level 0..12 (default 0)");
  command->add_option("--ipopt-options", o.ipopt_options,
                      "an Ipopt options file, read after atshift's settings (default: none; ./ipopt.opt is never read)");
  command->add_option("--max-iterations", o.max_iterations, "Ipopt iteration limit (default 3000)");
  command->add_option("--jerk-tolerance", o.jerk_tolerance,
                      "end of the front by bisection: min-jerk below this fraction of the min-T jerk (default 1e-4)");
  command->add_option("--end", o.end,
                      "steady: the shift ends at the target gear's steady point (default, the paper's); "
                      "sync: it ends at synchronisation, then the target gear settles (see --settle)");
  o.settle_option = command->add_option("--settle", o.settle,
                                        "with --end sync: the settle horizon after synchronisation [s] (default: the shift's time scale)");
  command->add_option("--out", o.out, "output directory")->required();
  command->add_flag("--no-plots", o.no_plots, "write CSV and JSON only (no gnuplot PNGs)");
}

}  // namespace

void registerOptimize(CLI::App& app, Action& action) {
  auto o = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("optimize", "Optimal shift transient: min-time, min-jerk or zero-jerk");
  addCommonOptions(command, *o);
  command->add_option("--objective", o->objective, "min-time (default), min-jerk or zero-jerk");
  command->add_option("--duration", o->duration, "shift duration for min-jerk [s]");
  command->callback([o, &action] { action = [o] { return runOptimize(*o); }; });
}

void registerPareto(CLI::App& app, Action& action) {
  auto o = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("pareto", "Time/jerk trade-off front of a shift (paper section 3)");
  addCommonOptions(command, *o);
  command->add_option("--points", o->points, "front points including min T and the end (default 8)");
  command->callback([o, &action] { action = [o] { return runPareto(*o); }; });
}

}  // namespace atshift::cli
