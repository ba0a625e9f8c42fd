// Simulation: in-gear kinematics over 10 s, a synchronising 1→2 shift that ends in gear 2,
// RK4 against the adaptive integrator, and the energy balance of a shift.
#include <gtest/gtest.h>

#include <memory>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/simulation/shift_profile.hpp"
#include "atshift/simulation/simulator.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using SimulationTest = testing::ReferencePowertrainTest;

TEST_F(SimulationTest, InGearSpeedsKeepTheKinematicRatiosOverTenSeconds) {
  const int gear = powertrain->gearbox().findGear("2");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, gear, 6.0);
  ControlHistory fuel;
  fuel.times = {0.0, 2.0, 6.0};
  fuel.values.resize(3, 1);
  fuel.values << op.fuel, 1.3 * op.fuel, 0.9 * op.fuel;  // accelerate, then coast a little
  SimulationSetup setup;
  setup.locked = powertrain->gearbox().gears[gear].engaged;
  setup.engine_speed = op.engine_speed;
  setup.body_speeds = op.body_speeds;
  setup.torsion = op.torsion;
  setup.wheel_speed = op.wheel_speed;
  SimulationOptions options;
  options.duration = 10.0;
  options.step = 1e-3;
  const SimulationResult result = simulate(*powertrain, setup, fuel, options);
  const Eigen::VectorXd& unit = table.gears[gear].kinematics.body_speeds;
  double worst = 0.0;
  for (const SimulationSample& s : result.samples) {
    const double w_in = s.body_speeds[powertrain->gearbox().input];
    worst = std::max(worst, (s.body_speeds - w_in * unit).cwiseAbs().maxCoeff() / std::abs(w_in));
  }
  EXPECT_LE(worst, 1e-10);
  EXPECT_GT(result.samples.back().wheel_speed, op.wheel_speed);  // it did accelerate
}

TEST_F(SimulationTest, OneTwoShiftSynchronisesAndEndsInGearTwo) {
  const Shift& up = shift("1", "2");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
  ShiftProfileOptions profile;
  profile.cut_fuel = true;
  const ControlHistory history = shiftProfile(*powertrain, up, op, profile);
  SimulationOptions options;
  options.duration = 1.5;
  const SimulationResult result = simulate(*powertrain, shiftSetup(up, op), history, options);
  ASSERT_TRUE(result.synchronised);
  EXPECT_GT(result.sync_times[0], 0.0);
  EXPECT_EQ(result.phases.back().label, "gear 2");
  const Eigen::VectorXd& unit = table.gears[up.to].kinematics.body_speeds;
  const SimulationSample& last = result.samples.back();
  const double w_in = last.body_speeds[powertrain->gearbox().input];
  EXPECT_LE((last.body_speeds - w_in * unit).cwiseAbs().maxCoeff(), 1e-9 * w_in);
  // The on-coming element's slip is zero from the synchronisation on.
  const int K3 = powertrain->gearbox().findElement("K3");
  EXPECT_LE(std::abs(last.element_slips[K3]), 1e-9 * w_in);
}

TEST_F(SimulationTest, Rk4AgreesWithTheAdaptiveIntegrator) {
  const Shift& up = shift("1", "2");
  const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, 6.0);
  const ControlHistory history = shiftProfile(*powertrain, up, op, ShiftProfileOptions{});
  SimulationOptions rk4;
  rk4.duration = 0.3;
  rk4.step = 1e-4;
  SimulationOptions adaptive = rk4;
  adaptive.integrator = Integrator::Adaptive;
  adaptive.relative_tolerance = adaptive.absolute_tolerance = 1e-10;
  const SimulationResult a = simulate(*powertrain, shiftSetup(up, op), history, rk4);
  const SimulationResult b = simulate(*powertrain, shiftSetup(up, op), history, adaptive);
  EXPECT_NEAR(a.samples.back().t, b.samples.back().t, 1e-12);
  EXPECT_LE((a.samples.back().body_speeds - b.samples.back().body_speeds).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(a.samples.back().engine_speed, b.samples.back().engine_speed, 1e-6);
  EXPECT_LT(b.steps, a.steps);
}

TEST_F(SimulationTest, EnergyBalanceOverAShift) {
  for (const auto& [from, to, speed] :
       std::vector<std::tuple<std::string, std::string, double>>{{"1", "2", 6.0}, {"4", "5", 15.0}}) {
    SCOPED_TRACE(from + "-" + to);
    const Shift& up = shift(from, to);
    const OperatingPoint op = steadyOperatingPoint(*powertrain, up.from, speed);
    const ControlHistory history = shiftProfile(*powertrain, up, op, ShiftProfileOptions{});
    SimulationOptions options;
    options.integrator = Integrator::Adaptive;
    options.relative_tolerance = options.absolute_tolerance = 1e-11;
    options.duration = 1.0;
    const SimulationResult result = simulate(*powertrain, shiftSetup(up, op), history, options);
    EXPECT_TRUE(result.synchronised);
    EXPECT_GT(result.samples.back().energy.elements, 0.0);  // the slipping elements dissipated
    EXPECT_LE(result.energyResidualRelative(), 1e-6);
  }
}

}  // namespace
}  // namespace atshift
