// atshift sweep POWERTRAIN [--shifts up|down|skip|all|1-2,4-5] [--pedal road,0,0.5,1] [--speeds K]
//              [--objectives min-time,zero-jerk] [--intervals N] [--jobs K] --out DIR
// The robustness sweep: a preset of `atshift map` (map_command.hpp). Every shift of the kinds asked
// for (default: the adjacent upshifts), for each driver demand (road load, or a pedal position),
// at K vehicle speeds spread over the range where both gears have their end points, on a level
// road, for each objective, and every cell solved from nothing (the map's --cold): what the sweep
// measures is how the solver copes with each problem on its own, not a continuation along the
// speeds. Every run ends with a status and nothing non-finite in its outputs; DIR/map.csv has one
// row per run and DIR/summary.json the table solved / not representable / infeasible / failed per
// shift and per shift type (`shifts`, `types`), beside the map's other outputs. Exit statuses as
// the map's: 0 when the sweep completed (whatever the statuses), 3 when any output was non-finite.
#include <memory>
#include <string>

#include "stage_policy_option.hpp"
#include "atshift/core/input_error.hpp"
#include "commands.hpp"
#include "grid_arguments.hpp"
#include "map_command.hpp"

namespace atshift::cli {
namespace {

struct Options {
  MapCommandOptions map;
  int speeds = 5;
};

int run(Options o) {
  if (o.speeds < 1 || o.speeds > 50) throw InputError("command line", 0, "--speeds", "expected 1..50 speeds per shift");
  o.map.speeds = std::to_string(o.speeds);
  o.map.grades = "0";
  o.map.cold = true;
  return runMap(o.map);
}

}  // namespace

void registerSweep(CLI::App& app, Action& action) {
  auto o = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "sweep", "Robustness sweep (a preset of map): every shift asked for at several speeds and demands, each cell from nothing");
  command->add_option("POWERTRAIN", o->map.powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shifts", o->map.shifts, kShiftsHelp);
  command->add_option("--pedal", o->map.pedals, kPedalHelp);
  command->add_option("--speeds", o->speeds, "vehicle speeds per shift across its reachable range (default 5)");
  command->add_option("--objectives", o->map.objectives, "min-time and/or zero-jerk, comma separated (default both)");
  command->add_option("--jobs", o->map.jobs, "worker processes (default 0: one per processor)");
  command->add_option("--intervals", o->map.intervals, "multiple-shooting intervals N (default 50)");
  command->add_option("--max-iterations", o->map.max_iterations,
                      "Ipopt iteration limit of each solve (default 3000; min T's ladder makes up to eight)");
  command->add_option("--time-budget", o->map.time_budget,
                      "solver CPU seconds per run, all its attempts together, on the solving process's clock "
                      "(waiting for the processor does not count; default 120; 0: none): a run that spends it is "
                      "reported time_limit, a failure");
  command->add_option("--end", o->map.end, "steady (default) or sync: where each shift ends (see optimize --end)");
  command->add_option("--stages", o->map.stages, kStagesHelp);
  command->add_flag("--resume", o->map.resume, "run only the runs that --out does not hold yet (as map --resume)");
  command->add_flag("--no-plots", o->map.no_plots, "write the tables only (no heat maps)");
  command->add_flag("--no-load-limits", o->map.no_load_limits, "drop the files' load limits (as map --no-load-limits)");
  command->add_option("--out", o->map.out, "output directory")->required();
  command->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace atshift::cli
