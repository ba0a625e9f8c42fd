// Interruption of the simulator (core/interrupt.hpp, simulator.hpp): the flag stops the
// loop at its next step and the result says so; SIGINT/SIGTERM set the flag only inside an
// InterruptScope, which restores the previous handlers when it ends.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <future>
#include <memory>
#include <thread>

#include "atshift/core/interrupt.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace std::chrono_literals;

class SimulationInterrupt : public testing::ReferencePowertrainTest {
 protected:
  void SetUp() override {
    clearInterrupt();
    const Shift& up = shift("1", "2");
    const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
    history = shiftProfile(*powertrain, up, op, ShiftProfileOptions{});
    setup = shiftSetup(up, op);
  }
  void TearDown() override { clearInterrupt(); }
  ControlHistory history;
  SimulationSetup setup;
};

TEST_F(SimulationInterrupt, AFlagSetBeforeTheRunStopsItAtTheFirstStep) {
  requestInterrupt();
  SimulationOptions options;
  options.duration = 0.1;
  const SimulationResult result = simulate(*powertrain, setup, history, options);
  EXPECT_TRUE(result.interrupted);
  EXPECT_EQ(result.interrupted_at, 0.0);
  EXPECT_EQ(result.steps, 0);
  EXPECT_EQ(result.samples.size(), 1u) << "only the initial state";
}

TEST_F(SimulationInterrupt, WithoutStopOnInterruptTheFlagIsIgnored) {
  requestInterrupt();
  SimulationOptions options;
  options.duration = 0.01;
  options.stop_on_interrupt = false;
  const SimulationResult result = simulate(*powertrain, setup, history, options);
  EXPECT_FALSE(result.interrupted);
  EXPECT_DOUBLE_EQ(result.samples.back().t, 0.01);
  // 100 steps of 1e-4 s, plus one for each event inside the run: the step that reaches an
  // event is cut there (under the default Coulomb law the off-going B5 breaks away at 6.6 ms).
  int inside = 0;
  for (const FrictionEvent& event : result.events) inside += event.t > 0.0 && event.t < 0.01;
  EXPECT_EQ(inside, 1);
  EXPECT_EQ(result.steps, 100 + inside);
}

TEST_F(SimulationInterrupt, AFlagSetDuringTheRunStopsItThere) {
  SimulationOptions options;
  options.duration = 600.0;
  options.step = 1e-3;
  auto run = std::async(std::launch::async, [&] { return simulate(*powertrain, setup, history, options); });
  std::this_thread::sleep_for(100ms);
  requestInterrupt();
  ASSERT_EQ(run.wait_for(30s), std::future_status::ready) << "the simulation did not stop";
  const SimulationResult result = run.get();
  ASSERT_TRUE(result.interrupted);
  EXPECT_GT(result.interrupted_at, 0.0);
  EXPECT_LT(result.interrupted_at, 600.0);
  EXPECT_DOUBLE_EQ(result.samples.back().t, result.interrupted_at);
}

TEST(InterruptScope, CatchesSigintAndSigtermAndRestoresThePreviousHandlers) {
  struct sigaction before {};
  sigaction(SIGINT, nullptr, &before);
  {
    const InterruptScope scope;
    EXPECT_FALSE(interruptRequested());
    std::raise(SIGINT);
    EXPECT_TRUE(interruptRequested());
    EXPECT_EQ(interruptSignal(), SIGINT);
  }
  {
    const InterruptScope scope;  // clears the flag
    EXPECT_FALSE(interruptRequested());
    std::raise(SIGTERM);
    EXPECT_EQ(interruptSignal(), SIGTERM);
  }
  struct sigaction after {};
  sigaction(SIGINT, nullptr, &after);
  EXPECT_EQ(after.sa_handler, before.sa_handler);
  clearInterrupt();
}

}  // namespace
}  // namespace atshift
