#pragma once
// GearboxModel: the constant model of one gearbox, built once and shared by everything that
// uses it (docs/model.md §3–§7):
//
//   topology     the validated Gearbox (bodies, gearsets, shift elements, gears)
//   assembly     I, K and kappa of the equations of motion (9)–(17), gearbox_assembly.hpp
//   gear table   every gear's ratio, speeds and statics, and the upshifts (gear_table.hpp)
//   reduced      one ReducedGearbox per set of locked elements: the locked bodies eliminated,
//                the KKT matrix of (18) analysed and factorised (reduced_gearbox.hpp). Made on
//                first use and kept: a gear, a shift's inertia phase and every stick-slip state
//                of a simulation are factorised once for the life of the model.
//
// Ownership (the library's convention, stated here once): a model never changes after it is
// built. Whatever keeps a model holds it by value or shares it as std::shared_ptr<const T>;
// nothing keeps a raw pointer or reference to an object it does not own, so no caller has to
// keep anything alive by hand. A GearboxModel is shared this way (Powertrain holds one); it
// can be neither copied nor moved, so the references reducedGearbox() returns stay valid for
// as long as the model lives. A function that only uses a model during the call takes
// const T&.
//
// Threads: every member is const and may be called concurrently; the cache of reduced
// gearboxes is guarded by a mutex (a shift map's workers share one model).

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"

namespace atshift {

class GearboxModel {
 public:
  /// Requires a validated gearbox (loadGearbox, parseGearbox, or a generator such as
  /// makePlanetaryChain): every gear must have one degree of freedom.
  explicit GearboxModel(Gearbox gearbox);
  GearboxModel(const GearboxModel&) = delete;
  GearboxModel& operator=(const GearboxModel&) = delete;

  static std::shared_ptr<const GearboxModel> make(Gearbox gearbox) {
    return std::make_shared<const GearboxModel>(std::move(gearbox));
  }

  const Gearbox& gearbox() const { return gearbox_; }
  const GearboxAssembly& assembly() const { return assembly_; }
  const GearTable& gearTable() const { return table_; }

  /// The gearbox with `locked` held (in this order: the reaction torques follow it), built
  /// with KktSolveMethod::Automatic on the first call for this set and reused after. Throws
  /// std::invalid_argument when the set locks the gearbox (its K_r is rank deficient); a set
  /// that throws is not cached. Valid for the life of the model.
  const ReducedGearbox& reducedGearbox(const std::vector<int>& locked) const;
  /// Reduced gearboxes built so far (each set once).
  int reducedGearboxCount() const;

 private:
  Gearbox gearbox_;
  GearboxAssembly assembly_;
  GearTable table_;
  mutable std::mutex mutex_;
  mutable std::map<std::vector<int>, std::unique_ptr<const ReducedGearbox>> reduced_;
};

}  // namespace atshift
