#pragma once
// The gear table of a gearbox: per gear its ratio, body speeds and statics, and the upshifts
// with the elements each one swaps (docs/model.md §7, §13).
//
// An upshift is a pair of consecutive gears in file order that are both forward (ratio > 0).
// In its inertia phase the elements engaged in both gears stay locked, the off-going elements
// (engaged in the lower gear only) and the on-coming ones (in the higher gear only) slip.

#include <string>
#include <vector>

#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/gearbox/gearbox.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"

namespace atshift {

struct GearEntry {
  int gear = 0;  ///< index into Gearbox::gears
  GearKinematics kinematics;
  GearStatics statics;
  bool forward() const { return kinematics.ratio > 0.0; }
};

struct Upshift {
  int from = 0, to = 0;          ///< gear indices
  std::vector<int> locked;       ///< elements engaged in both gears
  std::vector<int> off_going;    ///< engaged in `from` only
  std::vector<int> on_coming;    ///< engaged in `to` only
};

struct GearTable {
  std::vector<GearEntry> gears;  ///< file order
  std::vector<Upshift> upshifts; ///< in gear order

  /// Ratio step from gear i to the next gear when that is its upshift, else 0.
  double stepToNext(int gear) const;
  /// The upshift "from-to" by gear names; nullptr when the two are not an upshift.
  const Upshift* findUpshift(const Gearbox& gearbox, const std::string& from,
                             const std::string& to) const;
};

/// Requires a validated gearbox (every gear one degree of freedom).
GearTable buildGearTable(const Gearbox& gearbox, const GearboxAssembly& assembly);

/// Elements engaged in both, in `a` only, in `b` only (file order of the elements).
Upshift makeShift(const Gearbox& gearbox, int from, int to);

}  // namespace atshift
