#pragma once
// VehicleModel: longitudinal vehicle dynamics at the wheels, docs/model.md §10 (the paper's (22)),
// extended with a road grade theta (the paper drives on a level road, theta = 0).
//
// Variables and units: wheel speed w_w [rad/s], wheel torque T_w [N·m] (from the drive
// shaft, (19)), grade angle theta [rad] (positive uphill; a grade in percent p gives
// theta = atan(p/100), see units.hpp).
//
//   road load      T_load(w_w, theta) = ½·rho·c_d·A·w_w²·r_w³ + m·g·(c_r·cos theta + sin theta)·r_w
//   dynamics (22)  (m·r_w² + J_w)·dw_w/dt = T_w − T_load(w_w, theta)
//
//   dT_load/dw_w = rho·c_d·A·r_w³·w_w,   d²T_load/dw_w² = rho·c_d·A·r_w³.
//
// The drag term keeps the paper's w_w² (not w_w·|w_w|), which is smooth everywhere and right
// for forward motion (w_w >= 0), the only motion a shift scenario has. Rolling resistance is
// applied with a fixed sign, also valid for forward motion only. No workspace, no allocation.

#include "atshift/numerics/derivatives.hpp"

namespace atshift {

/// The `vehicle:` section of a powertrain file.
struct VehicleParameters {
  double mass = 0.0;                ///< m [kg]
  double wheel_radius = 0.0;        ///< r_w [m]
  double wheel_inertia = 0.0;       ///< J_w [kg·m²], all driven wheels
  double frontal_area = 0.0;        ///< A [m²]
  double drag_coefficient = 0.0;    ///< c_d [-]
  double rolling_resistance = 0.0;  ///< c_r [-]
  double air_density = 0.0;         ///< rho [kg/m³]
  double gravity = 0.0;             ///< g [m/s²]
};

class VehicleModel {
 public:
  /// Validates against parameter_limits.hpp (std::invalid_argument).
  explicit VehicleModel(const VehicleParameters& parameters);

  const VehicleParameters& parameters() const { return p_; }

  /// m·r_w² + J_w [kg·m²], the inertia seen at the wheel.
  double effectiveInertia() const { return effective_inertia_; }

  /// Wheel speed [rad/s] at vehicle speed v [km/h] (rolling without slip), and back.
  double wheelSpeedFromKmh(double speed_kmh) const;
  double speedKmhFromWheelSpeed(double w_w) const;

  /// T_load(w_w, theta) with derivatives with respect to w_w. In steady driving this is the
  /// wheel torque the drive shaft must carry.
  Derivatives1D roadLoadTorque(double w_w, double grade_angle = 0.0) const;

  /// dw_w/dt = (T_w − T_load)/(m·r_w² + J_w), (22): the one place the equation is written.
  /// It is linear in the two torques, so PowertrainDynamics, which takes T_load as a
  /// primitive of its own, builds its rows from it (with unit or zero torques);
  /// wheelAcceleration() and roadLoadRate() evaluate it with the road load of w_w.
  double accelerationFromTorques(double wheel_torque, double road_load) const {
    return (wheel_torque - road_load) / effective_inertia_;
  }

  /// dw_w/dt (22) with derivatives with respect to (T_w, w_w).
  Derivatives<2> wheelAcceleration(double wheel_torque, double w_w,
                                   double grade_angle = 0.0) const;

  /// dT_load/dt = h'(w_w)·dw_w/dt along the motion (the road load's share of the jerk), with
  /// derivatives with respect to (T_w, w_w). h is quadratic in w_w, so its third derivative is 0.
  Derivatives<2> roadLoadRate(double wheel_torque, double w_w, double grade_angle = 0.0) const;

 private:
  VehicleParameters p_;
  double effective_inertia_ = 0.0;
  double drag_factor_ = 0.0;  ///< ½·rho·c_d·A·r_w³
};

}  // namespace atshift
