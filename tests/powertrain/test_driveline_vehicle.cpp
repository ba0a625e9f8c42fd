// DrivelineModel (19)–(21), VehicleModel (22) with grade, and the driveline state equations.

#include <gtest/gtest.h>

#include <cmath>

#include "atshift/powertrain/components/driveline.hpp"
#include "atshift/powertrain/components/driveline_dynamics.hpp"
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
  EXPECT_DOUBLE_EQ(shaft.finalDriveTorque(x, w_out, w_w), t_w / 20.0);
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

TEST(DrivelineDynamics, StateEquationsAndJacobianMatchCentralDifferences) {
  const DrivelineModel shaft(testing::referenceDriveline());
  const VehicleModel car(testing::referenceVehicle());
  const double theta = gradeAngleFromPercent(5.0);
  // Variables (x_flex, w_w, w_out), as the Jacobian's columns.
  const Eigen::Vector3d z(3e-3, 2.0, 41.0), scales(2e-2, 2.0, 41.0);
  const auto f = [&](const Eigen::Vector3d& v) {
    Eigen::Vector2d xdot;
    drivelineDynamics(shaft, car, v.head<2>(), v(2), theta, xdot);
    return xdot;
  };
  const Eigen::Vector2d xdot = f(z);
  EXPECT_DOUBLE_EQ(xdot(0), shaft.torsionRate(z(2), z(1)));
  EXPECT_DOUBLE_EQ(xdot(1), car.wheelAcceleration(shaft.wheelTorque(z(0), z(2), z(1)), z(1), theta).value);

  // The Jacobian is written into a block of a larger matrix through Eigen::Ref.
  Eigen::MatrixXd big = Eigen::MatrixXd::Constant(5, 7, 99.0);
  const double f1_ww = drivelineDynamicsJacobian(shaft, car, z.head<2>(), z(2), theta, big.block<2, 3>(1, 2));
  const Eigen::Matrix<double, 2, 3> jac = big.block<2, 3>(1, 2);
  EXPECT_EQ(big(0, 0), 99.0);
  EXPECT_EQ(big(3, 5), 99.0);
  testing::DifferenceChecker checker("driveline state equations");
  checker.jacobianOf<3>("d(x_flex, w_w)'/d(x_flex, w_w, w_out)", f, z, scales, jac);
  // Second derivative of the wheel-speed row with respect to w_w.
  const auto dfdww = [&](double w) {
    Eigen::Matrix<double, 2, 3> j;
    drivelineDynamicsJacobian(shaft, car, Eigen::Vector2d(z(0), w), z(2), theta, j);
    return j(1, 1);
  };
  checker.derivative("d2(dw_w/dt)/dw_w2", dfdww, z(1), z(1), f1_ww);
  EXPECT_TRUE(checker.notVacuous());
  EXPECT_LT(f1_ww, 0.0);
}

}  // namespace
}  // namespace atshift
