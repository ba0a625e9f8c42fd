#include "support/reference_powertrain.hpp"

#include <stdexcept>

#include "atshift/formats/powertrain_loader.hpp"
#include "support/test_paths.hpp"

namespace atshift::testing {

const Powertrain& sharedReferencePowertrain() {
  static const Powertrain powertrain = loadPowertrain(referencePowertrain());
  return powertrain;
}

const Shift& ReferencePowertrainTest::shift(const std::string& from, const std::string& to) const {
  const Shift* up = table.findUpshift(powertrain->gearbox(), from, to);
  if (up == nullptr) throw std::invalid_argument(from + "-" + to + " is not an upshift of the reference powertrain");
  return *up;
}

}  // namespace atshift::testing
