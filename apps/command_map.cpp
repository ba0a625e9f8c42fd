// atshift map POWERTRAIN [--shifts up|down|skip|all|1-2,4-5] [--speeds K|LIST] [--pedal road,0,0.5]
//             [--grade LIST] [--objectives min-time,zero-jerk] [--jobs K] [--resume] --out DIR
// A shift map (issue 14): every shift asked for × driver demand × grade × speed, each cell
// solved for each objective. This file parses the options and prints; the map is the library's:
// the grid and its chains (maps/shift_map_grid.hpp), each chain solved from the highest speed
// down, each cell warm-started from its faster neighbour (maps/map_chain_solver.hpp), the chains
// handed out to K worker processes and, under mpirun, to the other ranks (maps/map_run.hpp, over
// mpi_runtime.hpp), each finished chain written at once to DIR/chains/chain-<index>.txt
// (maps/map_store.hpp); when every chain is done, DIR/map.csv (one row per cell and objective,
// the map's order), DIR/timings.csv and DIR/summary.json (reporting/shift_map_report.hpp). The
// table does not depend on K or on who solved which chain. --resume runs only the chains that
// DIR/chains does not hold yet (the same grid and settings, checked: maps/map_store.hpp),
// and gives the same table.
// Progress (cells done / total, rate, time left) goes to stderr.
// Exit 0 when the map is complete (whatever the cells' statuses), 3 when an output was not
// finite, 1 when a worker was lost (its chains are missing; --resume runs them), 128 + signal
// when interrupted.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>

#include "stage_policy_option.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/core/worker_processes.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/maps/map_run.hpp"
#include "atshift/maps/map_store.hpp"
#include "atshift/maps/map_summary.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/reporting/shift_map_plots.hpp"
#include "atshift/reporting/shift_map_report.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "grid_arguments.hpp"
#include "map_command.hpp"
#include "mpi_runtime.hpp"

