#include <algorithm>
#include <cmath>

#include "atshift/simulation/simulator.hpp"

namespace atshift {

const char* toString(FrictionLaw law) { return law == FrictionLaw::Coulomb ? "coulomb" : "prescribed"; }

const char* toString(FrictionEventKind kind) {
  switch (kind) {
    case FrictionEventKind::Stick: return "stick";
    case FrictionEventKind::Breakaway: return "breakaway";
    case FrictionEventKind::Reversal: return "reversal";
  }
  return "?";
}

double SimulationResult::energyResidual() const {
  if (samples.empty()) return 0.0;
  const SimulationSample& last = samples.back();
  return last.energy.engine - last.energy.losses() - (last.stored_energy - samples.front().stored_energy);
}

double SimulationResult::energyResidualRelative() const {
  if (samples.empty()) return 0.0;
  const EnergyAccount& e = samples.back().energy;
  const double scale = std::max({std::abs(e.engine), std::abs(e.friction), std::abs(e.converter), std::abs(e.elements),
                                 std::abs(e.damping), std::abs(e.road),
                                 std::abs(samples.back().stored_energy - samples.front().stored_energy), 1e-300});
  return std::abs(energyResidual()) / scale;
}

Eigen::VectorXd negativeDissipation(const SimulationResult& result) { return result.element_negative_dissipation; }

}  // namespace atshift
