#pragma once
// The matrices of the transmission's equations of motion, the paper's (9)–(17):
//
//     I·dw/dt + K·F = kappa·T,      K'·w = 0
//
// n bodies (file order), m gearsets (file order, one tooth force F_j each), torque vector
//     T = [ T_t, tau_1, ..., tau_E, T_f ]
// with T_t the turbine torque on the input body, tau_e the torque of shift element e (+tau_e
// on its first body, −tau_e on the second body of a clutch) and T_f the final-drive load on
// the output body (entering with −1, as in the paper's kappa).
//
// Column j of K holds the lever arms of set j (docs/model.md §3):
//   simple:        sun −S, ring −R, carrier S+R        (K_j'·w = 0 is (6) times −R)
//   double pinion: sun −S, ring +R, carrier −(R−S)
// A member on the housing contributes no entry (its speed is zero). For the paper's box these
// equal the paper's K in (17) up to the sign of each column (P3's column is negated there).

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

struct GearboxAssembly {
  Eigen::VectorXd inertia;             ///< diagonal of I, size n [kg·m²]
  Eigen::SparseMatrix<double> K;       ///< n × m lever arms [m]
  Eigen::SparseMatrix<double> kappa;   ///< n × (E+2) torque-input map [-]

  int numBodies() const { return static_cast<int>(inertia.size()); }
  int numGearsets() const { return static_cast<int>(K.cols()); }
  int numTorques() const { return static_cast<int>(kappa.cols()); }
  int numElements() const { return numTorques() - 2; }

  static constexpr int turbineTorqueIndex() { return 0; }
  static int elementTorqueIndex(int element) { return 1 + element; }
  int finalDriveTorqueIndex() const { return numTorques() - 1; }
};

GearboxAssembly assembleGearbox(const Gearbox& gearbox);

/// Column j of K for one set, as (body, lever arm) pairs; housing members are left out.
/// Shared by the assembly and by the kinematic analysis so that both use one convention.
struct LeverArm {
  int body;
  double arm;
};
int gearsetLeverArms(const Gearset& set, LeverArm out[3]);

}  // namespace atshift
