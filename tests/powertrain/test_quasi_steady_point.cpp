// Quasi-steady points (quasi_steady_point.hpp): the state moves as one rigid body, f(x, u) =
// a·[w_e, w_t, 0, w_w]/w_w to round-off; a agrees with the power balance of the rigid motion,
// written here from the components (an independent closed form); with the steady fuel the
// point is the steady point; pedal 0 decelerates, more fuel than the steady point accelerates;
// the full-load cap and bad inputs are reported.
#include <gtest/gtest.h>

#include <cmath>

#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

using QuasiSteadyPoint = testing::ReferencePowertrainTest;

TEST_F(QuasiSteadyPoint, WithTheSteadyFuelItIsTheSteadyPoint) {
  for (const auto& [gear, speed] : {std::pair<const char*, double>{"1", 6.0}, {"4", 15.0}, {"7", 30.0}}) {
    SCOPED_TRACE(gear);
    const int g = powertrain->gearbox().findGear(gear);
    const OperatingPoint steady = steadyOperatingPoint(*powertrain, g, speed);
    const OperatingPoint quasi = quasiSteadyOperatingPoint(*powertrain, g, speed, steady.fuel);
    EXPECT_NEAR(quasi.engine_speed, steady.engine_speed, 1e-9 * steady.engine_speed);
    EXPECT_NEAR(quasi.torsion, steady.torsion, 1e-8 * std::abs(steady.torsion));
    EXPECT_NEAR(quasi.acceleration, 0.0, 1e-9);
    EXPECT_FALSE(quasi.full_load);
  }
}

TEST_F(QuasiSteadyPoint, TheStateMovesAsOneRigidBodyAndThePowerBalanceHolds) {
  const double r_w = powertrain->vehicle.parameters().wheel_radius;
  int points = 0;
  for (const char* gear : {"1", "2", "4", "6", "9"}) {
    const int g = powertrain->gearbox().findGear(gear);
    const PowertrainDynamics model = PowertrainDynamics::inGear(*powertrain, g);
    PowertrainDynamicsData data = model.createData();
    for (double speed : {6.0, 15.0, 30.0}) {
      for (double pedal : {0.0, 0.3, 0.6, 1.0}) {
        SCOPED_TRACE(std::string("gear ") + gear + ", " + std::to_string(speed) + " km/h, pedal " + std::to_string(pedal));
        OperatingPoint op;
        try {
          op = quasiSteadyOperatingPoint(*powertrain, g, speed, pedalFuel(*powertrain, pedal));
        } catch (const NoSteadyOperatingPoint&) {
          continue;  // out of the engine's range in this gear: checked elsewhere
        }
        ++points;
        model.calc(data, op.state, op.control);
        const Eigen::VectorXd f = data.f(model.nx());
        const double w_w = op.wheel_speed, a = op.wheel_acceleration;
        Eigen::VectorXd direction = op.state / w_w;
        direction[model.state().torsion()] = 0.0;
        const double scale = f.cwiseAbs().maxCoeff() + std::abs(a) * direction.cwiseAbs().maxCoeff() + 1e-9;
        EXPECT_LE((f - a * direction).cwiseAbs().maxCoeff(), 1e-9 * scale) << f.transpose();
        EXPECT_NEAR(op.acceleration, a * r_w, 1e-15 * std::abs(a * r_w) + 1e-300);
        EXPECT_GE(powertrain->engine.fullLoadMargin(op.engine_speed, op.fuel).value, -1e-9 * std::abs(op.indicated_torque));
        // Power balance of the rigid motion: a·(sum of J w² + M w_w²)/w_w = net power in.
        const double w_e = op.engine_speed, w_t = op.turbine_speed;
        double inertia_sum = (powertrain->engine.inertia() + powertrain->torque_converter.pumpInertia()) * w_e * w_e +
                             powertrain->vehicle.effectiveInertia() * w_w * w_w;
        for (int i = 0; i < powertrain->gearbox().numBodies(); ++i)
          inertia_sum += powertrain->gearbox().bodies[i].inertia * op.body_speeds[i] * op.body_speeds[i];
        const double power = (op.indicated_torque - op.friction_torque - op.pump_torque) * w_e + op.turbine_torque * w_t -
                             powertrain->vehicle.roadLoadTorque(w_w).value * w_w;
        const double flows = std::abs(op.indicated_torque * w_e) + std::abs(op.turbine_torque * w_t);
        EXPECT_NEAR(a * inertia_sum / w_w, power, 1e-9 * flows);
        // Pedal 0 is a power-off point: the vehicle slows down.
        if (pedal == 0.0) {
          EXPECT_LT(a, 0.0);
        }
      }
    }
  }
  EXPECT_GE(points, 30);
}

TEST_F(QuasiSteadyPoint, MoreFuelThanTheSteadyPointAcceleratesAndFullLoadCaps) {
  const int g = powertrain->gearbox().findGear("2");
  const OperatingPoint steady = steadyOperatingPoint(*powertrain, g, 10.0);
  const OperatingPoint more = quasiSteadyOperatingPoint(*powertrain, g, 10.0, 1.5 * steady.fuel);
  const OperatingPoint less = quasiSteadyOperatingPoint(*powertrain, g, 10.0, 0.5 * steady.fuel);
  EXPECT_GT(more.acceleration, 0.0);
  EXPECT_LT(less.acceleration, 0.0);
  EXPECT_GT(more.engine_speed, steady.engine_speed);  // the converter slips more under more torque
  // Pedal 1 demands fuel_max, more than the full-load curve allows at this engine speed: the
  // fuel is capped there (margin zero), and the point accelerates hardest.
  const OperatingPoint full = quasiSteadyOperatingPoint(*powertrain, g, 10.0, pedalFuel(*powertrain, 1.0));
  EXPECT_GE(full.acceleration, more.acceleration);
  ASSERT_TRUE(full.full_load);
  EXPECT_LT(full.fuel, powertrain->engine.fuelMax());
  EXPECT_NEAR(powertrain->engine.fullLoadMargin(full.engine_speed, full.fuel).value, 0.0, 1e-9 * full.indicated_torque);
}

TEST_F(QuasiSteadyPoint, BadPedalAndFuelAreRejected) {
  EXPECT_THROW(pedalFuel(*powertrain, -0.01), std::invalid_argument);
  EXPECT_THROW(pedalFuel(*powertrain, 1.01), std::invalid_argument);
  EXPECT_THROW(pedalFuel(*powertrain, std::nan("")), std::invalid_argument);
  const int g = powertrain->gearbox().findGear("2");
  EXPECT_THROW(quasiSteadyOperatingPoint(*powertrain, g, 10.0, 1.01 * powertrain->engine.fuelMax()), NoSteadyOperatingPoint);
  EXPECT_THROW(quasiSteadyOperatingPoint(*powertrain, g, 10.0, -1.0), NoSteadyOperatingPoint);
  // Gear 1 at 120 km/h: the turbine would turn faster than the engine may.
  EXPECT_THROW(quasiSteadyOperatingPoint(*powertrain, powertrain->gearbox().findGear("1"), 120.0, 50.0), NoSteadyOperatingPoint);
}

}  // namespace
}  // namespace atshift
