#pragma once
// Messages between the processes of one launch (the ranks of an MPI job), as the map's hand-out
// (map_run.hpp) needs them: text with a tag, from one rank to another, polled without blocking.
// The library knows no MPI: the program implements this with whatever it launches under (the
// CLI's apps/mpi_runtime.hpp loads Open MPI at run time, for the reason given there).
#include <string>

namespace atshift {

class MessageChannel {
 public:
  virtual ~MessageChannel() = default;
  virtual int rank() const = 0;  ///< this process's, 0 .. size() - 1
  virtual int size() const = 0;  ///< how many ranks
  virtual void send(int to, int tag, const std::string& message) = 0;
  /// A message waiting for this rank (any source, any tag), without blocking: its source and tag.
  virtual bool poll(int& from, int& tag) = 0;
  /// The message `poll` announced (or the next one from `from` with `tag`; blocks).
  virtual std::string receive(int from, int tag) = 0;
  /// Waits for a message from `from` with `tag`; gives up, returning false, when `stop` returns
  /// true (it is asked between polls).
  virtual bool await(int from, int tag, std::string& message, bool (*stop)()) = 0;
};

}  // namespace atshift
