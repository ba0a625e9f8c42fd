#include "atshift/maps/map_fingerprint.hpp"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "atshift/core/input_error.hpp"
#include "atshift/io/json_writer.hpp"

namespace atshift {

std::string mapDigest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char hex[20];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

namespace {

/// mapDigest of a file's bytes, so that --resume refuses a map whose inputs have changed.
std::string fileDigest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot read the file for the map's fingerprint");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return mapDigest(bytes.str());
}

/// The policy as --stages names it (the fingerprint has always held the option's text).
const char* stagesName(StagePolicy stages) {
  return stages == StagePolicy::Auto ? "auto" : stages == StagePolicy::Never ? "never" : "always";
}

}  // namespace

std::string mapFingerprint(const Powertrain& pt, const std::vector<MapChain>& chains,
                           const std::vector<MapObjective>& objectives, const MapSolveOptions& options,
                           bool load_limits) {
  const ShiftSolveOptions& shift = options.shift;
  std::ostringstream f;
  f << "atshift-map-grid 3\npowertrain " << fileDigest(pt.source_file) << "\ngearbox " << fileDigest(pt.gearbox_file)
    << "\nintervals " << shift.intervals << "\nmax_iterations " << shift.ipopt.max_iterations << "\ntime_budget "
    << JsonWriter::number(shift.time_budget) << "\nend " << toString(shift.end) << "\nstages " << stagesName(shift.stages)
    << "\ncontinuation " << (options.continuation ? "on" : "off") << "\nload_limits " << (load_limits ? "on" : "off")
    << "\nobjectives";
  for (MapObjective m : objectives) f << ' ' << toString(m);
  f << '\n';
  for (const MapChain& c : chains) {
    f << "chain " << c.index << ' ' << shiftLabel(pt, c.shift) << ' ' << demandLabel(c.pedal) << ' '
      << JsonWriter::number(c.grade_percent);
    for (double v : c.speeds) f << ' ' << JsonWriter::number(v);
    f << '\n';
  }
  return f.str();
}

}  // namespace atshift
