#include "atshift/maps/shift_map_grid.hpp"

#include <algorithm>
#include <stdexcept>

#include "atshift/io/json_writer.hpp"
#include "atshift/maps/reachable_speed_range.hpp"
#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift {

const char* toString(MapObjective objective) {
  switch (objective) {
    case MapObjective::MinTime: return "min-time";
    case MapObjective::ZeroJerk: return "zero-jerk";
  }
  return "?";
}

std::optional<MapObjective> parseMapObjective(const std::string& text) {
  for (MapObjective m : {MapObjective::MinTime, MapObjective::ZeroJerk})
    if (text == toString(m)) return m;
  return std::nullopt;
}

std::string shiftLabel(const Powertrain& pt, const Shift& shift) {
  return pt.gearbox().gears[shift.from].name + "-" + pt.gearbox().gears[shift.to].name;
}

std::string demandLabel(const std::optional<double>& pedal) { return pedal ? JsonWriter::number(*pedal) : "road"; }

namespace {
void check(double value, const ParameterLimit& limit, const char* what) {
  const std::string problem = checkLimit(value, limit);
  if (!problem.empty()) throw std::invalid_argument(std::string(what) + ": " + problem);
}
}  // namespace

std::vector<MapChain> mapChains(const Powertrain& pt, const ShiftMapRequest& request) {
  if (request.shifts.empty()) throw std::invalid_argument("shifts: the map has no shift");
  if (request.pedals.empty()) throw std::invalid_argument("pedal: the map has no driver demand");
  if (request.grades.empty()) throw std::invalid_argument("grade: the map has no grade");
  if (request.objectives.empty()) throw std::invalid_argument("objectives: the map has no objective");
  for (const std::optional<double>& p : request.pedals)
    if (p) check(*p, limits::kPedal, "pedal");
  for (double g : request.grades) check(g, limits::kGradePercent, "grade");
  std::vector<double> speeds = request.speeds;
  for (double v : speeds) check(v, limits::kScenarioSpeedKmh, "speeds");
  std::sort(speeds.begin(), speeds.end());
  speeds.erase(std::unique(speeds.begin(), speeds.end()), speeds.end());
  if (speeds.empty() && (request.speed_count < 1 || request.speed_count > kMaxSpeedsPerChain))
    throw std::invalid_argument("speeds: expected 1.." + std::to_string(kMaxSpeedsPerChain) + " speeds per chain, got " +
                                std::to_string(request.speed_count));
  if (static_cast<int>(speeds.size()) > kMaxSpeedsPerChain)
    throw std::invalid_argument("speeds: expected at most " + std::to_string(kMaxSpeedsPerChain) + " speeds per chain");
  std::vector<MapChain> chains;
  for (const Shift& shift : request.shifts)
    for (const std::optional<double>& pedal : request.pedals)
      for (double grade : request.grades) {
        MapChain chain;
        chain.index = static_cast<int>(chains.size());
        chain.shift = shift;
        chain.pedal = pedal;
        chain.grade_percent = grade;
        if (!speeds.empty()) {
          chain.speeds = speeds;
        } else {
          const auto [lo, hi] = reachableSpeedRange(pt, shift, pedal, grade);
          if (lo > 0.0) chain.speeds = speedsAcross(lo, hi, request.speed_count);
        }
        chains.push_back(std::move(chain));
      }
  return chains;
}

}  // namespace atshift
