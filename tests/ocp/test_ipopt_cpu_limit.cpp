// IpoptOptions::max_cpu_time counts the solving thread's CPU time (threadCpuSeconds): a solve
// past it stops as MaximumTime, time the thread spends waiting is not counted, and neither is
// another thread's work. What makes a sweep's time budget independent of the machine's load.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

#include "atshift/core/thread_cpu_clock.hpp"
#include "atshift/ocp/ipopt_solver.hpp"
#include "one_square_nlp.hpp"

namespace atshift::ocp {
namespace {

using test_nlp::OneSquare;

/// Keeps the calling thread busy for `seconds` of its own CPU time.
void burn(double seconds) {
  const double until = threadCpuSeconds() + seconds;
  volatile double x = 0.0;
  while (threadCpuSeconds() < until) x = x + 1.0;
}

TEST(ThreadCpuClock, CountsTheCallingThreadsWorkAndNotAnothersOrWaiting) {
  const double start = threadCpuSeconds();
  burn(0.05);
  const double own = threadCpuSeconds() - start;
  EXPECT_GE(own, 0.05);
  EXPECT_LT(own, 0.5);
  const double before = threadCpuSeconds();
  std::thread other([] { burn(0.2); });
  other.join();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT(threadCpuSeconds() - before, 0.05) << "another thread's work or a wait was counted";
}

TEST(IpoptCpuLimit, ASolvePastItsLimitStopsAsMaximumTimeAndWaitingIsNotCounted) {
  // The degenerate problem takes about 20 iterations; each iteration's callback burns 20 ms
  // of CPU, or sleeps.
  OneSquare degenerate(1.0, 0.0);
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(1, 1.0);
  IpoptOptions options;
  options.max_cpu_time = 0.1;
  options.on_iteration = [](const IterationReport&) { burn(0.02); };
  const SolverResult busy = solveWithIpopt(degenerate, start, options);
  EXPECT_EQ(busy.status, SolveStatus::MaximumTime) << toString(busy.status);
  EXPECT_LE(busy.iterations, 7);
  EXPECT_GE(busy.cpu_time, 0.1);
  EXPECT_LT(busy.cpu_time, 0.5);
  // Sleeping 100 ms per iteration under a limit of 0.5 s: over 10 iterations it waits 1 s, while
  // the solve's own work stays well below the limit (0.1 s under AddressSanitizer).
  options.max_cpu_time = 0.5;
  options.on_iteration = [](const IterationReport&) { std::this_thread::sleep_for(std::chrono::milliseconds(100)); };
  const SolverResult waiting = solveWithIpopt(degenerate, start, options);
  EXPECT_EQ(waiting.status, SolveStatus::Optimal) << toString(waiting.status);
  EXPECT_GT(waiting.iterations, 10);
  EXPECT_GT(waiting.wall_time, 1.0) << "it waited over 10 iterations";
  EXPECT_LT(waiting.cpu_time, options.max_cpu_time) << "the waits were counted";
}

}  // namespace
}  // namespace atshift::ocp
