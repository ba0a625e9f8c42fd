#include "atshift/powertrain/components/driveline.hpp"

#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift {

DrivelineModel::DrivelineModel(const DrivelineParameters& parameters) : p_(parameters) {
  requireWithinLimit(p_.final_drive, limits::kFinalDrive, "driveline.final_drive");
  requireWithinLimit(p_.shaft_stiffness, limits::kShaftStiffness, "driveline.shaft_stiffness");
  requireWithinLimit(p_.shaft_damping, limits::kShaftDamping, "driveline.shaft_damping");
  if (p_.shaft_torque_limit)
    requireWithinLimit(*p_.shaft_torque_limit, limits::kShaftTorqueLimit, "driveline.shaft_torque_limit");
}

Derivatives<3> DrivelineModel::wheelTorqueDerivatives(double x_flex, double w_out,
                                                      double w_w) const {
  Derivatives<3> out;
  out.value = wheelTorque(x_flex, w_out, w_w);
  out.gradient << p_.shaft_stiffness, p_.shaft_damping / p_.final_drive, -p_.shaft_damping;
  return out;  // hessian stays zero
}

Derivatives<2> DrivelineModel::torsionRateDerivatives(double w_out, double w_w) const {
  Derivatives<2> out;
  out.value = torsionRate(w_out, w_w);
  out.gradient << 1.0 / p_.final_drive, -1.0;
  return out;  // hessian stays zero
}

}  // namespace atshift
