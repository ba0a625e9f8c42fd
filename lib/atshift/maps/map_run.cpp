#include "atshift/maps/map_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <thread>
#include <utility>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/powertrain/operating_point.hpp"

namespace atshift {
namespace {

// The ranks' messages (map_run.hpp).
constexpr int kTagReady = 1;
constexpr int kTagTask = 2;
constexpr int kTagResult = 3;
constexpr int kTagError = 4;
constexpr int kTagDone = 5;

/// How long the ranks' messages wait at most while rank 0's workers run.
constexpr int kRankPollMilliseconds = 2;

/// Rank 0's books while chains are out: the next chain to hand out, the records coming in, the
/// other ranks that may still ask.
class HandOutBooks {
 public:
  HandOutBooks(MapStore& store, const std::vector<int>& chains, const MapHandOut& how, const MapRowsDone& rows_done)
      : store_(store), chains_(chains), how_(how), rows_done_(rows_done) {
    if (how.ranks) {
      active_.assign(static_cast<std::size_t>(how.ranks->size()), true);
      active_[0] = false;
    }
  }

  /// The next chain to hand out, -1 for none (all out, interrupted, or a rank failed).
  int next() { return next_ < chains_.size() && !interruptRequested() && rank_error_.empty() ? chains_[next_++] : -1; }

  /// In this process, one after another (no worker process, no ranks).
  void runHere(const MapChainWork& work) {
    for (; next_ < chains_.size() && !interruptRequested(); ++next_) record(chains_[next_], work(chains_[next_]));
  }

  void record(int chain, const std::string& text) {
    if (text.empty()) return;  // interrupted: not a result (missing at the end unless the map stops)
    const int rows = store_.keep(chain, text);
    if (rows_done_) rows_done_(rows);
  }

  /// Answers every message the other ranks have sent.
  void serviceRanks() {
    MessageChannel* ranks = how_.ranks;
    int from = 0, tag = 0;
    while (ranks && ranks->poll(from, tag)) {
      const std::string message = ranks->receive(from, tag);
      if (tag == kTagReady) {
        if (message != how_.grid_digest && rank_error_.empty())
          rank_error_ = "map: rank " + std::to_string(from) +
                        " built another grid than rank 0's (other files on its node, or another command line)";
        const int chain = next();
        ranks->send(from, kTagTask, std::to_string(chain));
        if (chain < 0) active_[static_cast<std::size_t>(from)] = false;
      } else if (tag == kTagResult) {
        const std::size_t newline = message.find('\n');
        record(std::atoi(message.substr(0, newline).c_str()), message.substr(newline + 1));
      } else if (tag == kTagError) {
        if (rank_error_.empty()) rank_error_ = message;
        active_[static_cast<std::size_t>(from)] = false;
      } else if (tag == kTagDone) {
        active_[static_cast<std::size_t>(from)] = false;
      }
    }
  }

  bool anyRankActive() const { return std::find(active_.begin(), active_.end(), true) != active_.end(); }
  const std::string& rankError() const { return rank_error_; }

 private:
  MapStore& store_;
  const std::vector<int>& chains_;
  const MapHandOut& how_;
  const MapRowsDone& rows_done_;
  std::size_t next_ = 0;
  std::vector<bool> active_;  ///< per rank: may still send (rank 0 never)
  std::string rank_error_;    ///< the first error a rank reported
};

/// The exit status of a process stopped by the interrupt: 128 + the signal, as a shell reports a
/// process killed by it.
int interruptedExitStatus(int signal_when_unknown) {
  return 128 + (interruptSignal() > 0 ? interruptSignal() : signal_when_unknown);
}

}  // namespace

void poseEachMapShift(const Powertrain& pt, const std::vector<MapChain>& chains) {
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
    }
  }
}

std::string solveMapChainRecord(const Powertrain& pt, const MapChain& chain, const std::vector<MapObjective>& objectives,
                                const MapSolveOptions& options) {
  const MapChainResult result = solveMapChain(pt, chain, objectives, options);
  return result.interrupted ? std::string() : encodeChainRecord(pt, chain, result);
}

int mapWorkerProcesses(int requested, std::size_t chains_to_run, bool beside_ranks) {
  if (beside_ranks) return std::max(1, requested);
  return std::max(1, std::min(requested > 0 ? requested : availableProcessors(), static_cast<int>(chains_to_run)));
}

MapRunResult runMapChains(MapStore& store, const std::vector<int>& chains, const MapHandOut& how,
                          const MapChainWork& work, const MapRowsDone& rows_done) {
  HandOutBooks books(store, chains, how, rows_done);
  MapRunResult result;
  if (how.workers == 1 && !how.ranks) {
    books.runHere(work);
    return result;
  }
  WorkerPoolCallbacks callbacks;
  callbacks.next = [&] { return books.next(); };
  // A worker that was interrupted on its own (a signal to its pid) ends after saying so: its
  // chain is then lost, reported, and not handed to it again.
  callbacks.work = [&](int index) {
    std::string record = work(index);
    if (record.empty()) {
      std::fflush(nullptr);
      ::_exit(interruptedExitStatus(SIGTERM));
    }
    return record;
  };
  callbacks.done = [&](int index, const std::string& record) { books.record(index, record); };
  callbacks.stop_requested = [] { return interruptRequested(); };
  callbacks.service = [&] { books.serviceRanks(); };
  if (how.ranks) callbacks.poll_milliseconds = kRankPollMilliseconds;
  result.lost = runInWorkerProcesses(how.workers, callbacks);
  while (books.anyRankActive()) {
    books.serviceRanks();
    std::this_thread::sleep_for(std::chrono::milliseconds(kRankPollMilliseconds));
  }
  result.rank_error = books.rankError();
  return result;
}

MapRankEnd serveMapChains(MessageChannel& channel, const MapChainWork& work, const std::string& grid_digest) {
  for (;;) {
    channel.send(0, kTagReady, grid_digest);
    std::string task;
    if (!channel.await(0, kTagTask, task, [] { return interruptRequested(); })) break;
    const int index = std::atoi(task.c_str());
    if (index < 0) return MapRankEnd::Finished;
    std::string record;
    try {
      record = work(index);
    } catch (const std::exception& e) {
      channel.send(0, kTagError, e.what());
      return MapRankEnd::Failed;
    }
    channel.send(0, kTagResult, std::to_string(index) + "\n" + record);
    if (record.empty()) break;  // interrupted
  }
  channel.send(0, kTagDone, "");
  return MapRankEnd::Interrupted;
}

}  // namespace atshift
