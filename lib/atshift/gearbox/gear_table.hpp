#pragma once
// The gear table of a gearbox: per gear its ratio, body speeds and statics, and every shift
// between two forward gears made as one direct swap of elements (docs/model.md §7, §14).
//
// A shift g→h is an ordered pair of forward gears (ratio > 0). Its elements:
//   held (`locked`)  engaged in both gears: locked through the inertia phase;
//   off-going        engaged in g only: they release;
//   on-coming        engaged in h only: they engage at synchronisation.
// It is an upshift when |ratio(h)| < |ratio(g)|, a downshift otherwise, and a skip shift when
// some forward gear's ratio lies strictly between the two. With independent locks (every gear
// of a valid gearbox) the inertia phase has 1 + (number of off-going elements) degrees of
// freedom, and there are as many on-coming as off-going elements.
//
// A pair is a direct shift when its inertia phase is well posed, checked on the reduced
// gearbox with the held elements locked (reduced_gearbox.hpp):
//   * the two gears' ratios differ (else nothing shifts);
//   * its KKT matrix is regular (the held elements leave the gearsets determinate);
//   * the turbine torque and the slipping elements' torques steer every degree of freedom:
//     the body accelerations they cause span the phase's d-dimensional speed space (else a
//     mode of the phase, some slip or the input, could not be controlled to the target gear).
// Pairs that fail are kept, with the reason, in GearTable::indirect.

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

enum class ShiftDirection { Up, Down };
const char* toString(ShiftDirection direction);  ///< "up", "down"

struct Shift {
  int from = 0, to = 0;          ///< gear indices
  std::vector<int> locked;       ///< held: engaged in both gears
  std::vector<int> off_going;    ///< engaged in `from` only
  std::vector<int> on_coming;    ///< engaged in `to` only
  ShiftDirection direction = ShiftDirection::Up;  ///< Up: |ratio(to)| < |ratio(from)|
  bool skip = false;             ///< another forward gear's ratio lies between the two
  int degrees_of_freedom = 0;    ///< of the inertia phase (the held elements locked)

  bool upshift() const { return direction == ShiftDirection::Up; }
  /// "up", "down", "skip up" or "skip down".
  std::string kind() const;
};

/// A pair of forward gears that is not a direct shift, and why.
struct IndirectPair {
  int from = 0, to = 0;
  std::string reason;
};

struct GearTable {
  std::vector<GearEntry> gears;     ///< file order
  std::vector<Shift> shifts;        ///< every direct shift between forward gears, by (from, to)
  std::vector<IndirectPair> indirect;  ///< the other ordered pairs of forward gears, with the reason
  std::vector<Shift> upshifts;      ///< the upshifts between neighbouring gears (copies from `shifts`)

  /// The forward gear with the next lower |ratio| than `gear` (the one an upshift between
  /// neighbours goes to), or -1 when there is none.
  int nextGearUp(int gear) const;
  /// Ratio step from gear i to the next gear up, when that is a direct upshift, else 0.
  double stepToNext(int gear) const;
  /// The direct shift "from-to" by gear names; nullptr when it is not one.
  const Shift* findShift(const Gearbox& gearbox, const std::string& from, const std::string& to) const;
  /// The same among `upshifts` only.
  const Shift* findUpshift(const Gearbox& gearbox, const std::string& from,
                           const std::string& to) const;
  /// Why "from-to" is not a direct shift ("" when it is one, or when a name is not a gear).
  std::string whyNotAShift(const Gearbox& gearbox, const std::string& from, const std::string& to) const;
};

/// Requires a validated gearbox (every gear one degree of freedom).
GearTable buildGearTable(const Gearbox& gearbox, const GearboxAssembly& assembly);

/// The elements engaged in both gears, in `from` only, in `to` only (file order of the
/// elements); direction, skip and degrees of freedom are left to buildGearTable.
Shift makeShift(const Gearbox& gearbox, int from, int to);

}  // namespace atshift