namespace atshift::cli {
namespace {

using Options = MapCommandOptions;

/// The progress line on stderr: cells done / total, their rate, the time left at that rate. On a
/// terminal one line rewritten in place, elsewhere one line per finished chain.
class Progress {
 public:
  Progress(int total, int done) : total_(total), done_(done), resumed_(done), tty_(::isatty(2) != 0) {}
  void add(int cells) {
    done_ += cells;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = elapsed > 0.0 ? (done_ - resumed_) / elapsed : 0.0;
    char line[160];
    if (rate > 0.0)
      std::snprintf(line, sizeof line, "map: %d/%d problems, %.2f problems/s, about %.0f s left", done_, total_, rate,
                    (total_ - done_) / rate);
    else
      std::snprintf(line, sizeof line, "map: %d/%d problems", done_, total_);
    std::fprintf(stderr, tty_ ? "\r%-70s" : "%s\n", line);
    std::fflush(stderr);
  }
  void finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  int total_, done_, resumed_;
  bool tty_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// The exit status of a process stopped by SIGINT/SIGTERM (SIGINT when the signal is unknown).
int interruptedStatus() { return kExitInterruptedBase + (interruptSignal() > 0 ? interruptSignal() : SIGINT); }

/// The options that the solves read, each checked (InputError naming it).
MapSolveOptions solveOptions(const Options& o) {
  if (o.intervals < 2 || o.intervals > 5000) throw InputError("command line", 0, "--intervals", "expected 2..5000");
  if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "expected a positive count");
  if (!(std::isfinite(o.time_budget) && o.time_budget >= 0.0))
    throw InputError("command line", 0, "--time-budget", "expected seconds >= 0 (0: none)");
  if (o.end != "steady" && o.end != "sync")
    throw InputError("command line", 0, "--end", "expected steady or sync, got '" + o.end + "'");
  MapSolveOptions solve;
  solve.shift.stages = stagePolicyOption(o.stages);  // checked with the other options, before anything is written
  solve.continuation = !o.cold;
  solve.shift.intervals = o.intervals;
  solve.shift.ipopt.max_iterations = o.max_iterations;
  solve.shift.time_budget = o.time_budget;
  solve.shift.end = o.end == "sync" ? ShiftEnd::Sync : ShiftEnd::Steady;
  solve.shift.ipopt.stop_requested = [] { return interruptRequested(); };
  return solve;
}

/// The grid's objectives, speeds, demands and grades (the shifts need the powertrain).
ShiftMapRequest gridRequest(const Options& o) {
  ShiftMapRequest request;
  request.objectives.clear();
  for (const std::string& name : splitList(o.objectives)) {
    const std::optional<MapObjective> objective = parseMapObjective(name);
    if (!objective)
      throw InputError("command line", 0, "--objectives", "expected min-time and/or zero-jerk, got '" + name + "'");
    request.objectives.push_back(*objective);
  }
  if (request.objectives.empty()) throw InputError("command line", 0, "--objectives", "expected at least one objective");
  // --speeds: a whole number alone is a count across each chain's reachable range; anything
  // else a list of speeds [km/h] ("20.0" is one speed, "20" twenty speeds).
  const std::vector<std::string> speed_items = splitList(o.speeds);
  if (speed_items.size() == 1 && speed_items[0].find_first_not_of("0123456789") == std::string::npos) {
    request.speed_count = std::atoi(speed_items[0].c_str());
    if (request.speed_count < 1 || request.speed_count > kMaxSpeedsPerChain || speed_items[0].size() > 4)
      throw InputError("command line", 0, "--speeds",
                       "expected a count of 1.." + std::to_string(kMaxSpeedsPerChain) + " or speeds in km/h, got '" +
                           o.speeds + "'");
  } else {
    request.speeds = parseNumbers(o.speeds, "--speeds", kVehicleSpeedKmh);
  }
  request.pedals = parsePedals(o.pedals, "--pedal");
  request.grades = parseNumbers(o.grades, "--grade", kGradePercent);
  return request;
}

/// The chains of the request, a bad grid value an InputError naming its option.
std::vector<MapChain> gridChains(const Powertrain& pt, const ShiftMapRequest& request) {
  try {
    return mapChains(pt, request);
  } catch (const std::invalid_argument& e) {  // "item: what", the CLI's checks above come first
    const std::string what = e.what();
    const auto colon = what.find(": ");
    throw InputError("command line", 0, "--" + what.substr(0, colon), colon == std::string::npos ? what : what.substr(colon + 2));
  }
}

/// `call()`, with the store's refusal said as the option that asked for it (--out, --resume).
template <class Call>
decltype(auto) aboutOutputOptions(Call&& call) {
  try {
    return std::forward<Call>(call)();
  } catch (const MapStoreError& e) {
    throw InputError("command line", 0, e.about() == MapStoreError::About::Resume ? "--resume" : "--out", e.what());
  }
}

void printTallies(const MapTallies& tallies, const char* what) {
  std::printf("\n| %s | solved | not representable | infeasible | failed |\n|---|---:|---:|---:|---:|\n", what);
  for (const std::string& k : tallies.keys()) {
    const MapStatusTally& t = tallies.at(k);
    std::printf("| %s | %d | %d | %d | %d |\n", k.c_str(), t.solved, t.not_representable, t.infeasible, t.failed);
  }
}

void printSummary(const Options& o, std::size_t chains, int rows, const MapSummary& s, std::size_t pictures) {
  std::printf("map: %zu chains, %d rows in %s/map.csv", chains, rows, o.out.c_str());
  for (const auto& [status, count] : s.statuses) std::printf(", %s %d", toString(status), count);
  std::printf("\nmin T iterations: median %g, p95 %g", median(s.min_time_iterations),
              nearestRankQuantile(s.min_time_iterations, 0.95));
  if (o.cold) std::printf(", every cell from nothing (--cold)\n");
  else std::printf("; warm-started median %g (%zu cells), cold median %g (%zu cells)\n", median(s.warm_iterations),
                   s.warm_iterations.size(), median(s.cold_iterations), s.cold_iterations.size());
  std::printf("worst negative dissipation of a replayed solution: %.2e of the element's dissipated energy\n",
              s.worst_negative_dissipation_fraction);
  printTallies(s.by_shift, "shift");
  printTallies(s.by_type, "type");
  if (pictures > 0) std::printf("\n%zu heat maps: %s/plots/index.html\n", pictures, o.out.c_str());
}

/// Rank 0, or the only process: the output directory, the chains handed out, the tables.
int keepBooks(const Options& o, const Powertrain& pt, const std::vector<MapChain>& chains, const ShiftMapRequest& request,
              const std::string& grid, const MapChainWork& work, MpiRuntime* mpi) {
  MapStore store = aboutOutputOptions([&] { return MapStore(o.out, pt, chains, request.objectives.size()); });
  if (aboutOutputOptions([&] { return store.begin(grid, o.resume); }) == MapStore::Start::NewMapWhereNothingToResume)
    std::fprintf(stderr, "map: nothing to resume in %s: a new map\n", o.out.c_str());
  const std::vector<int> todo = store.missingChains();
  MapHandOut how;
  how.workers = mapWorkerProcesses(o.jobs, todo.size(), mpi != nullptr);
  how.ranks = mpi;
  how.grid_digest = mapDigest(grid);
  const int solvers = how.workers + (mpi ? mpi->size() - 1 : 0);
  std::fprintf(stderr, "map: %zu chains, %d problems (%d already done), %d worker%s%s\n", chains.size(), store.rows(),
               store.rowsKept(), solvers, solvers == 1 ? "" : "s",
               mpi ? (" (" + std::to_string(mpi->size()) + " MPI ranks)").c_str() : "");
  Progress progress(store.rows(), store.rowsKept());
  MapRunResult run;
  try {
    run = runMapChains(store, todo, how, work, [&](int rows) { progress.add(rows); });
  } catch (const WorkerError& e) {
    // A worker's exception comes back as its message: the line the command would print itself.
    progress.finish();
    if (e.input_error) {
      std::fprintf(stderr, "%s\n", e.what());
      return kExitInvalidInput;
    }
    std::fprintf(stderr, "atshift: internal error: %s\n", e.what());
    return kExitInternal;
  }
  progress.finish();
  if (!run.rank_error.empty()) {
    std::fprintf(stderr, "%s\n", run.rank_error.c_str());
    return kExitInvalidInput;
  }
  const int finished = store.chainsKept();
  if (interruptRequested())
    return reportInterrupted("after " + std::to_string(finished) + " of " + std::to_string(chains.size()) +
                             " chains, which are in " + store.chainsDirectory() + "; --resume runs the rest");
  if (!run.lost.empty() || finished < static_cast<int>(chains.size())) {
    const std::string why = run.lost.empty() ? "a rank stopped before it returned it"
                                             : run.lost[0].reason + ", chain " + std::to_string(run.lost[0].task);
    std::fprintf(stderr, "atshift: map: %zu of %zu chains missing (%s); the other %d are in %s, --resume runs the rest\n",
                 chains.size() - static_cast<std::size_t>(finished), chains.size(), why.c_str(), finished,
                 store.chainsDirectory().c_str());
    return kExitInternal;
  }
  // Every chain is done: the tables, the summary and the pictures, from the records in the map's order.
  writeMapTables(o.out, pt, store.records());
  const MapSummary summary = summarizeMap(pt, chains, store.records());
  writeMapSummary(o.out + "/summary.json", pt, chains, store.rows(), summary,
                  {solvers, mpi ? mpi->size() : 0, static_cast<int>(todo.size()), progress.elapsed()});
  const std::size_t pictures = o.no_plots ? 0 : writeShiftMapPlots(mapPlotCells(pt, chains, store.records()), o.out).size();
  printSummary(o, chains.size(), store.rows(), summary, pictures);
  return summary.all_outputs_finite ? kExitOk : kExitNotConverged;
}

}  // namespace

int runMap(const Options& o) {
  // Two pipes a worker: 256 stay well inside the usual limit of 1024 open files.
  if (o.jobs < 0 || o.jobs > 256) throw InputError("command line", 0, "--jobs", "expected 1..256 workers (0: one per processor)");
  const MapSolveOptions solve = solveOptions(o);
  ShiftMapRequest request = gridRequest(o);
  const Powertrain pt = o.no_load_limits ? withoutLoadLimits(loadPowertrain(o.powertrain)) : loadPowertrain(o.powertrain);
  const GearTable table = pt.gearTable();
  for (const Shift* s : selectShifts(pt, table, o.shifts, "--shifts")) request.shifts.push_back(*s);
  const std::vector<MapChain> chains = gridChains(pt, request);
  const std::string grid = mapFingerprint(pt, chains, request.objectives, solve, !o.no_load_limits);
  aboutPowertrainFile(pt, [&] { poseEachMapShift(pt, chains); });

  // Under mpirun or srun every rank gets here with the same chains (the grid is a function of
  // the command line and the files); rank 0 keeps the books, the others solve what it sends.
  std::unique_ptr<MpiRuntime> mpi;
  if (const std::string unjoined = MpiRuntime::unjoinedTasks(); !unjoined.empty())
    throw InputError("command line", 0, "srun", unjoined);
  if (MpiRuntime::launched()) {
    try {
      mpi = MpiRuntime::start();
    } catch (const std::runtime_error& e) {
      throw InputError("command line", 0, "mpirun", e.what());
    }
    if (mpi->size() < 2) throw InputError("command line", 0, "mpirun", "launched as several tasks, but MPI sees one rank");
  }
  const InterruptScope interrupts;
  const MapChainWork work = [&](int index) {
    return aboutPowertrainFile(
        pt, [&] { return solveMapChainRecord(pt, chains[static_cast<std::size_t>(index)], request.objectives, solve); });
  };
  if (mpi && mpi->rank() > 0) {
    switch (serveMapChains(*mpi, work, mapDigest(grid))) {
      case MapRankEnd::Finished: return kExitOk;
      case MapRankEnd::Failed: return kExitInvalidInput;
      case MapRankEnd::Interrupted: return interruptedStatus();
    }
  }
  if (!mpi) return keepBooks(o, pt, chains, request, grid, work, nullptr);
  // Rank 0: whatever stops it early (bad input, a full disk) must not leave the other ranks
  // waiting for chains, and MPI_Finalize would wait for them: it says why and ends the job.
  try {
    return keepBooks(o, pt, chains, request, grid, work, mpi.get());
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    mpi->abort(kExitInvalidInput);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "atshift: internal error: %s\n", e.what());
    mpi->abort(kExitInternal);
  }
}

