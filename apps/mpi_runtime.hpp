#pragma once
// Open MPI for `atshift map` on a cluster (docs/model.md §20), loaded at run time: the map's
// message channel between ranks (maps/message_channel.hpp; the hand-out over it is the
// library's, maps/map_run.hpp). It stays in the program because the library is not built
// against MPI: where to find libmpi is the CLI's build setting (ATSHIFT_MPI_LIBRARY).
//
// Why not linked: Debian's sequential MUMPS (libdmumps_seq, libmumps_common_seq), which Ipopt
// loads, exports its own stub MPI_Init, MPI_Comm_rank, MPI_Finalize and MPI_Wtime. Linked beside
// Open MPI's libmpi, a program's MPI_Init bound to the stub and its MPI_Comm_size to Open MPI,
// which aborted ("called before MPI_INIT"). dlopen(RTLD_LOCAL) keeps libmpi's symbols out of the
// global scope: MUMPS keeps its stubs, and this runtime calls Open MPI through the pointers it
// looked up. The handles of MPI_COMM_WORLD and MPI_CHAR are Open MPI's predefined objects
// (ompi_mpi_comm_world, ompi_mpi_char), also looked up: this is Open MPI's ABI, not another MPI's.
//
// Built where CMake finds MPI (ATSHIFT_HAVE_MPI, with the library's path); otherwise start()
// says that this atshift was built without it.
#include <memory>
#include <string>

#include "atshift/maps/message_channel.hpp"

namespace atshift::cli {

class MpiRuntime : public MessageChannel {
 public:
  /// True when this process is one of several ranks of an MPI launch: mpirun (OMPI_COMM_WORLD_SIZE
  /// > 1), or srun in a Slurm allocation (PMIX_RANK or PMI_RANK set, with SLURM_NTASKS > 1).
  static bool launched();
  /// Why this process is one of several tasks that MPI does not join (srun without a PMI
  /// plugin: each would run the whole map into the same directory), or "".
  static std::string unjoinedTasks();
  /// MPI_Init; throws std::runtime_error (the reason in one line) when MPI cannot be started.
  static std::unique_ptr<MpiRuntime> start();
  ~MpiRuntime() override;  ///< MPI_Finalize
  MpiRuntime(const MpiRuntime&) = delete;
  MpiRuntime& operator=(const MpiRuntime&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void send(int to, int tag, const std::string& message) override;
  bool poll(int& from, int& tag) override;
  std::string receive(int from, int tag) override;
  /// Sleeps between polls: Open MPI's blocking receive spins on a core that a solver could use.
  bool await(int from, int tag, std::string& message, bool (*stop)()) override;
  /// MPI_Abort: ends every rank of the job with `code` (mpirun's exit status).
  [[noreturn]] void abort(int code);

 private:
  MpiRuntime() = default;
  struct Api;
  std::unique_ptr<Api> api_;
  int rank_ = 0, size_ = 1;
};

}  // namespace atshift::cli
