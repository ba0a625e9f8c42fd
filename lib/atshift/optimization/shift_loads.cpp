#include "atshift/optimization/shift_loads.hpp"

#include <algorithm>
#include <cmath>

#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift {

namespace {
void raise(PeakLoad& peak, double value, double time) {
  if (std::abs(value) > peak.value) {
    peak.value = std::abs(value);
    peak.time = time;
  }
}
}  // namespace

ShiftLoads shiftLoads(const PowertrainDynamics& model, const SampledTrajectory& tr) {
  const Gearbox& box = model.powertrain().gearbox();
  const OutputLayout& y = model.outputs();
  ShiftLoads loads;
  loads.element_torque.assign(box.numElements(), PeakLoad{});
  loads.tooth_force.assign(box.numGearsets(), PeakLoad{});
  const int samples = static_cast<int>(tr.t.size());
  if (samples == 0 || tr.y.cols() != samples) return loads;
  const double w_out0 = tr.y(y.bodySpeed(box.output), 0);
  double w_out_min = w_out0, w_out_max = w_out0;
  loads.shaft_torque_min = loads.shaft_torque_max = tr.y(y.wheelTorque(), 0);
  for (int i = 0; i < samples; ++i) {
    const double t = tr.t[i];
    const double T_w = tr.y(y.wheelTorque(), i);
    raise(loads.shaft_torque, T_w, t);
    loads.shaft_torque_min = std::min(loads.shaft_torque_min, T_w);
    loads.shaft_torque_max = std::max(loads.shaft_torque_max, T_w);
    for (int l = 0; l < y.L; ++l) raise(loads.element_torque[model.locked()[l]], tr.y(y.reactionTorque(l), i), t);
    for (int k = 0; k < y.s; ++k) raise(loads.element_torque[model.slipping()[k]], tr.u(model.state().elementTorque(k), i), t);
    for (int j = 0; j < y.m; ++j) raise(loads.tooth_force[j], tr.y(y.toothForce(j), i), t);
    const double w_out = tr.y(y.bodySpeed(box.output), i);
    w_out_min = std::min(w_out_min, w_out);
    w_out_max = std::max(w_out_max, w_out);
  }
  loads.output_speed_drop = std::max(0.0, w_out0 - w_out_min);
  loads.output_speed_range = w_out_max - w_out_min;
  return loads;
}

}  // namespace atshift
