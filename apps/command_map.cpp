// atshift map POWERTRAIN [--shifts up|down|skip|all|1-2,4-5] [--speeds K|LIST] [--pedal road,0,0.5]
//             [--grade LIST] [--objectives min-time,zero-jerk] [--jobs K] [--resume] --out DIR
// A shift map (issue 14): every shift asked for × driver demand × grade × speed, each cell
// solved for each objective. The chains (one shift, demand and grade over the speeds, solved from
// the highest speed down, each cell warm-started from its faster neighbour:
// lib/atshift/maps/map_chain_solver.hpp) run in K worker
// processes (core/worker_processes.hpp), handed out as workers become free. Each finished chain
// is written at once to DIR/chains/chain-<index>.txt; when every chain is done, DIR/map.csv (one
// row per cell and objective, the map's order), DIR/timings.csv and DIR/summary.json. The table
// does not depend on K or on who solved which chain. --resume runs only the chains that DIR/chains
// does not hold yet (the same grid and settings, checked), and gives the same table.
// Progress (cells done / total, rate, time left) goes to stderr.
// Exit 0 when the map is complete (whatever the cells' statuses), 3 when an output was not
// finite, 1 when a worker was lost (its chains are missing; --resume runs them), 128 + signal
// when interrupted.
#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "stage_policy_option.hpp"
#include "atshift/core/domain_error.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/core/worker_processes.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/reporting/shift_map_plots.hpp"
#include "commands.hpp"
#include "grid_arguments.hpp"
#include "map_command.hpp"
#include "mpi_runtime.hpp"

namespace atshift::cli {
namespace {

using Options = MapCommandOptions;

/// 64-bit FNV-1a of `text`, in hexadecimal: the fingerprint's record of the input files, and the
/// digest of the grid that the ranks compare.
std::string digestOf(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// digestOf a file's bytes, so that --resume refuses a map whose inputs have changed.
std::string fileDigest(const std::string& path) {
  if (!std::ifstream(path, std::ios::binary)) throw InputError(path, 0, "", "cannot read the file for the map's fingerprint");
  return digestOf(readFile(path));
}

/// What the table depends on, one item a line: the inputs' digests, the settings and every chain.
/// --resume compares it, as text, with the one the map started with.
std::string fingerprint(const Powertrain& pt, const std::vector<MapChain>& chains, const ShiftMapRequest& request,
                        const Options& o) {
  std::ostringstream f;
  f << "atshift-map-grid 3\npowertrain " << fileDigest(pt.source_file) << "\ngearbox " << fileDigest(pt.gearbox_file)
    << "\nintervals " << o.intervals << "\nmax_iterations " << o.max_iterations << "\ntime_budget "
    << JsonWriter::number(o.time_budget) << "\nend " << o.end << "\nstages " << o.stages << "\ncontinuation " << (o.cold ? "off" : "on")
    << "\nload_limits " << (o.no_load_limits ? "off" : "on")
    << "\nobjectives";
  for (MapObjective m : request.objectives) f << ' ' << toString(m);
  f << '\n';
  for (const MapChain& c : chains) {
    f << "chain " << c.index << ' ' << shiftLabel(pt, c.shift) << ' ' << demandLabel(c.pedal) << ' '
      << JsonWriter::number(c.grade_percent);
    for (double v : c.speeds) f << ' ' << JsonWriter::number(v);
    f << '\n';
  }
  return f.str();
}

std::string chainFile(const std::string& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "/chain-%05d.txt", index);
  return dir + name;
}

/// Removes what an earlier map left in `out` (its chain records and tables), so that nothing of
/// it can pass for this run's.
void removeEarlierResults(const std::string& out, const std::string& chains_dir) {
  if (DIR* d = ::opendir(chains_dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("chain-", 0) == 0 || name == "grid.txt" || name.find(".partial-") != std::string::npos)
        std::remove((chains_dir + "/" + name).c_str());
    }
    ::closedir(d);
  }
  for (const char* name : {"map.csv", "timings.csv", "summary.json"}) std::remove((out + "/" + name).c_str());
  std::filesystem::remove_all(out + "/plots");
}

int problemsOf(const MapChain& c, std::size_t objectives) {
  return c.speeds.empty() ? 1 : static_cast<int>(c.speeds.size() * objectives);
}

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

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The p-quantile by the nearest rank.
double quantile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

/// The fields of a map.csv row, split at the commas outside double quotes (csvText quotes a
/// text field that holds a comma); a quoted field keeps its quotes.
std::vector<std::string> fields(const std::string& row) {
  std::vector<std::string> out;
  std::string item;
  bool quoted = false;
  for (char c : row) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      out.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  out.push_back(item);
  return out;
}

// The messages between rank 0 and the others (MPI tags).
constexpr int kTagReady = 1;   ///< rank r -> 0: free for a chain
constexpr int kTagTask = 2;    ///< 0 -> r: the chain's index, or -1: nothing more
constexpr int kTagResult = 3;  ///< r -> 0: "<index>\n<record>" (an empty record: interrupted)
constexpr int kTagError = 4;   ///< r -> 0: an exception's message; r has stopped
constexpr int kTagDone = 5;    ///< r -> 0: r has stopped (interrupted)

/// A rank other than 0: asks rank 0 for chains and solves them until told there are no more.
int serveRank(MpiRuntime& mpi, const std::function<std::string(int)>& solve_chain, const std::string& grid_digest) {
  for (;;) {
    mpi.send(0, kTagReady, grid_digest);
    std::string task;
    if (!mpi.await(0, kTagTask, task, [] { return interruptRequested(); })) break;
    const int index = std::atoi(task.c_str());
    if (index < 0) return kExitOk;
    std::string record;
    try {
      record = solve_chain(index);
    } catch (const std::exception& e) {
      mpi.send(0, kTagError, e.what());
      return kExitInvalidInput;
    }
    mpi.send(0, kTagResult, std::to_string(index) + "\n" + record);
    if (record.empty()) break;  // interrupted
  }
  mpi.send(0, kTagDone, "");
  return kExitInterruptedBase + (interruptSignal() > 0 ? interruptSignal() : SIGINT);
}

int keepBooks(const Options& o, const Powertrain& pt, const std::vector<MapChain>& chains,
              const ShiftMapRequest& request, const std::string& grid,
              const std::function<std::string(int)>& solveChain, MpiRuntime* mpi);

}  // namespace

