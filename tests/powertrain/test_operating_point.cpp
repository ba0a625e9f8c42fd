// Steady operating points: f = 0, and the check values of the issue for the reference
// powertrain on a level road (computed independently from the same equations; within 1 %,
// the tables being interpolated).
#include <gtest/gtest.h>

#include <memory>

#include "atshift/core/input_error.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/numerics/units.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

class OperatingPointTest : public ::testing::Test {
 protected:
  void SetUp() override { powertrain = std::make_unique<Powertrain>(loadPowertrain(testing::referencePowertrain())); }
  int gear(const std::string& name) const { return powertrain->gearbox().findGear(name); }
  std::unique_ptr<Powertrain> powertrain;
};

void expectStationary(const Powertrain& powertrain, const OperatingPoint& op) {
  const PowertrainDynamics model = PowertrainDynamics::inGear(powertrain, op.gear, op.grade_percent);
  PowertrainDynamicsData data = model.createData();
  model.calc(data, op.state, op.control);
  const Eigen::VectorXd f = data.values.head(model.nx());
  EXPECT_LE(f.cwiseAbs().maxCoeff(), 1e-9) << f.transpose();
}

TEST_F(OperatingPointTest, ReferenceCheckValues) {
  const OperatingPoint g1 = steadyOperatingPoint(*powertrain, gear("1"), 6.0);
  EXPECT_NEAR(g1.engine_speed * kRadPerSecondToRpm, 1505.0, 0.01 * 1505.0);
  EXPECT_NEAR(g1.turbine_speed * kRadPerSecondToRpm, 1448.0, 0.01 * 1448.0);
  EXPECT_NEAR(g1.fuel, 39.6, 0.01 * 39.6);
  const OperatingPoint g2 = steadyOperatingPoint(*powertrain, gear("2"), 6.0);
  EXPECT_NEAR(g2.engine_speed * kRadPerSecondToRpm, 1115.0, 0.01 * 1115.0);
  EXPECT_NEAR(g2.fuel, 48.5, 0.01 * 48.5);
  const OperatingPoint g4 = steadyOperatingPoint(*powertrain, gear("4"), 15.0);
  EXPECT_NEAR(g4.engine_speed * kRadPerSecondToRpm, 1689.0, 0.01 * 1689.0);
}

TEST_F(OperatingPointTest, EveryDerivativeIsZero) {
  for (const auto& [name, speed, grade] : std::vector<std::tuple<std::string, double, double>>{
           {"1", 6.0, 0.0}, {"2", 6.0, 0.0}, {"4", 15.0, 0.0}, {"5", 15.0, 0.0}, {"3", 8.0, 3.0}, {"1", 4.0, 5.0}}) {
    SCOPED_TRACE("gear " + name);
    const OperatingPoint op = steadyOperatingPoint(*powertrain, gear(name), speed, grade);
    expectStationary(*powertrain, op);
    // Reactions match the lossless statics of the gear times the turbine torque.
    EXPECT_GT(op.fuel, 0.0);
    EXPECT_NEAR(op.turbine_torque, powertrain->torque_converter.turbineTorque(op.engine_speed, op.turbine_speed).value,
                1e-9 * op.turbine_torque);
  }
}

TEST_F(OperatingPointTest, UphillNeedsMoreFuel) {
  const OperatingPoint level = steadyOperatingPoint(*powertrain, gear("1"), 6.0, 0.0);
  const OperatingPoint hill = steadyOperatingPoint(*powertrain, gear("1"), 6.0, 4.0);
  EXPECT_GT(hill.fuel, level.fuel);
  EXPECT_GT(hill.wheel_torque, level.wheel_torque);
}

TEST_F(OperatingPointTest, ImpossiblePointsAreClearErrors) {
  // Gear 1 at 40 km/h: the turbine would turn far above the engine's speed range.
  try {
    steadyOperatingPoint(*powertrain, gear("1"), 40.0);
    FAIL() << "expected a NoSteadyOperatingPoint";
  } catch (const NoSteadyOperatingPoint& e) {
    // The library's own terms: the gear and the speed, the limit; no file (the CLI adds it).
    EXPECT_EQ(e.item(), "gear 1 at 40 km/h");
    EXPECT_EQ(e.detail().rfind("no steady operating point: ", 0), 0u) << e.detail();
    EXPECT_EQ(std::string(e.what()), e.item() + ": " + e.detail());
  }
  // A 60 % grade in gear 9 at 10 km/h: beyond what the engine can deliver.
  EXPECT_THROW(steadyOperatingPoint(*powertrain, gear("9"), 10.0, 60.0), NoSteadyOperatingPoint);
  EXPECT_THROW(steadyOperatingPoint(*powertrain, gear("1"), -3.0), NoSteadyOperatingPoint);
}

}  // namespace
}  // namespace atshift
