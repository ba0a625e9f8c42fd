// DrivelineModel (19)–(21), VehicleModel (22) with grade and the road load's rate.

#include <gtest/gtest.h>

#include <cmath>

#include "atshift/powertrain/components/driveline.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/components/vehicle_model.hpp"
#include "reference_parameters.hpp"
#include "support/finite_difference.hpp"

namespace atshift {
namespace {

TEST(Driveline, ShaftEquationsNineteenToTwentyOne) {
  const DrivelineModel shaft(testing::referenceDriveline());
  const double x = 2e-3, w_out = 45.0, w_w = 2.1;
  const double t_w = 1.2e6 * x + 2.0e4 * (w_out / 20.0 - w_w);
  EXPECT_DOUBLE_EQ(shaft.wheelTorque(x, w_out, w_w), t_w);
  EXPECT_DOUBLE_EQ(shaft.finalDriveTorque(t_w), t_w / 20.0);
  EXPECT_DOUBLE_EQ(shaft.torsionRate(w_out, w_w), w_out / 20.0 - w_w);
  // Steady operation: no twist rate, the torsion alone carries the torque.
  EXPECT_DOUBLE_EQ(shaft.torsionRate(shaft.steadyOutputSpeed(w_w), w_w), 0.0);
  EXPECT_DOUBLE_EQ(shaft.wheelTorque(shaft.steadyTorsion(5000.0), shaft.steadyOutputSpeed(w_w), w_w), 5000.0);
}

TEST(Driveline, WheelTorqueGradientMatchesCentralDifferences) {
  const DrivelineModel shaft(testing::referenceDriveline());
  const Eigen::Vector3d x(2e-3, 45.0, 2.1), scales(2e-2, 45.0, 2.1);
  const Derivatives<3> d = shaft.wheelTorqueDerivatives(x(0), x(1), x(2));
  testing::DifferenceChecker checker("wheel torque gradient");
  checker.gradient<3>("T_w", [&](const Eigen::Vector3d& v) { return shaft.wheelTorque(v(0), v(1), v(2)); }, x, scales,
                      d.gradient);
  EXPECT_TRUE(checker.notVacuous());
  EXPECT_TRUE(d.hessian.isZero());
}

TEST(Vehicle, RoadLoadOnLevelRoadIsTwentyTwo) {
  const VehicleModel car(testing::referenceVehicle());
  const double w = 5.0;
  const double expected = 0.5 * 1.2 * 0.7 * 11.0 * w * w * std::pow(0.85, 3) + 70000 * 9.81 * 0.03 * 0.85;
  EXPECT_NEAR(car.roadLoadTorque(w).value, expected, 1e-9);
  EXPECT_NEAR(car.effectiveInertia(), 70000 * 0.85 * 0.85 + 1500, 1e-9);
  const double t_w = 30000.0;
  EXPECT_NEAR(car.wheelAcceleration(t_w, w).value, (t_w - expected) / car.effectiveInertia(), 1e-12);
}

TEST(Vehicle, GradeAddsTheSlopeForce) {
  const VehicleModel car(testing::referenceVehicle());
  const double theta = gradeAngleFromPercent(10.0);
  EXPECT_NEAR(theta, std::atan(0.1), 1e-15);
  const double w = 3.0;
  const double drag = 0.5 * 1.2 * 0.7 * 11.0 * w * w * std::pow(0.85, 3);
  const double expected = drag + 70000 * 9.81 * (0.03 * std::cos(theta) + std::sin(theta)) * 0.85;
  EXPECT_NEAR(car.roadLoadTorque(w, theta).value, expected, 1e-9);
  // Downhill steep enough, the load is negative (the vehicle is pushed).
  EXPECT_LT(car.roadLoadTorque(w, gradeAngleFromPercent(-10.0)).value, 0.0);
  // Grade 0 is the paper's level road.
  EXPECT_DOUBLE_EQ(car.roadLoadTorque(w, 0.0).value, car.roadLoadTorque(w).value);
}

TEST(Vehicle, SpeedConversions) {
  const VehicleModel car(testing::referenceVehicle());
  EXPECT_NEAR(car.wheelSpeedFromKmh(6.0), 6.0 / 3.6 / 0.85, 1e-15);
  EXPECT_NEAR(car.speedKmhFromWheelSpeed(car.wheelSpeedFromKmh(15.0)), 15.0, 1e-12);
}

TEST(Vehicle, DerivativesMatchCentralDifferences) {
  const VehicleModel car(testing::referenceVehicle());
  testing::DifferenceChecker checker("vehicle derivatives");
  for (double grade : {-8.0, 0.0, 12.0}) {
    const double theta = gradeAngleFromPercent(grade);
    for (double w = 0.3; w < 40.0; w *= 1.7) {
      const std::string at = "grade " + std::to_string(grade) + ", w_w " + std::to_string(w);
      const Derivatives1D load = car.roadLoadTorque(w, theta);
      checker.derivative(at + ", load'", [&](double v) { return car.roadLoadTorque(v, theta).value; }, w, w, load.first);
      checker.derivative(at + ", load''", [&](double v) { return car.roadLoadTorque(v, theta).first; }, w, w, load.second);
      const Eigen::Vector2d x(25000.0, w), scales(25000.0, w);
      const auto eval = [&](const Eigen::Vector2d& v) { return car.wheelAcceleration(v(0), v(1), theta); };
      const Derivatives<2> d = eval(x);
      checker.gradient<2>(at + ", dw_w/dt", [&](const Eigen::Vector2d& v) { return eval(v).value; }, x, scales, d.gradient);
      checker.jacobianOf<2>(at + ", dw_w/dt Hessian", [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(eval(v).gradient); },
                            x, scales, d.hessian);
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(Vehicle, AccelerationFromTorquesIsTheEquationTwentyTwo) {
  const VehicleModel car(testing::referenceVehicle());
  const double M = 70000 * 0.85 * 0.85 + 1500;
  EXPECT_NEAR(car.accelerationFromTorques(30000.0, 12000.0), 18000.0 / M, 1e-15 * 18000.0 / M);
  EXPECT_NEAR(car.accelerationFromTorques(0.0, 1.0), -1.0 / M, 1e-15 / M);
  const double w = 4.0, t_w = 25000.0;
  EXPECT_DOUBLE_EQ(car.wheelAcceleration(t_w, w).value, car.accelerationFromTorques(t_w, car.roadLoadTorque(w).value));
}

// dT_load/dt = h'(w_w)·dw_w/dt: its value against the two component functions it combines, its
// gradient and Hessian in (T_w, w_w) against central differences.
TEST(Vehicle, RoadLoadRateIsTheChainRuleAndMatchesCentralDifferences) {
  const VehicleModel car(testing::referenceVehicle());
  testing::DifferenceChecker checker("road-load rate");
  for (double grade : {-8.0, 0.0, 12.0}) {
    const double theta = gradeAngleFromPercent(grade);
    for (double w = 0.3; w < 40.0; w *= 1.7) {
      const std::string at = "grade " + std::to_string(grade) + ", w_w " + std::to_string(w);
      const Eigen::Vector2d x(25000.0, w), scales(25000.0, w);
      const auto eval = [&](const Eigen::Vector2d& v) { return car.roadLoadRate(v(0), v(1), theta); };
      const Derivatives<2> d = eval(x);
      EXPECT_NEAR(d.value, car.roadLoadTorque(w, theta).first * car.wheelAcceleration(x(0), w, theta).value,
                  1e-12 * std::abs(d.value) + 1e-300) << at;
      checker.gradient<2>(at + ", rate", [&](const Eigen::Vector2d& v) { return eval(v).value; }, x, scales, d.gradient);
      checker.jacobianOf<2>(at + ", rate Hessian", [&](const Eigen::Vector2d& v) { return Eigen::Vector2d(eval(v).gradient); },
                            x, scales, d.hessian);
    }
  }
  EXPECT_TRUE(checker.notVacuous());
}

}  // namespace
}  // namespace atshift
