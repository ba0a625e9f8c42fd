#include "atshift/powertrain/components/driveline_dynamics.hpp"

namespace atshift {

double drivelineDynamics(const DrivelineModel& driveline, const VehicleModel& vehicle,
                         const Eigen::Ref<const Eigen::Vector2d>& x, double w_out,
                         double grade_angle, Eigen::Ref<Eigen::Vector2d> xdot) {
  const double x_flex = x(DrivelineState::kTorsion);
  const double w_w = x(DrivelineState::kWheelSpeed);
  const double t_w = driveline.wheelTorque(x_flex, w_out, w_w);
  xdot(DrivelineState::kTorsion) = driveline.torsionRate(w_out, w_w);
  xdot(DrivelineState::kWheelSpeed) = vehicle.wheelAcceleration(t_w, w_w, grade_angle).value;
  return t_w / driveline.finalDrive();
}

double drivelineDynamicsJacobian(const DrivelineModel& driveline, const VehicleModel& vehicle,
                                 const Eigen::Ref<const Eigen::Vector2d>& x, double w_out,
                                 double grade_angle,
                                 Eigen::Ref<Eigen::Matrix<double, 2, 3>> jacobian) {
  const double x_flex = x(DrivelineState::kTorsion);
  const double w_w = x(DrivelineState::kWheelSpeed);
  const Derivatives<3> t_w = driveline.wheelTorqueDerivatives(x_flex, w_out, w_w);  // (x, w_out, w_w)
  const Derivatives<2> accel = vehicle.wheelAcceleration(t_w.value, w_w, grade_angle);  // (T_w, w_w)
  // Row 0: dx_flex/dt = w_out/gamma_fd − w_w.
  jacobian(0, 0) = 0.0;
  jacobian(0, 1) = -1.0;
  jacobian(0, 2) = 1.0 / driveline.finalDrive();
  // Row 1: chain rule through T_w.
  jacobian(1, 0) = accel.gradient(0) * t_w.gradient(0);
  jacobian(1, 1) = accel.gradient(0) * t_w.gradient(2) + accel.gradient(1);
  jacobian(1, 2) = accel.gradient(0) * t_w.gradient(1);
  return accel.hessian(1, 1);
}

}  // namespace atshift
