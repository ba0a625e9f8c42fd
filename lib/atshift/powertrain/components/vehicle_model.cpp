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
  const double inv = 1.0 / effective_inertia_;
  Derivatives<2> out;
  out.value = (wheel_torque - load.value) * inv;
  out.gradient << inv, -load.first * inv;
  out.hessian << 0.0, 0.0, 0.0, -load.second * inv;
  return out;
}

}  // namespace atshift
