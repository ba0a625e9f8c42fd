// The worker pool of core/worker_processes.hpp: every task runs once and its result reaches the
// parent; tasks are handed out as workers become free; a worker's exception is rethrown in the
// parent; a worker that dies loses its task only, and the others go on.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "atshift/core/worker_processes.hpp"

namespace atshift {
namespace {

TEST(WorkerProcesses, EveryTaskRunsOnceInAWorkerAndItsResultReachesTheParent) {
  const int tasks = 17;
  int next = 0;
  std::map<int, std::string> results;
  std::set<std::string> workers;
  const pid_t parent = ::getpid();
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < tasks ? next++ : -1; };
  cb.work = [&](int task) {
    // In a worker, never in the parent: its pid differs, and the parent's map is its own copy.
    if (::getpid() == parent || !results.empty()) throw std::runtime_error("ran in the parent");
    return std::to_string(task * task) + "@" + std::to_string(::getpid());
  };
  cb.done = [&](int task, const std::string& r) {
    EXPECT_FALSE(results.count(task)) << "task " << task << " done twice";
    results[task] = r.substr(0, r.find('@'));
    workers.insert(r.substr(r.find('@') + 1));
  };
  const std::vector<LostTask> lost = runInWorkerProcesses(3, cb);
  EXPECT_TRUE(lost.empty());
  ASSERT_EQ(results.size(), static_cast<std::size_t>(tasks));
  for (int t = 0; t < tasks; ++t) EXPECT_EQ(results[t], std::to_string(t * t));
  EXPECT_LE(workers.size(), 3u);
  EXPECT_GE(workers.size(), 2u);  // handed out as workers became free, not all to one
  EXPECT_FALSE(workers.count(std::to_string(parent)));
}

TEST(WorkerProcesses, ALargeResultArrivesWhole) {
  int next = 0;
  std::string got;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 1 ? next++ : -1; };
  cb.work = [](int) { return std::string(3 << 20, 'x') + "end"; };  // larger than a pipe's buffer
  cb.done = [&](int, const std::string& r) { got = r; };
  EXPECT_TRUE(runInWorkerProcesses(2, cb).empty());
  EXPECT_EQ(got.size(), (3u << 20) + 3);
  EXPECT_EQ(got.substr(got.size() - 3), "end");
}

TEST(WorkerProcesses, AWorkersExceptionIsRethrownInTheParentWithItsMessage) {
  int next = 0;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 5 ? next++ : -1; };
  cb.work = [](int task) -> std::string {
    if (task == 2) throw std::invalid_argument("chain 2: bad input");
    return "ok";
  };
  cb.done = [](int, const std::string&) {};
  try {
    runInWorkerProcesses(2, cb);
    FAIL() << "expected the worker's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "chain 2: bad input");
  }
}

TEST(WorkerProcesses, AWorkerThatDiesLosesOnlyItsTaskAndTheOthersGoOn) {
  int next = 0;
  std::set<int> done;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 8 ? next++ : -1; };
  cb.work = [](int task) -> std::string {
    if (task == 3) ::kill(::getpid(), SIGKILL);
    return "ok";
  };
  cb.done = [&](int task, const std::string&) { done.insert(task); };
  const std::vector<LostTask> lost = runInWorkerProcesses(2, cb);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].task, 3);
  EXPECT_NE(lost[0].reason.find("killed by signal 9"), std::string::npos) << lost[0].reason;
  EXPECT_EQ(done, (std::set<int>{0, 1, 2, 4, 5, 6, 7}));
}

TEST(WorkerProcesses, AStopRequestEndsTheRunWithoutHandingOutMoreTasks) {
  int next = 0;
  std::set<int> done;
  bool stop = false;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 100 ? next++ : -1; };
  cb.work = [](int) { return std::string("ok"); };
  cb.done = [&](int task, const std::string&) {
    done.insert(task);
    if (done.size() == 4) stop = true;
  };
  cb.stop_requested = [&] { return stop; };
  const std::vector<LostTask> lost = runInWorkerProcesses(2, cb);
  EXPECT_LT(next, 100);
  EXPECT_LE(done.size() + lost.size(), static_cast<std::size_t>(next));
}

TEST(WorkerProcesses, AtLeastOneWorkerIsExpected) {
  WorkerPoolCallbacks cb;
  EXPECT_THROW(runInWorkerProcesses(0, cb), std::invalid_argument);
  EXPECT_GE(availableProcessors(), 1);
}

}  // namespace
}  // namespace atshift
