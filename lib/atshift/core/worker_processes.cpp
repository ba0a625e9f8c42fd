#include "atshift/core/worker_processes.hpp"

#include "atshift/core/input_error.hpp"

#include <poll.h>
#include <sys/prctl.h>
#include <sched.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace atshift {
namespace {

/// Writes all of `size` bytes; false when the other end is gone.
bool writeAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

/// Reads exactly `size` bytes; false at end of file or on an error.
bool readAll(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::read(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

struct Header {
  std::int32_t task;
  char kind;
  std::uint64_t length;
};

[[noreturn]] void workerLoop(int task_fd, int result_fd, const std::function<std::string(int)>& work) {
  for (;;) {
    std::int32_t task = -1;
    if (!readAll(task_fd, &task, sizeof task) || task < 0) ::_exit(0);
    char kind = 'R';
    std::string payload;
    try {
      payload = work(task);
    } catch (const InputError& e) {
      kind = 'I';
      payload = e.what();
    } catch (const std::exception& e) {
      kind = 'E';
      payload = e.what();
    } catch (...) {
      kind = 'E';
      payload = "an exception of unknown type";
    }
    const Header header{task, kind, payload.size()};
    if (!writeAll(result_fd, &header, sizeof header) || !writeAll(result_fd, payload.data(), payload.size())) ::_exit(1);
  }
}

struct Worker {
  pid_t pid = -1;
  int task_fd = -1, result_fd = -1;
  int task = -1;  ///< the task it is running, −1 when idle
  bool alive = true;
};

std::string exitReason(pid_t pid) {
  int status = 0;
  pid_t r;
  do r = ::waitpid(pid, &status, 0);
  while (r < 0 && errno == EINTR);
  char text[96];
  if (r < 0) std::snprintf(text, sizeof text, "worker %d ended", static_cast<int>(pid));
  else if (WIFSIGNALED(status)) std::snprintf(text, sizeof text, "worker %d killed by signal %d", static_cast<int>(pid), WTERMSIG(status));
  else std::snprintf(text, sizeof text, "worker %d exited with status %d", static_cast<int>(pid), WEXITSTATUS(status));
  return text;
}

/// SIGPIPE ignored for a scope (a write to a dead worker's pipe then fails with EPIPE).
struct IgnoreSigpipe {
  IgnoreSigpipe() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGPIPE, &ignore, &previous);
  }
  ~IgnoreSigpipe() { ::sigaction(SIGPIPE, &previous, nullptr); }
  struct sigaction previous {};
};

/// Forks one process per worker, each running workerLoop on its two pipes; throws
/// std::runtime_error where a pipe or a fork fails (the caller's reaper stops those started).
void startWorkers(std::vector<Worker>& workers, const WorkerPoolCallbacks& cb) {
  const pid_t parent = ::getpid();
  for (Worker& w : workers) {
    int to_worker[2], from_worker[2];
    if (::pipe(to_worker) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    if (::pipe(from_worker) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      // Ended with the parent, whatever kills it (the check covers a parent gone before prctl).
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(1);
      ::close(to_worker[1]);
      ::close(from_worker[0]);
      // The pipes of the workers forked before this one are the parent's, not this worker's.
      for (const Worker& other : workers)
        if (other.pid > 0) {
          ::close(other.task_fd);
          ::close(other.result_fd);
        }
      workerLoop(to_worker[0], from_worker[1], cb.work);
    }
    ::close(to_worker[0]);
    ::close(from_worker[1]);
    w.pid = pid;
    w.task_fd = to_worker[1];
    w.result_fd = from_worker[0];
  }
}

}  // namespace

int availableProcessors() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

std::vector<LostTask> runInWorkerProcesses(int count, const WorkerPoolCallbacks& cb) {
  if (count < 1) throw std::invalid_argument("runInWorkerProcesses: at least one worker expected");
  const IgnoreSigpipe ignore_sigpipe;
  std::fflush(nullptr);  // nothing buffered is written twice, by the parent and by a worker
  std::vector<Worker> workers(static_cast<std::size_t>(count));
  // No worker outlives this function, however it ends: the normal end has reaped them all, an
  // exception (pipe, fork, a callback's) leaves some to stop here.
  struct Reaper {
    std::vector<Worker>& workers;
    ~Reaper() {
      for (Worker& w : workers) {
        if (w.pid <= 0 || !w.alive) continue;
        ::kill(w.pid, SIGTERM);
        if (w.task_fd >= 0) ::close(w.task_fd);
        if (w.result_fd >= 0) ::close(w.result_fd);
        int status = 0;
        while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
        }
      }
    }
  } reaper{workers};
  startWorkers(workers, cb);
  std::vector<LostTask> lost;
  std::string error;  // the first exception a worker reported
  bool error_is_input = false;
  bool stopping = false;
  auto retire = [](Worker& w) {
    const std::int32_t quit = -1;
    writeAll(w.task_fd, &quit, sizeof quit);
    ::close(w.task_fd);
    w.task_fd = -1;
  };
  auto handOut = [&](Worker& w) {
    const int task = stopping || !error.empty() || (cb.stop_requested && cb.stop_requested()) ? -1 : cb.next();
    if (task < 0) {
      w.task = -1;
      retire(w);
      return;
    }
    const std::int32_t t = task;
    w.task = task;
    if (!writeAll(w.task_fd, &t, sizeof t)) {
      // Gone before it could take the task: lost with it (its pipe's end of file follows).
      lost.push_back({task, "worker " + std::to_string(w.pid) + " could not be given the task"});
      w.task = -1;
    }
  };
  for (Worker& w : workers) handOut(w);
  for (;;) {
    std::vector<pollfd> fds;
    std::vector<Worker*> polled;
    for (Worker& w : workers)
      if (w.alive) {
        fds.push_back({w.result_fd, POLLIN, 0});
        polled.push_back(&w);
      }
    if (fds.empty()) break;
    const int ready = ::poll(fds.data(), fds.size(), cb.poll_milliseconds);
    if (cb.service) cb.service();
    if (!stopping && cb.stop_requested && cb.stop_requested()) {
      stopping = true;
      for (Worker& w : workers)
        if (w.alive && w.task >= 0) ::kill(w.pid, SIGTERM);
    }
    if (ready < 0 && errno != EINTR) throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    if (ready <= 0) continue;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Worker& w = *polled[i];
      Header header{};
      std::string payload;
      bool ok = readAll(w.result_fd, &header, sizeof header);
      if (ok) {
        payload.resize(header.length);
        ok = readAll(w.result_fd, payload.data(), payload.size());
      }
      if (!ok) {  // end of file: the worker has ended
        ::close(w.result_fd);
        if (w.task_fd >= 0) ::close(w.task_fd);
        w.task_fd = w.result_fd = -1;
        w.alive = false;
        const std::string reason = exitReason(w.pid);
        if (w.task >= 0) lost.push_back({w.task, reason});
        continue;
      }
      const int task = w.task;
      w.task = -1;
      if (header.kind == 'E' || header.kind == 'I') {
        if (error.empty()) {
          error = payload;
          error_is_input = header.kind == 'I';
          // Nothing more will be handed out: the busy workers need not finish their tasks.
          for (Worker& other : workers)
            if (other.alive && other.task >= 0 && &other != &w) ::kill(other.pid, SIGTERM);
        }
      } else {
        cb.done(task, payload);
      }
      handOut(w);
    }
  }
  if (!error.empty()) throw WorkerError(error, error_is_input);
  return lost;
}

}  // namespace atshift
