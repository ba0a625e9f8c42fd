// The engine's rev limiter in simulation (simulator.hpp, "Rev limiter"; docs/model.md §13): a
// full-load kickdown runs into the engine's speed limit and is held there to the end of the run,
// with the fuel that balances the engine's friction and the converter's pump torque; a shift that
// drives the engine past its limit with the fuel cut off is an over-rev, reported as such.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using RevLimiterTest = testing::ReferencePowertrainTest;

/// The 2→1 kickdown at 6 km/h, pedal 1: the downshift-flare profile from the quasi-steady point
/// of full fuel (docs/model.md §13), which reaches the engine's speed limit at about 0.29 s.
struct Kickdown {
  OperatingPoint start;
  BuiltInShift built;
};

Kickdown kickdown(const Powertrain& pt, const Shift& down) {
  Kickdown k{quasiSteadyOperatingPoint(pt, down.from, 6.0, pedalFuel(pt, 1.0)), {}};
  k.built = builtInShift(pt, down, k.start, ShiftProfileOptions{});
  return k;
}

TEST_F(RevLimiterTest, AKickdownRunsToItsEndWithTheEngineHeldAtItsSpeedLimit) {
  const Shift& down = shift("2", "1");
  const Kickdown k = kickdown(*powertrain, down);
  ASSERT_EQ(k.built.kind, ShiftProfileKind::DownshiftFlare);
  const EngineModel& engine = powertrain->engine;
  const double w_max = engine.speedMax();
  SimulationOptions options;
  options.duration = 0.6;
  const SimulationResult result = simulate(*powertrain, k.built.setup, k.built.history, options);
  ASSERT_TRUE(result.synchronised);
  EXPECT_NEAR(result.samples.back().t, options.duration, 1e-12);  // ran to its end
  // One interval at the limit, from the moment the engine reached it to the end.
  ASSERT_EQ(result.rev_limited.size(), 1u);
  const double engaged = result.rev_limited[0][0];
  EXPECT_GT(engaged, 0.2);
  EXPECT_LT(engaged, 0.4);
  EXPECT_DOUBLE_EQ(result.rev_limited[0][1], options.duration);
  int held = 0;
  for (const SimulationSample& s : result.samples) {
    const double commanded = s.controls[0];
    EXPECT_LE(s.engine_speed, w_max * (1.0 + 1e-12)) << "t = " << s.t;
    EXPECT_GE(s.fuel, 0.0);
    EXPECT_LE(s.fuel, commanded);
    if (s.t < engaged) {
      EXPECT_FALSE(s.rev_limited);
      EXPECT_EQ(s.fuel, commanded);
      continue;
    }
    EXPECT_TRUE(s.rev_limited) << "t = " << s.t;
    ++held;
    EXPECT_NEAR(s.engine_speed, w_max, 1e-12 * w_max);
    // dw_e/dt = 0 from the engine's own torques, (2)-(4): the indicated torque of the applied fuel
    // balances the friction and the pump torque, with the fuel below the full-load command.
    const double t_i = engine.indicatedTorque(s.fuel);
    EXPECT_NEAR(t_i, engine.frictionTorque(s.engine_speed).value + s.pump_torque, 1e-9 * t_i) << "t = " << s.t;
    EXPECT_LT(s.fuel, 0.9 * commanded);
  }
  EXPECT_GT(held, 1000);
  // The vehicle still accelerates in gear 1, at the limit.
  EXPECT_GT(result.samples.back().wheel_speed, k.start.wheel_speed);
  // The energy account closes with the fuel as applied, and friction never produced energy.
  EXPECT_LE(result.energyResidualRelative(), 1e-9);
  EXPECT_GE(negativeDissipation(result).minCoeff(), -1e-9 * result.element_dissipation.cwiseAbs().maxCoeff());

  // The adaptive integrator finds the limit at the same time (the event is located, not stepped into).
  SimulationOptions adaptive = options;
  adaptive.integrator = Integrator::Adaptive;
  adaptive.relative_tolerance = adaptive.absolute_tolerance = 1e-10;
  const SimulationResult b = simulate(*powertrain, k.built.setup, k.built.history, adaptive);
  ASSERT_EQ(b.rev_limited.size(), 1u);
  EXPECT_NEAR(b.rev_limited[0][0], engaged, 1e-6);
  EXPECT_NEAR(b.samples.back().fuel, result.samples.back().fuel, 1e-6 * result.samples.back().fuel);
  std::printf("2-1 kickdown at 6 km/h, pedal 1: at the limit %.0f rpm from %.4f s (adaptive %.4f s); fuel %.1f -> "
              "%.1f mg (command %.1f); energy residual %.2g\n",
              w_max * kRadPerSecondToRpm, engaged, b.rev_limited[0][0], result.samples.front().fuel,
              result.samples.back().fuel, result.samples.back().controls[0], result.energyResidualRelative());
}

