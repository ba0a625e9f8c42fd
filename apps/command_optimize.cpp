// atshift optimize POWERTRAIN [--shift 1-2 --speed-kmh 6] --objective min-time|min-jerk|zero-jerk
//                  [--duration S] [--intervals N] [--substeps M] --out DIR
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <cstdio>
#include <memory>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

int runOptimize(const ShiftCommandOptions& o) {
  const ShiftSolveOptions options = solveOptions(o);  // the command line first, then the files
  const Powertrain pt = loadPowertrain(o.powertrain);
  const GearTable table = pt.gearTable();
  if (o.objective != "min-time" && o.objective != "min-jerk" && o.objective != "zero-jerk")
    throw InputError("command line", 0, "--objective", "expected min-time, min-jerk or zero-jerk, got '" + o.objective + "'");
  if (o.objective == "min-jerk" && !(std::isfinite(o.duration) && o.duration > 0.0 && o.duration <= 10.0))
    throw InputError("command line", 0, "--duration", "min-jerk needs a shift duration in (0, 10] s");
  const auto cases = shiftCases(pt, table, o);
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished shifts stay written
  bool all_converged = true;
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    ShiftProblem problem = shiftProblem(pt, c, o);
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
    std::printf("%s %s (%s) at %g km/h%s%s: %s %s, duration %.5f s (sync %.5f s), jerk integral %.4g, %d iterations, %.3f s (%d attempt%s)%s%s\n",
                pt.name.c_str(), problem.label().c_str(), typeText(problem).c_str(), c.speed_kmh,
                gradeText(c.grade_percent).c_str(), pedalText(c.pedal).c_str(), toString(solution.objective),
                solution.statusName().c_str(), solution.shiftDuration(), solution.sync_time, solution.jerk_integral,
                solution.total_iterations, solution.total_solve_time, solution.attempts, solution.attempts == 1 ? "" : "s",
                definition.empty() ? "" : "; asked for zero-jerk, end of the front: ", definition.c_str());
    if (solution.not_representable || solution.in_two_stages) std::printf("  %s\n", solution.message.c_str());
    all_converged = all_converged && solution.converged();
  }
  return all_converged ? kExitOk : kExitNotConverged;
}

}  // namespace

void registerOptimize(CLI::App& app, Action& action) {
  auto o = std::make_shared<ShiftCommandOptions>();
  CLI::App* command = app.add_subcommand("optimize", "Optimal shift transient: min-time, min-jerk or zero-jerk");
  addShiftCommandOptions(command, *o);
  command->add_option("--objective", o->objective, "min-time (default), min-jerk or zero-jerk");
  command->add_option("--duration", o->duration, "shift duration for min-jerk [s]");
  command->callback([o, &action] { action = [o] { return runOptimize(*o); }; });
}

}  // namespace atshift::cli
