#pragma once
// Running a shift map: its chains (shift_map_grid.hpp) handed out one at a time, as solvers
// become free, to forked worker processes (core/worker_processes.hpp) and, under MPI, to the
// other ranks of the launch (message_channel.hpp); each finished chain's record kept in the
// map's store (map_store.hpp) as it comes in. The costs of chains differ by 10×, so a static
// split would leave solvers idle; and a chain's result depends on nothing but the chain
// (map_chain_solver.hpp), so the table is the same whoever solves which chain.
//
// The ranks' protocol (tags), rank 0 keeping the books:
//   ready  r -> 0: r is free for a chain; the message is the digest of r's fingerprint, so that
//                  a rank that built another grid (other files on its node, another command
//                  line) is found before its records are taken
//   task   0 -> r: the chain's index, or -1: nothing more
//   result r -> 0: "<index>\n<record>" (an empty record: r was interrupted)
//   error  r -> 0: an exception's message; r has stopped
//   done   r -> 0: r has stopped (interrupted)
// Rank 0 runs its own worker processes beside the other ranks and answers their messages
// between its workers' results (every 2 ms).
#include <functional>
#include <string>
#include <vector>

#include "atshift/core/worker_processes.hpp"
#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/map_store.hpp"
#include "atshift/maps/message_channel.hpp"
#include "atshift/maps/shift_map_grid.hpp"

namespace atshift {

/// Poses each shift of the map once, at the highest speed of its first chain with speeds, so
/// that a shift the model cannot make at any speed (an element of it that cannot slip) is found
/// before any chain runs, not when its chain comes up hours later: throws that DomainError. A
/// cell without end points, or whose end exceeds a load limit, is a status in its row: the
/// shift is then posed at another chain's.
void poseEachMapShift(const Powertrain& powertrain, const std::vector<MapChain>& chains);

/// A chain solved, as a worker returns it: its record (encodeChainRecord), "" when it was
/// interrupted (not a result). Throws what solveMapChain throws.
std::string solveMapChainRecord(const Powertrain& powertrain, const MapChain& chain,
                                const std::vector<MapObjective>& objectives, const MapSolveOptions& options);

/// In a worker process or rank: chain `index`'s record, "" when interrupted.
using MapChainWork = std::function<std::string(int index)>;
/// In the process that keeps the books, after each chain kept: its rows.
using MapRowsDone = std::function<void(int rows)>;

/// This process's worker processes: `requested` (0: one per processor) but no more than the
/// chains to run, at least 1; beside other ranks, `requested` or 1.
int mapWorkerProcesses(int requested, std::size_t chains_to_run, bool beside_ranks);

struct MapHandOut {
  int workers = 1;                  ///< this process's worker processes (1: the chains run in it)
  MessageChannel* ranks = nullptr;  ///< the other ranks of an MPI launch, this one rank 0
  std::string grid_digest;          ///< mapDigest of this map's fingerprint
};

struct MapRunResult {
  std::vector<LostTask> lost;  ///< chains lost with their worker process
  std::string rank_error;      ///< the first error another rank reported ("" for none)
};

/// Runs `chains` (indices into the store's) until each is kept, or the run stops: on an
/// interrupt (core/interrupt.hpp), after a rank's error, or with a worker's exception, rethrown
/// as a WorkerError once every worker has stopped. A record that is not one is a
/// std::runtime_error (MapStore::keep). Under MPI, returns once every other rank has stopped
/// asking.
MapRunResult runMapChains(MapStore& store, const std::vector<int>& chains, const MapHandOut& how,
                          const MapChainWork& work, const MapRowsDone& rows_done);

/// How a rank other than 0 ended.
enum class MapRankEnd {
  Finished,     ///< told there are no more chains
  Failed,       ///< a chain threw; its message was sent to rank 0
  Interrupted,  ///< by a signal (interruptSignal)
};

/// A rank other than 0: asks rank 0 for chains and solves them with `work` until told there are
/// no more, a chain throws, or it is interrupted.
MapRankEnd serveMapChains(MessageChannel& channel, const MapChainWork& work, const std::string& grid_digest);

}  // namespace atshift
