#include "atshift/maps/map_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace atshift {

void MapStatusTally::count(MapCellStatus status) {
  switch (statusGroup(status)) {
    case StatusGroup::Solved: ++solved; break;
    case StatusGroup::NotRepresentable: ++not_representable; break;
    case StatusGroup::Infeasible: ++infeasible; break;
    case StatusGroup::Failed: ++failed; break;
  }
}

void MapTallies::count(const std::string& key, MapCellStatus status) {
  if (!by_key_.count(key)) keys_.push_back(key);
  by_key_[key].count(status);
}

bool MapStatusByName::operator()(MapCellStatus a, MapCellStatus b) const {
  return std::strcmp(toString(a), toString(b)) < 0;
}

void MapSummary::add(const std::string& shift_key, const MapCellResult& cell) {
  ++statuses[cell.status];
  by_shift.count(shift_key, cell.status);
  // The type as map.csv writes it, as the shift in the key (csvText: quoted only where it holds
  // a comma or a quote).
  by_type.count(csvText(toString(cell.type)), cell.status);
  all_outputs_finite = all_outputs_finite && cell.finite;
  if (statusGroup(cell.status) == StatusGroup::Solved && std::isfinite(cell.negative_dissipation_fraction))
    worst_negative_dissipation_fraction = std::max(worst_negative_dissipation_fraction, cell.negative_dissipation_fraction);
  if (std::isfinite(cell.cpu_time)) solver_cpu_time += cell.cpu_time;
  if (cell.objective != MapObjective::MinTime || cell.status != MapCellStatus::Optimal) return;
  min_time_iterations.push_back(cell.iterations);
  (cell.start == MapStart::Warm ? warm_iterations : cold_iterations).push_back(cell.iterations);
}

std::string mapTallyKey(const Powertrain& pt, const MapChain& chain) {
  return csvText(shiftLabel(pt, chain.shift)) + (chain.pedal ? " pedal " + demandLabel(chain.pedal) : "") +
         (chain.grade_percent == 0.0 ? "" : " grade " + mapNumber(chain.grade_percent) + " %");
}

MapSummary summarizeMap(const Powertrain& pt, const std::vector<MapChain>& chains,
                        const std::vector<std::optional<MapChainRecord>>& records) {
  MapSummary summary;
  for (const MapChain& chain : chains) {
    const std::optional<MapChainRecord>& r = records[static_cast<std::size_t>(chain.index)];
    if (!r) continue;
    const std::string key = mapTallyKey(pt, chain);
    for (const MapCellResult& cell : r->cells) summary.add(key, cell);
  }
  return summary;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double nearestRankQuantile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace atshift
