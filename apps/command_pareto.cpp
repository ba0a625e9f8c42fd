// atshift pareto POWERTRAIN [--shift 1-2 --speed-kmh 6] --points K [--actuators pressure|ideal] --out DIR
// The paper's time/jerk trade-off front (its §3): min T, the end of the front, min A between;
// under pressure control (a gearbox with actuators) the same, each point a shift of fill, torque
// and inertia phases.
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/reporting/actuated_shift_report.hpp"
#include "atshift/reporting/shift_report.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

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
    const Gearbox& box = problems[r]->powertrain().gearbox();
    const PowertrainDynamics& m = problems[r]->model();
    const std::pair<const char*, const ShiftSolution*> lines[] = {
        {"min T", &f.points.front()}, {"compromise", &f.points[f.compromise]}, {"min A", &f.points.back()}};
    for (const auto& [name, s] : lines) {
      std::string energies;
      for (int k = 0; k < m.state().s; ++k) {
        char cell[48];
        std::snprintf(cell, sizeof cell, "%s%s %.1f", k ? ", " : "", box.elements[m.slipping()[k]].name.c_str(), s->dissipated_energy[k]);
        energies += cell;
      }
      std::printf("%-12s %-11s %9.5fs %9.5fs %12.4g  %s\n", rows[r].label.c_str(), name, s->shiftDuration(), s->sync_time,
                  s->jerk_integral, energies.c_str());
    }
    const ShiftSolution& t = f.points.front();
    const ShiftSolution& c = f.points[f.compromise];
    std::printf("%-12s compromise: duration %+.2f %%, jerk %+.1f %% against min T (paper: +0.22 %%/-64.7 %% for 1-2, +4 %%/-55.9 %% for 4-5)\n",
                rows[r].label.c_str(), 100.0 * (c.shiftDuration() / t.shiftDuration() - 1.0), 100.0 * (c.jerk_integral / t.jerk_integral - 1.0));
  }
}

/// The front of one case under pressure control (docs/model.md §19): min T, the end of the front
/// (the shortest min A whose jerk integral is below --jerk-tolerance of min T's) and min A between.
/// Returns 0, or the exit status when Ctrl-C stopped it; *complete says whether every point
/// converged.
int runActuatedFront(const Powertrain& pt, const ShiftCase& c, const ShiftCommandOptions& o, std::size_t cases, std::size_t done,
                     bool* complete) {
  const ActuatedShiftSolveOptions options = actuatedSolveOptions(o);
  const ActuatedShiftProblem problem = aboutPowertrainFile(pt, [&] { return ActuatedShiftProblem(shiftProblem(pt, c, o)); });
  const ShiftProblem& shift = problem.shiftProblem();
  std::printf("%s %s (%s) at %g km/h%s%s under pressure control: trade-off front of %d points\n", pt.name.c_str(),
              shift.label().c_str(), typeText(shift).c_str(), c.speed_kmh, gradeText(c.grade_percent).c_str(),
              pedalText(c.pedal).c_str(), o.points);
  std::fflush(stdout);
  const auto progress = [](const std::string& line) {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  };
  const ActuatedTradeOffFront front =
      ActuatedShiftOptimizer(problem, options).tradeOff(o.points, solveOptions(o).jerk_tolerance_relative, progress);
  if (interruptRequested())
    return reportInterrupted("during the front of " + shift.label() + "; " + std::to_string(done) + " of " +
                             std::to_string(cases) + " fronts written under " + o.out + ", this one not");
  const std::string dir = caseDirectory(o, c, cases);
  // What an earlier front left under these names must not stand beside this one's summary.
  std::vector<std::string> stale{"summary.json", "front.csv", "front.png"};
  for (int i = 0; i < 100; ++i)
    for (const char* name : {"trajectory.csv", "last-iterate-trajectory.csv", "commands.csv", "pressures.png", "controls.png",
                             "states.png"})
      stale.push_back("point-" + std::to_string(i) + "-" + name);
  removeStaleFiles(dir, stale);
  std::vector<double> durations, jerks;
  std::vector<std::string> statuses;
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const ActuatedShiftSolution& s = front.points[i];
    const std::string stem = dir + "/point-" + std::to_string(i) + "-";
    writeActuatedTrajectoryCsv(stem + (s.converged() ? "trajectory.csv" : "last-iterate-trajectory.csv"), problem, s);
    if (s.converged()) writeActuatedCommandsCsv(stem + "commands.csv", problem, s);
    durations.push_back(s.duration);
    jerks.push_back(s.jerk_integral);
    statuses.push_back(ocp::toString(s.solver.status));
  }
  const bool whole = !front.points.empty() && front.complete;
  if (whole) writeFrontCsv(dir + "/front.csv", durations, jerks, statuses, front.compromise);
  if (whole && !o.no_plots) {
    plotFront(dir + "/front.png", dir + "/front.csv", pt.name + ", " + shift.label() + " under pressure control: time/jerk trade-off");
    const std::size_t knee = static_cast<std::size_t>(front.compromise);
    plotActuatedShift(dir + "/point-" + std::to_string(knee) + "-", problem,
                      dir + "/point-" + std::to_string(knee) + "-trajectory.csv", front.points[knee]);
  }
  writeFileAtomically(dir + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("shift").value(shift.label()).key("speed_kmh").value(c.speed_kmh).key("actuators").value("pressure");
    json.key("complete").value(whole).key("end_definition").value(front.end_definition);
    json.key("compromise").value(front.compromise).key("points").beginArray();
    for (const ActuatedShiftSolution& s : front.points) writeActuatedSummary(json, problem, s, options);
    json.endArray().endObject();
  });
  *complete = whole;
  return 0;
}

