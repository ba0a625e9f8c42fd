// libFuzzer target: parsePowertrain(text, label, gearboxes/) on arbitrary text
// (powertrain_loader.hpp).
//
// Oracle: the loader throws only InputError (one line naming the input or the gearbox file),
// never another exception, never crashes or hangs. A powertrain it accepts is then used as
// `atshift operating-point` uses it: the steady operating point of every scenario's lower
// gear, which may fail only with a NoSteadyOperatingPoint ("no steady operating point: ...").
//
// The `gearbox:` path is the one thing the fuzzer must not steer freely (a path such as
// /dev/zero or a FIFO would read forever): inputs whose top-level gearbox value contains a
// '/' are skipped, so the loader only ever opens files in gearboxes/ (a missing name is fine:
// that is an InputError). fuzz.sh rewrites the seeds' "../../../gearboxes/X" to "X".
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "atshift/powertrain/operating_point.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "fuzz_support.hpp"

namespace {

/// True when the text names its gearbox with a path that may leave gearboxes/.
bool namesGearboxOutside(const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (...) {
    return false;  // the loader reports the syntax error
  }
  if (!root.IsMap()) return false;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const YAML::Node key = it->first, value = it->second;
    if (key.IsScalar() && key.Scalar() == "gearbox" && value.IsScalar() &&
        value.Scalar().find('/') != std::string::npos)
      return true;
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace atshift;
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (namesGearboxOutside(text)) return -1;  // not added to the corpus
  const std::string label = "fuzz-powertrain.yaml";
  std::optional<Powertrain> powertrain;
  fuzz::expectOnlyInputErrors(
      label, [&] { powertrain.emplace(parsePowertrain(text, label, ATSHIFT_GEARBOX_DIR)); }, ATSHIFT_GEARBOX_DIR);
  if (!powertrain) return 0;
  for (const ShiftScenario& scenario : powertrain->scenarios)
    fuzz::expectOnlyInputErrors(label, [&] {
      // The library's domain error, mapped onto the file as the CLI maps it (apps/domain_errors.hpp).
      try {
        steadyOperatingPoint(*powertrain, scenario.from_index, scenario.speed_kmh);
      } catch (const NoSteadyOperatingPoint& e) {
        throw InputError(powertrain->source_file, 0, e.item(), e.detail());
      }
    });
  return 0;
}
