#include "mpi_runtime.hpp"

#include <dlfcn.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#ifdef ATSHIFT_HAVE_MPI
// The C API only: Open MPI's C++ bindings would reference libmpi's symbols at link time.
#define OMPI_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace atshift::cli {

bool MpiRuntime::launched() {
  const auto number = [](const char* name) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : 0;
  };
  if (number("OMPI_COMM_WORLD_SIZE") > 1) return true;
  return (std::getenv("PMIX_RANK") || std::getenv("PMI_RANK")) && (number("SLURM_NTASKS") > 1 || number("PMI_SIZE") > 1);
}

std::string MpiRuntime::unjoinedTasks() {
  const char* tasks = std::getenv("SLURM_NTASKS");
  if (launched() || !std::getenv("SLURM_PROCID") || !tasks || std::atoi(tasks) <= 1) return "";
  return std::string(tasks) + " Slurm tasks, but not launched through MPI: each would run the whole map; use "
         "srun --mpi=pmix (or mpirun) so that they share it, or one task";
}

#ifdef ATSHIFT_HAVE_MPI

struct MpiRuntime::Api {
  void* library = nullptr;
  decltype(&MPI_Init) init = nullptr;
  decltype(&MPI_Finalize) finalize = nullptr;
  decltype(&MPI_Comm_rank) comm_rank = nullptr;
  decltype(&MPI_Comm_size) comm_size = nullptr;
  decltype(&MPI_Send) send = nullptr;
  decltype(&MPI_Recv) recv = nullptr;
  decltype(&MPI_Iprobe) iprobe = nullptr;
  decltype(&MPI_Probe) probe = nullptr;
  decltype(&MPI_Get_count) get_count = nullptr;
  decltype(&MPI_Abort) abort = nullptr;
  MPI_Comm world = nullptr;
  MPI_Datatype character = nullptr;
};

namespace {
template <class T>
void lookUp(void* library, const char* name, T& out) {
  out = reinterpret_cast<T>(::dlsym(library, name));
  if (!out) throw std::runtime_error(std::string("MPI: ") + ATSHIFT_MPI_LIBRARY + " has no " + name + " (not Open MPI?)");
}
}  // namespace

std::unique_ptr<MpiRuntime> MpiRuntime::start() {
  std::unique_ptr<MpiRuntime> mpi(new MpiRuntime);
  mpi->api_ = std::make_unique<Api>();
  Api& a = *mpi->api_;
  a.library = ::dlopen(ATSHIFT_MPI_LIBRARY, RTLD_NOW | RTLD_LOCAL);
  if (!a.library) throw std::runtime_error(std::string("MPI: cannot load ") + ATSHIFT_MPI_LIBRARY + ": " + ::dlerror());
  lookUp(a.library, "MPI_Init", a.init);
  lookUp(a.library, "MPI_Finalize", a.finalize);
  lookUp(a.library, "MPI_Comm_rank", a.comm_rank);
  lookUp(a.library, "MPI_Comm_size", a.comm_size);
  lookUp(a.library, "MPI_Send", a.send);
  lookUp(a.library, "MPI_Recv", a.recv);
  lookUp(a.library, "MPI_Iprobe", a.iprobe);
  lookUp(a.library, "MPI_Probe", a.probe);
  lookUp(a.library, "MPI_Get_count", a.get_count);
  lookUp(a.library, "MPI_Abort", a.abort);
  lookUp(a.library, "ompi_mpi_comm_world", a.world);
  lookUp(a.library, "ompi_mpi_char", a.character);
  if (a.init(nullptr, nullptr) != MPI_SUCCESS) throw std::runtime_error("MPI: MPI_Init failed");
  a.comm_rank(a.world, &mpi->rank_);
  a.comm_size(a.world, &mpi->size_);
  return mpi;
}

MpiRuntime::~MpiRuntime() {
  if (api_ && api_->finalize) api_->finalize();
  // libmpi stays loaded: Open MPI's atexit handlers and threads may still refer to it.
}

void MpiRuntime::send(int to, int tag, const std::string& message) {
  if (api_->send(message.data(), static_cast<int>(message.size()), api_->character, to, tag, api_->world) != MPI_SUCCESS)
    throw std::runtime_error("MPI: MPI_Send to rank " + std::to_string(to) + " failed");
}

bool MpiRuntime::poll(int& from, int& tag) {
  int flag = 0;
  MPI_Status status;
  api_->iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, api_->world, &flag, &status);
  if (!flag) return false;
  from = status.MPI_SOURCE;
  tag = status.MPI_TAG;
  return true;
}

std::string MpiRuntime::receive(int from, int tag) {
  MPI_Status status;
  api_->probe(from, tag, api_->world, &status);
  int count = 0;
  api_->get_count(&status, api_->character, &count);
  std::string message(static_cast<std::size_t>(count), '\0');
  api_->recv(message.data(), count, api_->character, from, tag, api_->world, MPI_STATUS_IGNORE);
  return message;
}

void MpiRuntime::abort(int code) {
  std::fflush(nullptr);
  api_->abort(api_->world, code);
  std::_Exit(code);  // MPI_Abort does not return; if it did, nothing of this rank goes on
}

bool MpiRuntime::await(int from, int tag, std::string& message, bool (*stop)()) {
  for (;;) {
    int flag = 0;
    MPI_Status status;
    api_->iprobe(from, tag, api_->world, &flag, &status);
    if (flag) {
      message = receive(from, tag);
      return true;
    }
    if (stop && stop()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

#else  // built without MPI

struct MpiRuntime::Api {};

std::unique_ptr<MpiRuntime> MpiRuntime::start() {
  throw std::runtime_error(
      "this atshift was built without MPI (CMake found no Open MPI; install libopenmpi-dev and openmpi-bin, then "
      "configure again)");
}
MpiRuntime::~MpiRuntime() = default;
void MpiRuntime::send(int, int, const std::string&) {}
bool MpiRuntime::poll(int&, int&) { return false; }
std::string MpiRuntime::receive(int, int) { return {}; }
bool MpiRuntime::await(int, int, std::string&, bool (*)()) { return false; }
void MpiRuntime::abort(int code) { std::_Exit(code); }

#endif

}  // namespace atshift::cli