int runPareto(const ShiftCommandOptions& o) {
  const ShiftSolveOptions options = solveOptions(o);  // the command line first, then the files
  const Powertrain pt = loadShiftPowertrain(o);
  const GearTable table = pt.gearTable();
  if (o.points < 3 || o.points > 100) throw InputError("command line", 0, "--points", "expected 3..100 front points");
  const auto cases = shiftCases(pt, table, o);
  std::vector<std::unique_ptr<ShiftProblem>> problems;
  std::vector<FrontRow> rows;
  bool complete = true;
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished fronts stay written
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    if (underPressureControl(pt, *c.shift, o.actuators)) {
      bool whole = false;
      if (const int stopped = runActuatedFront(pt, c, o, cases.size(), done, &whole)) return stopped;
      complete = complete && whole;
      ++done;
      continue;
    }
    ++done;
    problems.push_back(std::make_unique<ShiftProblem>(shiftProblem(pt, c, o)));
    const ShiftProblem& problem = *problems.back();
    ShiftOptimizer optimizer(problem, options);
    std::printf("%s %s (%s) at %g km/h%s%s: trade-off front of %d points\n", pt.name.c_str(), problem.label().c_str(),
                typeText(problem).c_str(), c.speed_kmh, gradeText(c.grade_percent).c_str(), pedalText(c.pedal).c_str(), o.points);
    std::fflush(stdout);
    TradeOffFront front;
    withSubstepsChecked([&] {
      front = optimizer.tradeOff(o.points, [](const std::string& line) {
        std::printf("  %s\n", line.c_str());
        std::fflush(stdout);
      });
    });
    if (interruptRequested())
      return reportInterrupted("during the front of " + problem.label() + "; " + std::to_string(done - 1) + " of " +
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

}  // namespace

void registerPareto(CLI::App& app, Action& action) {
  auto o = std::make_shared<ShiftCommandOptions>();
  CLI::App* command = app.add_subcommand("pareto", "Time/jerk trade-off front of a shift (paper section 3)");
  addShiftCommandOptions(command, *o);
  command->add_option("--points", o->points, "front points including min T and the end (default 8)");
  command->callback([o, &action] { action = [o] { return runPareto(*o); }; });
}

}  // namespace atshift::cli
