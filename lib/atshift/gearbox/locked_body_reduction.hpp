#pragma once
// Elimination of locked bodies for a set of engaged shift elements (the paper, after (18)):
// an engaged brake fixes its body (its row and column are dropped), an engaged clutch merges
// its two bodies (their inertias and rows are added). Bodies joined by engaged clutches form
// one reduced body; a group that contains a braked body is grounded.
//
// With P the n × r map from reduced to body speeds (w = P·w_r; P(i, c) = 1 when body i belongs
// to reduced body c, rows of grounded bodies are zero) the reduced system is
//     I_r = P'·I·P (diagonal),  K_r = P'·K,  kappa_r = P'·kappa.
// The columns of kappa_r that belong to engaged elements vanish: a clutch's +1 and −1 land in
// one reduced body, a brake's row is dropped. Their torques become reactions, recovered by
// ReducedGearbox::computeReactionTorques (reduced_gearbox.hpp).

#include <vector>

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

struct LockedBodyReduction {
  std::vector<int> reduced_index;           ///< per body: reduced body or kHousing (grounded)
  std::vector<std::vector<int>> members;    ///< per reduced body: its bodies, ascending
  std::vector<int> grounded;                ///< bodies held to the housing
  int numReduced() const { return static_cast<int>(members.size()); }
};

/// `locked` holds shift-element indices. Elements may be given in any order.
LockedBodyReduction reduceLockedBodies(const Gearbox& gearbox, const std::vector<int>& locked);

}  // namespace atshift
