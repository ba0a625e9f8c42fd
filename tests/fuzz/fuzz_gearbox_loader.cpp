// libFuzzer target: parseGearbox(text, label) on arbitrary text (gearbox_loader.hpp).
//
// Oracle: the loader throws only InputError (one line naming the input), never another
// exception, never crashes (ASan, UBSan) or hangs. A gearbox it accepts must also be usable
// the way `atshift check`/`ratios`/`fit --out` use it: assembly, gear table (statics of every
// gear), lock analysis, every upshift's reduced gearbox factorised, and the writer's YAML must
// parse back to the same gearbox. A failure there is a finding too: the loader let through
// something the rest cannot handle.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/gearbox_writer.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "fuzz_support.hpp"

namespace {

using namespace atshift;

void useGearbox(const Gearbox& box) {
  try {
    const GearboxAssembly assembly = assembleGearbox(box);
    const GearTable table = buildGearTable(box, assembly);
    analyseLocks(box, {});
    for (const Shift& shift : table.upshifts) ReducedGearbox reduced(box, assembly, shift.locked);
    const Gearbox again = parseGearbox(gearboxToYaml(box, "round trip"), "round-trip.yaml");
    if (again.numBodies() != box.numBodies() || again.numGearsets() != box.numGearsets() ||
        again.numElements() != box.numElements() || again.numGears() != box.numGears())
      fuzz::finding("the writer's YAML parses to a different gearbox");
    const GearTable table_again = buildGearTable(again, assembleGearbox(again));
    for (std::size_t g = 0; g < table.gears.size(); ++g) {
      const double a = table.gears[g].kinematics.ratio, b = table_again.gears[g].kinematics.ratio;
      if (!(std::abs(a - b) <= 1e-12 * std::abs(a))) fuzz::finding("round trip changed the ratio of gear " + box.gears[g].name);
    }
  } catch (const InputError& error) {
    fuzz::finding(std::string("a loaded gearbox failed later with an InputError: ") + error.what());
  } catch (const std::exception& error) {
    fuzz::finding(std::string("a loaded gearbox failed later: ") + error.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string label = "fuzz-gearbox.yaml";
  fuzz::expectOnlyInputErrors(label, [&] { useGearbox(parseGearbox(text, label)); });
  return 0;
}