TEST_F(RevLimiterTest, ALighterCommandReleasesTheLimiterAndTheEngineSlowsUnderIt) {
  // The same kickdown with the fuel ramped down to 40 mg over 0.44-0.45 s: the engine cannot stay
  // at its limit on that, so the limiter lets go on the ramp, where the command falls below the
  // fuel that holds the engine, and the engine slows under the command.
  const Shift& down = shift("2", "1");
  const Kickdown k = kickdown(*powertrain, down);
  ControlHistory history = k.built.history;
  ASSERT_FALSE(history.zero_order_hold);
  const double ramp_start = 0.44, ramp_end = 0.45, cut_fuel = 40.0;
  ASSERT_LT(history.times.back(), ramp_start);
  const int rows = static_cast<int>(history.times.size());
  Eigen::MatrixXd values(rows + 2, history.values.cols());
  values.topRows(rows) = history.values;
  values.row(rows) = values.row(rows + 1) = history.values.row(rows - 1);
  values(rows + 1, 0) = cut_fuel;
  history.times.push_back(ramp_start);
  history.times.push_back(ramp_end);
  history.values = values;
  SimulationOptions options;
  options.duration = 0.6;
  const SimulationResult result = simulate(*powertrain, k.built.setup, history, options);
  ASSERT_EQ(result.rev_limited.size(), 1u);
  const double released = result.rev_limited[0][1];
  EXPECT_GT(released, ramp_start);
  EXPECT_LT(released, ramp_end);
  // At the release the command is the fuel that held the engine: nothing jumps.
  const auto at = std::find_if(result.samples.begin(), result.samples.end(),
                               [&](const SimulationSample& s) { return s.t >= released; });
  ASSERT_NE(at, result.samples.end());
  EXPECT_NEAR(at->fuel, at->controls[0], 1e-6 * at->fuel);
  const SimulationSample& last = result.samples.back();
  EXPECT_FALSE(last.rev_limited);
  EXPECT_DOUBLE_EQ(last.fuel, cut_fuel);
  EXPECT_LT(last.engine_speed, powertrain->engine.speedMax() * (1.0 - 1e-3));
  EXPECT_LE(result.energyResidualRelative(), 1e-9);
}

TEST_F(RevLimiterTest, ADownshiftThatDrivesTheEngineOverItsLimitWithTheFuelCutIsAnOverRev) {
  // 2→1 at 10 km/h with the fuel cut: the on-coming element pulls the input up to gear 1's speed,
  // and the converter's turbine then drives the engine past 2100 rpm with no fuel to take away.
  const Shift& down = shift("2", "1");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, down.from, 10.0);
  ShiftProfileOptions profile;
  profile.cut_fuel = true;
  const BuiltInShift built = builtInShift(*powertrain, down, op, profile);
  SimulationOptions options;
  options.duration = 0.6;
  try {
    simulate(*powertrain, built.setup, built.history, options);
    FAIL() << "no over-rev reported";
  } catch (const std::domain_error& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("past its speed limit of 2100 rpm"), std::string::npos) << what;
    EXPECT_NE(what.find("fuel cut off"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace atshift
