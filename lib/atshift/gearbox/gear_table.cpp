#include "atshift/gearbox/gear_table.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "atshift/gearbox/reduced_gearbox.hpp"

namespace atshift {
namespace {

std::string elementNames(const Gearbox& gearbox, const std::vector<int>& elements) {
  std::string out;
  for (int e : elements) out += (out.empty() ? "" : ", ") + gearbox.elements[e].name;
  return out.empty() ? "none" : out;
}

// Why the inertia phase of `shift` is not well posed (gear_table.hpp), or "" when it is.
std::string inertiaPhaseProblem(const Gearbox& gearbox, const GearboxAssembly& assembly, const Shift& shift) {
  std::vector<int> inputs;  // torque indices that act during the phase: T_t and the slipping elements
  inputs.push_back(GearboxAssembly::turbineTorqueIndex());
  for (int e : shift.off_going) inputs.push_back(GearboxAssembly::elementTorqueIndex(e));
  for (int e : shift.on_coming) inputs.push_back(GearboxAssembly::elementTorqueIndex(e));
  try {
    const ReducedGearbox reduced(gearbox, assembly, shift.locked);
    ReducedGearboxData data = reduced.createData();
    Eigen::MatrixXd steered(gearbox.numBodies(), static_cast<int>(inputs.size()));
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      Eigen::VectorXd torques = Eigen::VectorXd::Zero(assembly.numTorques());
      torques[inputs[k]] = 1.0;
      reduced.solve(torques, data);
      steered.col(static_cast<int>(k)) = data.body_accelerations;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(steered);
    lu.setThreshold(1e-9);
    if (lu.rank() < shift.degrees_of_freedom) {
      std::ostringstream out;
      out << "the turbine and the slipping elements (" << elementNames(gearbox, shift.off_going) << "; "
          << elementNames(gearbox, shift.on_coming) << ") steer only " << lu.rank() << " of the inertia phase's "
          << shift.degrees_of_freedom << " degrees of freedom";
      return out.str();
    }
  } catch (const std::invalid_argument& error) {
    return std::string("with the held elements (") + elementNames(gearbox, shift.locked) +
           ") locked the inertia phase is not determinate: " + error.what();
  }
  return "";
}

}  // namespace

const char* toString(ShiftDirection direction) { return direction == ShiftDirection::Up ? "up" : "down"; }

std::string Shift::kind() const { return std::string(skip ? "skip " : "") + toString(direction); }

Shift makeShift(const Gearbox& gearbox, int from, int to) {
  Shift shift;
  shift.from = from;
  shift.to = to;
  const auto engaged = [&](int gear, int element) {
    const std::vector<int>& list = gearbox.gears[gear].engaged;
    return std::find(list.begin(), list.end(), element) != list.end();
  };
  for (int e = 0; e < gearbox.numElements(); ++e) {
    const bool in_from = engaged(from, e), in_to = engaged(to, e);
    if (in_from && in_to) shift.locked.push_back(e);
    else if (in_from) shift.off_going.push_back(e);
    else if (in_to) shift.on_coming.push_back(e);
  }
  return shift;
}

GearTable buildGearTable(const Gearbox& gearbox, const GearboxAssembly& assembly) {
  GearTable table;
  for (int g = 0; g < gearbox.numGears(); ++g) {
    GearEntry entry;
    entry.gear = g;
    entry.kinematics = gearKinematics(gearbox, gearbox.gears[g].engaged);
    entry.statics = gearStatics(gearbox, assembly, gearbox.gears[g].engaged);
    table.gears.push_back(entry);
  }
  std::vector<int> forward;
  for (int g = 0; g < gearbox.numGears(); ++g)
    if (table.gears[g].forward()) forward.push_back(g);
  const auto ratio = [&](int g) { return std::abs(table.gears[g].kinematics.ratio); };
  // Ratios closer than this (relative) are one ratio: gear kinematics are exact to round-off.
  constexpr double kSameRatio = 1e-9;
  // g→h and h→g hold the same elements and slip the same ones (off-going and on-coming
  // swap), so their inertia phases are one: analysed once per pair, by the first direction.
  struct PhaseAnalysis {
    bool done = false;
    int degrees_of_freedom = 0;
    std::string problem;
  };
  std::vector<PhaseAnalysis> analysed(static_cast<std::size_t>(gearbox.numGears() * gearbox.numGears()));
  for (int g : forward) {
    for (int h : forward) {
      if (g == h) continue;
      const double high = std::max(ratio(g), ratio(h)), low = std::min(ratio(g), ratio(h));
      if (high - low <= kSameRatio * high) {
        std::ostringstream why;
        why.precision(6);
        why << "gears " << gearbox.gears[g].name << " and " << gearbox.gears[h].name << " have the same ratio ("
            << ratio(g) << "): nothing to shift";
        table.indirect.push_back({g, h, why.str()});
        continue;
      }
      Shift shift = makeShift(gearbox, g, h);
      shift.direction = ratio(h) < ratio(g) ? ShiftDirection::Up : ShiftDirection::Down;
      shift.skip = std::any_of(forward.begin(), forward.end(), [&](int k) {
        return ratio(k) < high * (1.0 - kSameRatio) && ratio(k) > low * (1.0 + kSameRatio);
      });
      PhaseAnalysis& phase = analysed[static_cast<std::size_t>(std::min(g, h) * gearbox.numGears() + std::max(g, h))];
      if (!phase.done) {
        shift.degrees_of_freedom = analyseLocks(gearbox, shift.locked).degreesOfFreedom();
        phase = {true, shift.degrees_of_freedom, inertiaPhaseProblem(gearbox, assembly, shift)};
      }
      shift.degrees_of_freedom = phase.degrees_of_freedom;
      if (!phase.problem.empty()) {
        table.indirect.push_back({g, h, phase.problem});
        continue;
      }
      table.shifts.push_back(shift);
      if (shift.upshift() && !shift.skip) table.upshifts.push_back(shift);
    }
  }
  std::stable_sort(table.upshifts.begin(), table.upshifts.end(),
            [&](const Shift& a, const Shift& b) { return ratio(a.from) > ratio(b.from); });
  return table;
}

double GearTable::stepToNext(int gear) const {
  for (const Shift& shift : upshifts)
    if (shift.from == gear) return gears[gear].kinematics.ratio / gears[shift.to].kinematics.ratio;
  return 0.0;
}

int GearTable::nextGearUp(int gear) const {
  const double from = std::abs(gears[gear].kinematics.ratio);
  int next = -1;
  for (const GearEntry& entry : gears) {
    const double r = std::abs(entry.kinematics.ratio);
    if (entry.forward() && r < from && (next < 0 || r > std::abs(gears[next].kinematics.ratio))) next = entry.gear;
  }
  return next;
}

namespace {

/// The entry of `list` (shifts or indirect pairs) from gear `from` to gear `to`, by names.
template <class Entry>
const Entry* findByNames(const std::vector<Entry>& list, const Gearbox& gearbox, const std::string& from,
                         const std::string& to) {
  for (const Entry& entry : list)
    if (gearbox.gears[entry.from].name == from && gearbox.gears[entry.to].name == to) return &entry;
  return nullptr;
}

}  // namespace

const Shift* GearTable::findShift(const Gearbox& gearbox, const std::string& from, const std::string& to) const {
  return findByNames(shifts, gearbox, from, to);
}

const Shift* GearTable::findUpshift(const Gearbox& gearbox, const std::string& from,
                                    const std::string& to) const {
  return findByNames(upshifts, gearbox, from, to);
}

std::string GearTable::whyNotAShift(const Gearbox& gearbox, const std::string& from, const std::string& to) const {
  const IndirectPair* pair = findByNames(indirect, gearbox, from, to);
  return pair ? pair->reason : "";
}

}  // namespace atshift
