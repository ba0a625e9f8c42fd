#include "atshift/optimization/powertrain_limits.hpp"

#include <algorithm>

namespace atshift {

std::vector<ocp::OutputBound> powertrainLimits(const PowertrainDynamics& model, int offset,
                                               const std::vector<int>& own_capacity) {
  const Powertrain& pt = model.powertrain();
  const OutputLayout& y = model.outputs();
  std::vector<ocp::OutputBound> bounds;
  bounds.push_back({offset + y.fullLoadMargin(), -ocp::kInfinity, 0.0});
  // The speed ratio is a function of the speeds alone (state_only).
  bounds.push_back({offset + y.speedRatio(), pt.torque_converter.phiMin(), pt.torque_converter.phiMax(), true});
  for (int l = 0; l < y.L; ++l) {
    const int element = model.locked()[l];
    if (std::find(own_capacity.begin(), own_capacity.end(), element) != own_capacity.end()) continue;
    const double cap = pt.gearbox().elements[element].capacity;
    bounds.push_back({offset + y.reactionTorque(l), -cap, cap});
  }
  return bounds;
}

std::vector<ocp::OutputBound> loadLimits(const PowertrainDynamics& model, int offset) {
  const Powertrain& pt = model.powertrain();
  const OutputLayout& y = model.outputs();
  std::vector<ocp::OutputBound> bounds;
  if (const auto& shaft = pt.driveline.parameters().shaft_torque_limit)
    bounds.push_back({offset + y.wheelTorque(), -*shaft, *shaft, true, true, 1.0 / *shaft});
  for (int j = 0; j < y.m; ++j)
    if (const auto& limit = pt.gearbox().gearsets[j].tooth_force_limit)
      bounds.push_back({offset + y.toothForce(j), -*limit, *limit, false, true, 1.0 / *limit});
  return bounds;
}

namespace {
bool anyToothForceLimit(const Gearbox& box) {
  return std::any_of(box.gearsets.begin(), box.gearsets.end(),
                     [](const Gearset& set) { return set.tooth_force_limit.has_value(); });
}
}  // namespace

bool hasLoadLimits(const Powertrain& pt) {
  return pt.driveline.parameters().shaft_torque_limit.has_value() || anyToothForceLimit(pt.gearbox());
}

Powertrain withoutLoadLimits(const Powertrain& powertrain) {
  Powertrain pt = powertrain;
  DrivelineParameters driveline = pt.driveline.parameters();
  driveline.shaft_torque_limit.reset();
  driveline.shaft_torque_limit_line = 0;
  pt.driveline = DrivelineModel(driveline);
  if (anyToothForceLimit(pt.gearbox())) {
    Gearbox gearbox = pt.gearbox();
    for (Gearset& set : gearbox.gearsets) {
      set.tooth_force_limit.reset();
      set.tooth_force_limit_line = 0;
    }
    pt.setGearbox(std::move(gearbox));
  }
  return pt;
}

ocp::OutputBound slipDirection(const PowertrainDynamics& model, int offset, int slipping, double sigma, double largest) {
  const int index = offset + model.outputs().slip(slipping);
  return sigma > 0 ? ocp::OutputBound{index, 0.0, largest, true} : ocp::OutputBound{index, -largest, 0.0, true};
}

}  // namespace atshift
