#include "atshift/gearbox/gearbox_model.hpp"

#include <utility>

namespace atshift {

GearboxModel::GearboxModel(Gearbox gearbox)
    : gearbox_(std::move(gearbox)), assembly_(assembleGearbox(gearbox_)), table_(buildGearTable(gearbox_, assembly_)) {}

const ReducedGearbox& GearboxModel::reducedGearbox(const std::vector<int>& locked) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  auto found = reduced_.find(locked);
  if (found == reduced_.end())
    found = reduced_.emplace(locked, std::make_unique<const ReducedGearbox>(gearbox_, assembly_, locked)).first;
  return *found->second;
}

int GearboxModel::reducedGearboxCount() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(reduced_.size());
}

}  // namespace atshift
