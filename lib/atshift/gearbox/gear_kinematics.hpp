#pragma once
// Kinematics and statics of a set of locked elements, from the constraint matrix
//
//     A = [ K_n' ]   (m rows: each set's constraint (6), scaled by 1/R so entries are O(1))
//         [ C_L  ]   (one row per locked element: e_b' for a brake, (e_a − e_b)' for a clutch)
//
// acting on the n body speeds. Degrees of freedom: n − rank(A). A valid gear has exactly one
// degree of freedom and independent constraints (rank(A) = m + |L|): over-constrained locks
// would jam the gearbox or leave reaction torques indeterminate, under-constrained ones leave
// the output free. For one degree of freedom the speeds are the null vector of A scaled to a
// unit input speed, and the ratio is gamma = w_in / w_out (the paper's (7c), (8a)–(8h)).
//
// Statics (dw/dt = 0 in (17)) for a unit input torque: with unknowns F (m), the locked
// element torques tau_L and the final-drive load T_f,
//     K·F − kappa_L·tau_L + e_out·T_f = e_in
// is square (n = m + |L| + 1) for a valid gear. Lossless: T_f = gamma (power balance).
//
// These are load-time analyses with dense factorisations (the gearboxes are small); the
// per-evaluation path uses ReducedGearbox.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/gearbox/gearbox.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"

namespace atshift {

struct LockAnalysis {
  int num_bodies = 0;
  int num_constraints = 0;  ///< m + |L|
  int rank = 0;             ///< rank of A
  int degreesOfFreedom() const { return num_bodies - rank; }
  bool independent() const { return rank == num_constraints; }
};

/// Constraint matrix A described above (dense, (m+|L|) × n).
Eigen::MatrixXd lockConstraintMatrix(const Gearbox& gearbox, const std::vector<int>& locked);
LockAnalysis analyseLocks(const Gearbox& gearbox, const std::vector<int>& locked);

struct GearKinematics {
  Eigen::VectorXd body_speeds;  ///< for w_in = 1
  double ratio = 0.0;           ///< w_in / w_out
};

/// Requires one degree of freedom with independent locks; throws std::invalid_argument with
/// a plain-words reason otherwise (the loader turns it into an InputError with file and line).
GearKinematics gearKinematics(const Gearbox& gearbox, const std::vector<int>& locked);

struct GearStatics {
  Eigen::VectorXd element_torques;  ///< per locked element, in the order given, for T_t = 1
  Eigen::VectorXd tooth_forces;     ///< F per set [N, or N·m for sets given by teeth]
  double output_torque = 0.0;       ///< T_f, the torque the output delivers to the final drive
};

GearStatics gearStatics(const Gearbox& gearbox, const GearboxAssembly& assembly,
                        const std::vector<int>& locked);

/// Why a locked set is not a valid gear, in words ("" when it is valid). Names the elements
/// and the rank found.
std::string describeLockProblem(const Gearbox& gearbox, const std::vector<int>& locked,
                                const LockAnalysis& analysis);

}  // namespace atshift