void registerMap(CLI::App& app, Action& action) {
  auto o = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("map", "Shift map: every shift x demand x grade x speed, in parallel, resumable");
  command->add_option("POWERTRAIN", o->powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shifts", o->shifts, kShiftsHelp);
  command->add_option("--speeds", o->speeds,
                      "a count (default 5) of speeds across each chain's reachable range, or speeds in km/h, comma "
                      "separated (a single speed with a decimal point: 20.0)");
  command->add_option("--pedal", o->pedals, kPedalHelp);
  command->add_option("--grade", o->grades, "road grades [%], comma separated, positive uphill (default 0)");
  command->add_option("--objectives", o->objectives, "min-time and/or zero-jerk (the end of the front), comma separated (default both)");
  command->add_option("--jobs", o->jobs, "worker processes (default 0: one per processor)");
  command->add_option("--intervals", o->intervals, "multiple-shooting intervals N (default 50)");
  command->add_option("--max-iterations", o->max_iterations, "Ipopt iteration limit of each solve (default 3000)");
  command->add_option("--time-budget", o->time_budget,
                      "solver CPU seconds per cell and objective, all attempts together (default 120; 0: none)");
  command->add_option("--end", o->end, "steady (default) or sync: where each shift ends (see optimize --end)");
  command->add_option("--stages", o->stages, kStagesHelp);
  command->add_flag("--resume", o->resume,
                    "run only the chains that --out does not hold yet (same grid, settings and files; a new map "
                    "where --out holds none)");
  command->add_flag("--no-plots", o->no_plots, "write the tables only (no heat maps)");
  command->add_flag("--cold", o->cold, "solve every cell from nothing (no continuation along the speeds)");
  command->add_flag("--no-load-limits", o->no_load_limits,
                    "drop the files' load limits (driveline.shaft_torque_limit, gearsets' tooth_force_limit): the "
                    "paper's unconstrained problem");
  command->add_option("--out", o->out, "output directory")->required();
  command->callback([o, &action] { action = [o] { return runMap(*o); }; });
}

}  // namespace atshift::cli