int runMap(const Options& o) {
  // Two pipes a worker: 256 stay well inside the usual limit of 1024 open files.
  if (o.jobs < 0 || o.jobs > 256) throw InputError("command line", 0, "--jobs", "expected 1..256 workers (0: one per processor)");
  if (o.intervals < 2 || o.intervals > 5000) throw InputError("command line", 0, "--intervals", "expected 2..5000");
  if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "expected a positive count");
  if (!(std::isfinite(o.time_budget) && o.time_budget >= 0.0))
    throw InputError("command line", 0, "--time-budget", "expected seconds >= 0 (0: none)");
  if (o.end != "steady" && o.end != "sync")
    throw InputError("command line", 0, "--end", "expected steady or sync, got '" + o.end + "'");
  stagePolicyOption(o.stages);  // checked with the other options, before anything is written
  ShiftMapRequest request;
  request.objectives.clear();
  for (const std::string& name : splitList(o.objectives)) {
    if (name == "min-time") request.objectives.push_back(MapObjective::MinTime);
    else if (name == "zero-jerk") request.objectives.push_back(MapObjective::ZeroJerk);
    else throw InputError("command line", 0, "--objectives", "expected min-time and/or zero-jerk, got '" + name + "'");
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
  const Powertrain pt = o.no_load_limits ? withoutLoadLimits(loadPowertrain(o.powertrain)) : loadPowertrain(o.powertrain);
  const GearTable table = pt.gearTable();
  for (const Shift* s : selectShifts(pt, table, o.shifts, "--shifts")) request.shifts.push_back(*s);
  std::vector<MapChain> chains;
  try {
    chains = mapChains(pt, request);
  } catch (const std::invalid_argument& e) {  // "item: what", the CLI's checks above come first
    const std::string what = e.what();
    const auto colon = what.find(": ");
    throw InputError("command line", 0, "--" + what.substr(0, colon), colon == std::string::npos ? what : what.substr(colon + 2));
  }
  const std::string grid = fingerprint(pt, chains, request, o);
  // A shift the model cannot make at any speed (an element of it that cannot slip) is bad input
  // found now, not when its chain comes up hours later: one problem per shift is posed here.
  std::set<std::pair<int, int>> posed;  // (from, to) of the shifts posed once
  for (const MapChain& c : chains) {
    if (c.speeds.empty() || posed.count({c.shift.from, c.shift.to})) continue;
    try {
      ShiftProblem(pt, c.shift, c.speeds.back(), c.grade_percent, c.pedal);
      posed.insert({c.shift.from, c.shift.to});
    } catch (const NoSteadyOperatingPoint&) {
      // a cell without end points (a status in its row): the shift is posed at another chain's
    } catch (const LoadLimitBelowEnd&) {
      // a cell whose own end exceeds a load limit (a status in its row, load_limit_below_end)
    } catch (const DomainError& e) {
      throw InputError(pt.source_file, 0, e.item(), e.detail());
    }
  }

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
  MapSolveOptions solve;
  solve.continuation = !o.cold;
  solve.shift.intervals = o.intervals;
  solve.shift.ipopt.max_iterations = o.max_iterations;
  solve.shift.time_budget = o.time_budget;
  solve.shift.end = o.end == "sync" ? ShiftEnd::Sync : ShiftEnd::Steady;
  solve.shift.stages = stagePolicyOption(o.stages);
  solve.shift.ipopt.stop_requested = [] { return interruptRequested(); };

  // A chain's record as a worker returns it: "" when the chain was interrupted (not a result).
  auto solveChain = [&](int index) -> std::string {
    const MapChain& chain = chains[static_cast<std::size_t>(index)];
    MapChainResult result;
    try {
      result = solveMapChain(pt, chain, request.objectives, solve);
    } catch (const DomainError& e) {  // a shift the model cannot make at any speed
      throw InputError(pt.source_file, 0, e.item(), e.detail());
    }
    return result.interrupted ? std::string() : encodeChainRecord(pt, chain, result);
  };
  if (mpi && mpi->rank() > 0) return serveRank(*mpi, solveChain, digestOf(grid));
  if (!mpi) return keepBooks(o, pt, chains, request, grid, solveChain, nullptr);
  // Rank 0: whatever stops it early (bad input, a full disk) must not leave the other ranks
  // waiting for chains, and MPI_Finalize would wait for them: it says why and ends the job.
  try {
    return keepBooks(o, pt, chains, request, grid, solveChain, mpi.get());
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    mpi->abort(kExitInvalidInput);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "atshift: internal error: %s\n", e.what());
    mpi->abort(kExitInternal);
  }
}

