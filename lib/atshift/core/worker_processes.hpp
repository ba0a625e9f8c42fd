#pragma once
// Tasks run in forked worker processes, handed out one at a time as workers become free (the
// costs of a map's chains differ widely, a crawl near converter stall against a cruise, so a
// static split would leave workers idle).
//
// Why processes and not threads: Ipopt 3.11.9 with Debian's sequential MUMPS 5.5 is not safe to
// run in two threads of one process (measured: MUMPS's "MPI_PACK_SIZE should not be called" and
// "PB allocation in DMUMPS_LOAD_INIT", then an abort in free(), within seconds; docs/model.md
// §20). Each worker is a fork of the caller, so it has the caller's state (the powertrain
// loaded, the grid built) without serialising it, and its solver state is its own.
//
// Protocol, over two pipes per worker: the parent writes a task index (int32, −1: exit); the
// worker answers with the index, a kind ('R' result, 'E' an exception's message) and a
// length-prefixed payload. A worker that dies (a crash, a kill) closes its pipe: its task is
// reported lost and the others go on.
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace atshift {

/// A worker's exception, rethrown in the parent: its message, and whether it was an InputError
/// (bad input, exit 2 for the CLI) or anything else (an internal error).
struct WorkerError : std::runtime_error {
  WorkerError(const std::string& message, bool input) : std::runtime_error(message), input_error(input) {}
  bool input_error;
};

struct LostTask {
  int task = 0;
  std::string reason;  ///< "worker 1234 killed by signal 9", ...
};

inline constexpr int kPollMilliseconds = 200;

struct WorkerPoolCallbacks {
  /// In the parent: the next task to hand out, or −1 when there is none (or the run is stopping).
  std::function<int()> next;
  /// In a worker: the task's result. An exception is sent back and rethrown in the parent as a
  /// WorkerError with its message, once every worker has stopped (the busy ones are sent
  /// SIGTERM when it arrives, and no task is handed out any more).
  std::function<std::string(int)> work;
  /// In the parent, in the order tasks finish: a task's result.
  std::function<void(int, const std::string&)> done;
  /// In the parent, polled every poll_milliseconds: when it returns true, the busy workers are
  /// sent SIGTERM (they stop at their next check of core/interrupt.hpp's flag) and no task is
  /// handed out any more.
  std::function<bool()> stop_requested;
  /// In the parent, after every wait for the workers (at most poll_milliseconds): other work
  /// of the parent's (the MPI ranks' messages, for `map` under mpirun).
  std::function<void()> service;
  int poll_milliseconds = kPollMilliseconds;
};

/// Runs tasks in `workers` >= 1 forked processes until next() has none and every worker is
/// done; returns the tasks lost with their workers. SIGPIPE is ignored while it runs. Whatever
/// ends it (an exception in a callback included), no worker outlives it: they are sent SIGTERM
/// and reaped, and each also gets SIGTERM if the parent dies (PR_SET_PDEATHSIG).
std::vector<LostTask> runInWorkerProcesses(int workers, const WorkerPoolCallbacks& callbacks);

/// The processors this process may run on (sched_getaffinity; at least 1).
int availableProcessors();

}  // namespace atshift
