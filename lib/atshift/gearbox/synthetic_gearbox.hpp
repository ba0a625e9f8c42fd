#pragma once
// Synthetic gearboxes of any size, for benchmarks and scaling tests (issue 5): a chain of n
// simple planetary sets, each stage either a reduction (sun braked) or direct (sun clutched
// to the carrier).
//
// Topology of makePlanetaryChain(n), with bodies named as in a gearbox file:
//
//   bodies (2n+1):  "in"            ring of set 1, the input (turbine)
//                   "C<k>R<k+1>"    carrier of set k joined to the ring of set k+1, k = 1..n-1
//                   "out"           carrier of set n, the output
//                   "S<k>"          sun of set k, on its own body, k = 1..n
//   gearsets (n):   P<k> = {sun S<k>, ring: the body before stage k, carrier: the body after it}
//   elements (2n):  B<k>  brake on S<k>                    -> stage k reduces:
//                         w_carrier = w_ring / (1 + alpha_k)        ((6) with w_sun = 0)
//                   K<k>  clutch [S<k>, carrier of set k]  -> stage k turns as a block:
//                         w_carrier = w_ring
//   gears (b+1):    b = min(n, options.reduction_stages). Gear g (named "1".."b+1") engages
//                   B<k> for k <= b+1-g and K<k> for the other stages, so its ratio is
//                       gamma_g = prod_{k <= b+1-g} (1 + alpha_k),
//                   decreasing to 1 (direct drive) in the top gear.
//   upshifts (b):   g -> g+1 swaps one element pair: off-going B<j>, on-coming K<j>, with
//                   j = b+1-g; the other n-1 elements stay locked (2 degrees of freedom).
//
// Every gear locks n independent elements on n+1 degrees of freedom (2n+1 bodies, n set
// constraints): exactly one degree of freedom, as gear_kinematics.hpp requires. A gear's
// reduced KKT matrix (reduced_gearbox.hpp) has r = n+1 reduced bodies and m = n tooth forces, size
// 2n+1; an upshift's (its inertia phase's locked set) has size 2n+2. The chain couples each set only with its neighbours,
// so the KKT matrix is banded and its LDL' factor has O(n) entries: the sparse solve costs
// O(n) while a dense solve costs O(n^2).
//
// Only a few stages reduce (reduction_stages) so that the ratios stay those of a plausible
// transmission for any n: with all n stages reducing, gamma would grow like 1.4^n and the
// output speed of a large chain would vanish against round-off.
//
// Set ratios alpha_k = S/R cycle deterministically through [0.30, 0.55]; inertias are of the
// order of the reference gearbox's. The result is a plain Gearbox (source_file empty, lines 0)
// that gearboxToYaml writes as a valid gearbox file.

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

struct PlanetaryChainOptions {
  int reduction_stages = 6;       ///< b above: stages that reduce in first gear (>= 1)
  double ring_radius = 0.16;      ///< R of every set [m]
  double input_inertia = 0.90;    ///< J of "in" [kg·m²]
  double link_inertia = 0.25;     ///< J of each "C<k>R<k+1>"
  double output_inertia = 0.60;   ///< J of "out"
  double sun_inertia = 0.05;      ///< J of each "S<k>"
  double clutch_capacity = 8000;  ///< [N·m]
  double brake_capacity = 12000;  ///< [N·m]
};

/// Throws std::invalid_argument when n_sets < 1 or options.reduction_stages < 1.
Gearbox makePlanetaryChain(int n_sets, const PlanetaryChainOptions& options = {});

/// alpha_k of set k (0-based) in makePlanetaryChain.
double planetaryChainSetRatio(int k);

}  // namespace atshift
