// The worker pool of core/worker_processes.hpp: every task runs once and its result reaches the
// parent; tasks are handed out as workers become free; a worker's exception is rethrown in the
// parent; a worker that dies loses its task only, and the others go on.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "atshift/core/input_error.hpp"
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
  EXPECT_FALSE(workers.count(std::to_string(parent)));
}

TEST(WorkerProcesses, TasksGoToTheWorkersAsTheyBecomeFree) {
  // Task 0 is slow, the others quick: with two workers, the one that took task 0 is busy while
  // the other runs nearly all the rest (a static split would give each half).
  int next = 0;
  std::map<std::string, int> per_worker;
  std::string slow_worker;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 12 ? next++ : -1; };
  cb.work = [](int task) {
    ::usleep(task == 0 ? 1500000 : 20000);
    return std::to_string(::getpid());
  };
  cb.done = [&](int task, const std::string& pid) {
    ++per_worker[pid];
    if (task == 0) slow_worker = pid;
  };
  EXPECT_TRUE(runInWorkerProcesses(2, cb).empty());
  ASSERT_EQ(per_worker.size(), 2u);
  EXPECT_LE(per_worker[slow_worker], 2) << "the slow task's worker was handed tasks it could not take yet";
}

TEST(WorkerProcesses, AStopSendsTheBusyWorkersSigtermAndEndsTheRunAtOnce) {
  // Three workers: task 0 is quick, 1 and 2 would take 30 s. The stop comes with task 0's
  // result: 1 and 2 are ended by SIGTERM, and 3 and 4 are never handed out.
  int next = 0;
  std::set<int> done;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 5 ? next++ : -1; };
  cb.work = [](int task) {
    if (task > 0) ::sleep(30);
    return std::string("ok");
  };
  cb.done = [&](int task, const std::string&) { done.insert(task); };
  cb.stop_requested = [&] { return !done.empty(); };
  const auto start = std::chrono::steady_clock::now();
  const std::vector<LostTask> lost = runInWorkerProcesses(3, cb);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(done, (std::set<int>{0}));
  EXPECT_EQ(next, 3);
  ASSERT_EQ(lost.size(), 2u);
  for (const LostTask& t : lost) EXPECT_NE(t.reason.find("killed by signal 15"), std::string::npos) << t.reason;
}

TEST(WorkerProcesses, AnExceptionInTheParentLeavesNoWorkerBehind) {
  int next = 0;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 6 ? next++ : -1; };
  cb.work = [](int task) {
    if (task > 0) ::sleep(30);
    return std::string("ok");
  };
  cb.done = [](int, const std::string&) { throw std::runtime_error("disk full"); };
  EXPECT_THROW(runInWorkerProcesses(3, cb), std::runtime_error);
  // Every worker was stopped and reaped: this process has no child left.
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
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
  } catch (const WorkerError& e) {
    EXPECT_STREQ(e.what(), "chain 2: bad input");
    EXPECT_FALSE(e.input_error);
  }
  // An InputError keeps its kind.
  next = 0;
  cb.work = [](int task) -> std::string {
    if (task == 1) throw InputError("file.yaml", 3, "item", "expected something");
    return "ok";
  };
  try {
    runInWorkerProcesses(2, cb);
    FAIL() << "expected the worker's InputError";
  } catch (const WorkerError& e) {
    EXPECT_STREQ(e.what(), "file.yaml:3: item: expected something");
    EXPECT_TRUE(e.input_error);
  }
}

TEST(WorkerProcesses, AfterAWorkersExceptionTheBusyOnesAreStoppedNotWaitedFor) {
  int next = 0;
  WorkerPoolCallbacks cb;
  cb.next = [&] { return next < 2 ? next++ : -1; };
  cb.work = [](int task) -> std::string {
    if (task == 1) ::sleep(30);  // far longer than the test waits
    ::usleep(100000);
    throw std::runtime_error("task " + std::to_string(task) + " failed");
  };
  cb.done = [](int, const std::string&) {};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(runInWorkerProcesses(2, cb), WorkerError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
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

TEST(WorkerProcesses, AtLeastOneWorkerIsExpected) {
  WorkerPoolCallbacks cb;
  EXPECT_THROW(runInWorkerProcesses(0, cb), std::invalid_argument);
  EXPECT_GE(availableProcessors(), 1);
}

}  // namespace
}  // namespace atshift
