#pragma once
// DrivelineModel: final drive and flexible drive shaft, docs/model.md §10 (the paper's (19)–(21)).
//
// Variables and units: shaft torsion x_flex [rad], transmission output speed w_out [rad/s]
// (the paper's w_7), wheel speed w_w [rad/s], torques [N·m].
//
//   wheel torque (19)        T_w = k·x_flex + c·(w_out/gamma_fd − w_w)
//   final-drive torque (20)  T_f = T_w / gamma_fd   (loads the output body with −T_f, the
//                                                    paper's (15))
//   torsion rate (21)        dx_flex/dt = w_out/gamma_fd − w_w
//
// Everything is linear: gradients are constant and Hessians zero. In steady operation
// (dx_flex/dt = 0) w_out = gamma_fd·w_w, the damping term vanishes and x_flex = T_w/k.
// The shaft mode is the stiff part of the powertrain: it bounds the integrator step of the
// shift optimiser (docs/model.md §17). No workspace, no allocation.

#include <optional>

#include "atshift/numerics/derivatives.hpp"

namespace atshift {

/// The `driveline:` section of a powertrain file.
struct DrivelineParameters {
  double final_drive = 0.0;      ///< gamma_fd [-], > 0
  double shaft_stiffness = 0.0;  ///< k [N·m/rad], > 0
  double shaft_damping = 0.0;    ///< c [N·m·s/rad], >= 0
  /// The largest |T_w| (19) [N·m] a shift may put on the drive shaft: a path constraint of the
  /// torque-controlled shift problems where given (docs/model.md §15, "Load limits"); empty: no
  /// limit (the paper's problem). Optional key `shaft_torque_limit`, > 0 and finite.
  std::optional<double> shaft_torque_limit;
  int shaft_torque_limit_line = 0;  ///< its line in the powertrain file (0: built in code)
};

class DrivelineModel {
 public:
  /// Validates against parameter_limits.hpp (std::invalid_argument).
  explicit DrivelineModel(const DrivelineParameters& parameters);

  const DrivelineParameters& parameters() const { return p_; }
  double finalDrive() const { return p_.final_drive; }
  double stiffness() const { return p_.shaft_stiffness; }
  double damping() const { return p_.shaft_damping; }

  /// T_w (19).
  double wheelTorque(double x_flex, double w_out, double w_w) const {
    return p_.shaft_stiffness * x_flex + p_.shaft_damping * (w_out / p_.final_drive - w_w);
  }
  /// dT_w/d(x_flex, w_out, w_w) = (k, c/gamma_fd, −c); the Hessian is zero.
  Derivatives<3> wheelTorqueDerivatives(double x_flex, double w_out, double w_w) const;

  /// T_f (20): the torque the final drive returns onto the transmission output, lossless,
  /// linear in T_w (PowertrainDynamics takes its coefficient, finalDriveTorque(1)).
  double finalDriveTorque(double wheel_torque) const { return wheel_torque / p_.final_drive; }
  /// dx_flex/dt (21); d/d(w_out, w_w) = (1/gamma_fd, −1).
  double torsionRate(double w_out, double w_w) const { return w_out / p_.final_drive - w_w; }
  /// The same, with its gradient with respect to (w_out, w_w); the Hessian is zero.
  Derivatives<2> torsionRateDerivatives(double w_out, double w_w) const;

  /// Steady operation: the output speed that turns the wheels at w_w, and the torsion that
  /// carries wheel torque T_w.
  double steadyOutputSpeed(double w_w) const { return p_.final_drive * w_w; }
  double steadyTorsion(double wheel_torque) const { return wheel_torque / p_.shaft_stiffness; }

 private:
  DrivelineParameters p_;
};

}  // namespace atshift
