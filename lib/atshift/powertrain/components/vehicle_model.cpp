#include "atshift/powertrain/components/vehicle_model.hpp"

#include <cmath>

#include "atshift/powertrain/components/parameter_limits.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {

VehicleModel::VehicleModel(const VehicleParameters& parameters) : p_(parameters) {
  requireWithinLimit(p_.mass, limits::kVehicleMass, "vehicle.mass");
  requireWithinLimit(p_.wheel_radius, limits::kWheelRadius, "vehicle.wheel_radius");
  requireWithinLimit(p_.wheel_inertia, limits::kWheelInertia, "vehicle.wheel_inertia");
  requireWithinLimit(p_.frontal_area, limits::kFrontalArea, "vehicle.frontal_area");
  requireWithinLimit(p_.drag_coefficient, limits::kDragCoefficient, "vehicle.drag_coefficient");
  requireWithinLimit(p_.rolling_resistance, limits::kRollingResistance, "vehicle.rolling_resistance");
  requireWithinLimit(p_.air_density, limits::kAirDensity, "vehicle.air_density");
  requireWithinLimit(p_.gravity, limits::kGravity, "vehicle.gravity");
  const double r = p_.wheel_radius;
  effective_inertia_ = p_.mass * r * r + p_.wheel_inertia;
  drag_factor_ = 0.5 * p_.air_density * p_.drag_coefficient * p_.frontal_area * r * r * r;
}

double VehicleModel::wheelSpeedFromKmh(double speed_kmh) const {
  return speed_kmh * kKmhToMetrePerSecond / p_.wheel_radius;
}

double VehicleModel::speedKmhFromWheelSpeed(double w_w) const {
  return w_w * p_.wheel_radius / kKmhToMetrePerSecond;
}

Derivatives1D VehicleModel::roadLoadTorque(double w_w, double grade_angle) const {
  const double climbing = p_.mass * p_.gravity *
                          (p_.rolling_resistance * std::cos(grade_angle) + std::sin(grade_angle)) *
                          p_.wheel_radius;
  return Derivatives1D{drag_factor_ * w_w * w_w + climbing, 2.0 * drag_factor_ * w_w,
                       2.0 * drag_factor_};
}

Derivatives<2> VehicleModel::wheelAcceleration(double wheel_torque, double w_w,
                                               double grade_angle) const {
  const Derivatives1D load = roadLoadTorque(w_w, grade_angle);
  // Linear in the torques: d/dT_w = a(1, 0) = 1/M, d/dT_load = a(0, 1) = −1/M.
  const double per_load = accelerationFromTorques(0.0, 1.0);
  Derivatives<2> out;
  out.value = accelerationFromTorques(wheel_torque, load.value);
  out.gradient << accelerationFromTorques(1.0, 0.0), per_load * load.first;
  out.hessian << 0.0, 0.0, 0.0, per_load * load.second;
  return out;
}

Derivatives<2> VehicleModel::roadLoadRate(double wheel_torque, double w_w, double grade_angle) const {
  // h'(w_w)·a with a = (T_w − h(w_w))/M from (22); h is quadratic in w_w (h''' = 0), so
  //   d/dT_w = h'/M,  d/dw_w = (h''·(T_w − h) − h'²)/M,
  //   d²/dT_w² = 0,   d²/dT_w dw_w = h''/M,   d²/dw_w² = −3·h'·h''/M.
  const Derivatives1D load = roadLoadTorque(w_w, grade_angle);
  const double M = effective_inertia_;
  Derivatives<2> out;
  out.value = load.first * (wheel_torque - load.value) / M;
  out.gradient << load.first / M, (load.second * (wheel_torque - load.value) - load.first * load.first) / M;
  out.hessian << 0.0, load.second / M, load.second / M, -3.0 * load.first * load.second / M;
  return out;
}

}  // namespace atshift
