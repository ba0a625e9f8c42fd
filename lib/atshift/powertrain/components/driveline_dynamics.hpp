#pragma once
// The driveline's two state equations, (21) and (22), on the state vector
//
//     x = [x_flex, w_w]     (shaft torsion [rad], wheel speed [rad/s])
//
// driven by the transmission output speed w_out [rad/s], on a road of grade angle theta:
//
//     f(x, w_out) = [ w_out/gamma_fd − w_w ,
//                     (T_w(x_flex, w_out, w_w) − T_load(w_w, theta)) / (m·r_w² + J_w) ]
//
// and the torque T_f (20) the driveline returns onto the transmission output. This is the
// block the shift dynamics stack under the transmission and engine states. Outputs are
// written through Eigen::Ref so a caller can hand in a segment of its own state derivative
// and a block of its own Jacobian; nothing is allocated.

#include <Eigen/Core>

#include "atshift/powertrain/components/driveline.hpp"
#include "atshift/powertrain/components/vehicle_model.hpp"

namespace atshift {

struct DrivelineState {
  static constexpr int kTorsion = 0;     ///< x_flex
  static constexpr int kWheelSpeed = 1;  ///< w_w
  static constexpr int kSize = 2;
};

/// xdot = f(x, w_out); returns T_f (20).
double drivelineDynamics(const DrivelineModel& driveline, const VehicleModel& vehicle,
                         const Eigen::Ref<const Eigen::Vector2d>& x, double w_out,
                         double grade_angle, Eigen::Ref<Eigen::Vector2d> xdot);

/// Jacobian of f with respect to (x_flex, w_w, w_out), written into a 2×3 block. Returns the
/// only non-zero second derivative of f: d²f_1/dw_w² = −(d²T_load/dw_w²)/(m·r_w² + J_w).
/// (T_f is linear: its gradient is DrivelineModel::wheelTorqueDerivatives()/gamma_fd.)
double drivelineDynamicsJacobian(const DrivelineModel& driveline, const VehicleModel& vehicle,
                                 const Eigen::Ref<const Eigen::Vector2d>& x, double w_out,
                                 double grade_angle,
                                 Eigen::Ref<Eigen::Matrix<double, 2, 3>> jacobian);

}  // namespace atshift