namespace {

/// The solved / not representable / infeasible / failed counts of a group of rows.
struct StatusTally {
  int solved = 0, not_representable = 0, infeasible = 0, failed = 0;
  void count(const std::string& status) {
    switch (statusGroup(status)) {
      case StatusGroup::Solved: ++solved; break;
      case StatusGroup::NotRepresentable: ++not_representable; break;
      case StatusGroup::Infeasible: ++infeasible; break;
      case StatusGroup::Failed: ++failed; break;
    }
  }
};

/// Tallies by a key, in the order the keys first appear.
struct Tallies {
  std::vector<std::string> order;
  std::map<std::string, StatusTally> by_key;
  void count(const std::string& key, const std::string& status) {
    if (!by_key.count(key)) order.push_back(key);
    by_key[key].count(status);
  }
  void write(JsonWriter& json, const char* key_name) const {
    json.beginArray();
    for (const std::string& k : order) {
      const StatusTally& t = by_key.at(k);
      json.beginObject().key(key_name).value(k).key("solved").value(t.solved).key("not_representable")
          .value(t.not_representable).key("infeasible").value(t.infeasible).key("failed").value(t.failed).endObject();
    }
    json.endArray();
  }
  void print(const char* what) const {
    std::printf("\n| %s | solved | not representable | infeasible | failed |\n|---|---:|---:|---:|---:|\n", what);
    for (const std::string& k : order) {
      const StatusTally& t = by_key.at(k);
      std::printf("| %s | %d | %d | %d | %d |\n", k.c_str(), t.solved, t.not_representable, t.infeasible, t.failed);
    }
  }
};

/// Rank 0, or the only process: the output directory, the records, the workers, the tables.
int keepBooks(const Options& o, const Powertrain& pt, const std::vector<MapChain>& chains,
              const ShiftMapRequest& request, const std::string& grid,
              const std::function<std::string(int)>& solveChain, MpiRuntime* mpi) {
  if (::mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + o.out + "'");
  const std::string chains_dir = o.out + "/chains";
  if (::mkdir(chains_dir.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + chains_dir + "'");
  // One map at a time in a directory (two runs, or the tasks of a launch that MPI did not join).
  // The descriptor stays open, and the lock held, to the end of the process.
  const int lock = ::open((chains_dir + "/.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX | LOCK_NB) != 0)
    throw InputError("command line", 0, "--out", "another map is writing to '" + o.out + "' (chains/.lock is held)");
  std::vector<std::optional<MapChainRecord>> records(chains.size());
  // A directory is a map's when it has chains/grid.txt: only then is anything in it removed or
  // resumed (a --out that names some other directory loses nothing but the files written here).
  const std::string grid_path = chains_dir + "/grid.txt";
  const bool has_grid = std::filesystem::exists(grid_path);
  const std::string earlier = has_grid ? readFile(grid_path) : std::string();
  if (has_grid && earlier.empty()) throw InputError(grid_path, 0, "", "cannot read the map's grid (or it is empty)");
  if (o.resume && has_grid) {
    if (earlier != grid)
      throw InputError("command line", 0, "--resume",
                       "'" + o.out + "' holds a map of another grid, settings or input files; run without --resume to start it afresh");
    for (const MapChain& c : chains) {
      std::optional<MapChainRecord> r = decodeChainRecord(readFile(chainFile(chains_dir, c.index)));
      if (r && r->chain == c.index && static_cast<int>(r->rows.size()) == problemsOf(c, request.objectives.size()))
        records[static_cast<std::size_t>(c.index)] = std::move(r);
    }
    for (const char* name : {"map.csv", "timings.csv", "summary.json"}) std::remove((o.out + "/" + name).c_str());
    std::filesystem::remove_all(o.out + "/plots");
  } else {
    if (o.resume) {
      // --resume where there is no map yet starts one (a batch job's script can always resume),
      // unless chain records without their grid say that something is wrong.
      for (const auto& e : std::filesystem::directory_iterator(chains_dir))
        if (e.path().filename().string().rfind("chain-", 0) == 0)
          throw InputError("command line", 0, "--resume", "'" + chains_dir + "' holds chain records but no grid.txt");
      std::fprintf(stderr, "map: nothing to resume in %s: a new map\n", o.out.c_str());
    }
    if (has_grid) removeEarlierResults(o.out, chains_dir);
    writeFileAtomically(grid_path, grid);
  }

  std::vector<int> todo;
  int total_problems = 0, done_problems = 0;
  for (const MapChain& c : chains) {
    total_problems += problemsOf(c, request.objectives.size());
    if (records[static_cast<std::size_t>(c.index)]) done_problems += problemsOf(c, request.objectives.size());
    else todo.push_back(c.index);
  }
  // Under MPI, rank 0 runs --jobs local workers (default 1) beside the other ranks, one each.
  const int jobs = mpi ? std::max(1, o.jobs)
                       : std::max(1, std::min(o.jobs > 0 ? o.jobs : availableProcessors(), static_cast<int>(todo.size())));
  const int solvers = jobs + (mpi ? mpi->size() - 1 : 0);
  std::fprintf(stderr, "map: %zu chains, %d problems (%d already done), %d worker%s%s\n", chains.size(), total_problems,
               done_problems, solvers, solvers == 1 ? "" : "s",
               mpi ? (" (" + std::to_string(mpi->size()) + " MPI ranks)").c_str() : "");
  Progress progress(total_problems, done_problems);

  auto record = [&](int index, const std::string& text) {
    if (text.empty()) return;  // interrupted: not a result (missing at the end unless the map stops)
    std::optional<MapChainRecord> r = decodeChainRecord(text);
    if (!r || r->chain != index ||
        static_cast<int>(r->rows.size()) != problemsOf(chains[static_cast<std::size_t>(index)], request.objectives.size()))
      throw std::runtime_error("map: a worker returned a malformed record for chain " + std::to_string(index));
    writeFileAtomically(chainFile(chains_dir, index), text);
    progress.add(static_cast<int>(r->rows.size()));
    records[static_cast<std::size_t>(index)] = std::move(r);
  };
  std::vector<LostTask> lost;
  std::string remote_error;  // the first error a rank reported
  std::size_t next = 0;
  auto nextTask = [&] { return next < todo.size() && !interruptRequested() && remote_error.empty() ? todo[next++] : -1; };
  // The other ranks, while they may still send: each asks for a chain when it is free.
  std::vector<bool> active(mpi ? static_cast<std::size_t>(mpi->size()) : 0, true);
  const std::string grid_digest = digestOf(grid);  // what every rank's request must carry
  if (!active.empty()) active[0] = false;
  auto service = [&] {
    int from = 0, tag = 0;
    while (mpi && mpi->poll(from, tag)) {
      const std::string message = mpi->receive(from, tag);
      if (tag == kTagReady) {
        if (message != grid_digest && remote_error.empty())
          remote_error = "map: rank " + std::to_string(from) +
                         " built another grid than rank 0's (other files on its node, or another command line)";
        const int task = nextTask();
        mpi->send(from, kTagTask, std::to_string(task));
        if (task < 0) active[static_cast<std::size_t>(from)] = false;
      } else if (tag == kTagResult) {
        const std::size_t newline = message.find('\n');
        record(std::atoi(message.substr(0, newline).c_str()), message.substr(newline + 1));
      } else if (tag == kTagError) {
        if (remote_error.empty()) remote_error = message;
        active[static_cast<std::size_t>(from)] = false;
      } else if (tag == kTagDone) {
        active[static_cast<std::size_t>(from)] = false;
      }
    }
  };
  auto anyActive = [&] { return std::find(active.begin(), active.end(), true) != active.end(); };
  if (jobs == 1 && !mpi) {
    for (; next < todo.size() && !interruptRequested(); ++next) record(todo[next], solveChain(todo[next]));
  } else {
    WorkerPoolCallbacks callbacks;
    callbacks.next = nextTask;
    // A worker that was interrupted on its own (a signal to its pid) ends after saying so: its
    // chain is then lost, reported, and not handed to it again.
    callbacks.work = [&](int index) {
      std::string r = solveChain(index);
      if (r.empty()) {
        std::fflush(nullptr);
        ::_exit(kExitInterruptedBase + (interruptSignal() > 0 ? interruptSignal() : SIGTERM));
      }
      return r;
    };
    callbacks.done = record;
    callbacks.stop_requested = [] { return interruptRequested(); };
    callbacks.service = service;
    if (mpi) callbacks.poll_milliseconds = 2;  // the ranks' messages wait no longer than that
    try {
      lost = runInWorkerProcesses(jobs, callbacks);
      while (anyActive()) {
        service();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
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
  }
  if (!remote_error.empty()) {
    progress.finish();
    std::fprintf(stderr, "%s\n", remote_error.c_str());
    return kExitInvalidInput;
  }
  progress.finish();
  int finished = 0;
  for (const auto& r : records) finished += r ? 1 : 0;
  if (interruptRequested())
    return reportInterrupted("after " + std::to_string(finished) + " of " + std::to_string(chains.size()) +
                             " chains, which are in " + chains_dir + "; --resume runs the rest");
  if (!lost.empty() || finished < static_cast<int>(chains.size())) {
    const std::string why = lost.empty() ? "a rank stopped before it returned it"
                                         : lost[0].reason + ", chain " + std::to_string(lost[0].task);
    std::fprintf(stderr, "atshift: map: %zu of %zu chains missing (%s); the other %d are in %s, --resume runs the rest\n",
                 chains.size() - static_cast<std::size_t>(finished), chains.size(), why.c_str(), finished, chains_dir.c_str());
    return kExitInternal;
  }

  // Every chain is done: the tables, from the records in the map's order.
  const std::string header = mapTableHeader(pt);
  const std::vector<std::string> columns = fields(header);
  auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  writeFileAtomically(o.out + "/map.csv", [&](std::ostream& out) {
    out << header << '\n';
    for (const auto& r : records)
      for (const std::string& row : r->rows) out << row << '\n';
  });
  writeFileAtomically(o.out + "/timings.csv", [&](std::ostream& out) {
    out << mapTimingHeader() << '\n';
    for (const auto& r : records)
      for (const std::string& row : r->timings) out << row << '\n';
  });
  // The summary: statuses, the continuation's iterations (warm against cold min T) and the spread
  // of min T's iterations over the map.
  std::map<std::string, int> statuses;
  // Per shift (and demand and grade where they vary) and per shift type: the robustness
  // sweep's table (README "Robustness").
  Tallies by_shift, by_type;
  std::vector<double> warm, cold, min_time;
  bool finite = true;
  double cpu = 0.0;
  const std::size_t c_status = column("status"), c_objective = column("objective"), c_start = column("start"),
                    c_iterations = column("iterations"), c_finite = column("finite"), c_shift = column("shift"),
                    c_type = column("type"), c_pedal = column("pedal"), c_grade = column("grade_percent"),
                    c_negative = column("negative_dissipation_fraction");
  double worst_negative = 0.0;  // over the solved rows: the replay's check that friction never motors
  for (const auto& r : records) {
    for (const std::string& row : r->rows) {
      const std::vector<std::string> f = fields(row);
      ++statuses[f[c_status]];
      const double grade = std::atof(f[c_grade].c_str());
      by_shift.count(f[c_shift] + (f[c_pedal] == "road" ? "" : " pedal " + f[c_pedal]) +
                         (grade == 0.0 ? "" : " grade " + f[c_grade] + " %"),
                     f[c_status]);
      by_type.count(f[c_type], f[c_status]);
      finite = finite && f[c_finite] == "yes";
      const double negative = f[c_negative].empty() ? NAN : std::atof(f[c_negative].c_str());
      if (statusGroup(f[c_status]) == StatusGroup::Solved && std::isfinite(negative))
        worst_negative = std::max(worst_negative, negative);
      if (f[c_objective] != "min-time" || f[c_status] != "optimal") continue;
      const double its = std::atof(f[c_iterations].c_str());
      min_time.push_back(its);
      (f[c_start] == "warm" ? warm : cold).push_back(its);
    }
    for (const std::string& row : r->timings) cpu += std::atof(fields(row).back().c_str());
  }
  writeFileAtomically(o.out + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("powertrain").value(pt.name).key("chains").value(static_cast<int>(chains.size()));
    json.key("problems").value(total_problems).key("all_outputs_finite").value(finite);
    json.key("worst_negative_dissipation_fraction").value(worst_negative);
    json.key("statuses").beginObject();
    for (const auto& [name, count] : statuses) json.key(name).value(count);
    json.endObject();
    json.key("shifts");
    by_shift.write(json, "shift");
    json.key("types");
    by_type.write(json, "type");
    json.key("min_time_iterations").beginObject().key("median").value(median(min_time));
    json.key("p95").value(quantile(min_time, 0.95)).key("warm_median").value(median(warm));
    json.key("warm_cells").value(static_cast<int>(warm.size())).key("cold_median").value(median(cold));
    json.key("cold_cells").value(static_cast<int>(cold.size())).endObject();
    json.key("solver_cpu_time_s").value(cpu).key("this_run").beginObject().key("workers").value(solvers);
    if (mpi) json.key("mpi_ranks").value(mpi->size());
    json.key("chains_solved").value(static_cast<int>(todo.size())).key("wall_time_s").value(progress.elapsed());
    json.endObject().endObject();
  });
  // The pictures: per shift, demand and objective, from the same rows.
  std::size_t pictures = 0;
  if (!o.no_plots) {
    std::vector<std::size_t> energy_columns;
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k].rfind("energy_J_", 0) == 0) energy_columns.push_back(k);
    std::vector<MapPlotCell> cells;
    for (const auto& r : records)
      for (const std::string& row : r->rows) {
        const std::vector<std::string> f = fields(row);
        MapPlotCell c;
        c.shift = f[column("shift")];
        c.demand = f[column("pedal")];
        c.objective = f[c_objective];
        c.status = f[c_status];
        c.grade_percent = std::atof(f[column("grade_percent")].c_str());
        c.speed_kmh = std::atof(f[column("speed_kmh")].c_str());
        c.duration = std::atof(f[column("duration_s")].c_str());
        c.jerk_integral = std::atof(f[column("jerk_integral")].c_str());
        for (std::size_t k : energy_columns) c.energy += f[k].empty() ? 0.0 : std::atof(f[k].c_str());
        c.peak_shaft_torque = std::atof(f[column("peak_shaft_torque_Nm")].c_str());
        cells.push_back(c);
      }
    pictures = writeShiftMapPlots(cells, o.out).size();
  }
  std::printf("map: %zu chains, %d rows in %s/map.csv", chains.size(), total_problems, o.out.c_str());
  for (const auto& [name, count] : statuses) std::printf(", %s %d", name.c_str(), count);
  std::printf("\nmin T iterations: median %g, p95 %g", median(min_time), quantile(min_time, 0.95));
  if (o.cold) std::printf(", every cell from nothing (--cold)\n");
  else std::printf("; warm-started median %g (%zu cells), cold median %g (%zu cells)\n", median(warm), warm.size(),
                   median(cold), cold.size());
  std::printf("worst negative dissipation of a replayed solution: %.2e of the element's dissipated energy\n",
              worst_negative);
  by_shift.print("shift");
  by_type.print("type");
  if (pictures > 0) std::printf("\n%zu heat maps: %s/plots/index.html\n", pictures, o.out.c_str());
  return finite ? kExitOk : kExitNotConverged;
}

}  // namespace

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
