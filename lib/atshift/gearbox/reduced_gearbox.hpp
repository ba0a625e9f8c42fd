#pragma once
// The transmission reduced to one locked set: the gearbox with a set of locked (engaged)
// shift elements, either all elements of a gear or the elements common to the two gears of a
// shift, which stay locked in its inertia phase (docs/model.md §5, §14), with the locked
// bodies eliminated (locked_body_reduction.hpp) and the resulting KKT system factorised.
// GearboxModel (gearbox_model.hpp) makes one per locked set and shares it.
//
// Its equations of motion are the reduced KKT system of (17)–(18):
//
//     [ I_r   K_r ] [ dw_r/dt ]   [ kappa_r·T ]
//     [ K_r'   0  ] [    F    ] = [     0     ]
//
// r reduced bodies, m tooth forces F, T the torque vector of gearbox_assembly.hpp. The entries
// of T that belong to locked elements are ignored: those torques are reactions, recovered
// afterwards from the full Newton equations (9)–(16) of the bodies (the paper's T_B4 after
// (18)) as
//     sum_{e locked} kappa_e·tau_e = I·dw/dt + K·F − kappa_free·T.
// The locked elements of a body group form a tree (they are independent), so the reactions
// follow by peeling leaves off each tree; no further factorisation is needed.
//
// The KKT matrix depends only on the locked set: it is analysed and factorised once when the
// reduced gearbox is built. solve() allocates nothing and takes one of two paths (solveMethod()):
//
//   SparseLdl  rhs = [kappa_r·T; 0], then LDL's triangular solves: about 2·nnz(L) + 4·(r+m)
//              dependent loads and stores, latency-bound.
//   DenseMap   M = KKT⁻¹·[kappa_r; 0] restricted to the free torques (the columns of kappa_r
//              that are not empty), computed with the factorisation when the reduced gearbox is built
//              (one solve per column). solve() is solution = M·T_free, skipping zero torques:
//              (r+m)·free multiply-adds at worst, streamed, so each costs a fraction of one of
//              LDL's dependent loads.
//
// Automatic (the default) takes the dense map when it is no slower than LDL even with every
// free torque nonzero (its worst case; with the usual inputs, where open elements carry no
// torque, it is faster still):
//
//     (r+m)·free <= kDenseMapCostRatio·(2·nnz(L) + 4·(r+m))   and   (r+m)·free <= 2^20.
//
// kDenseMapCostRatio is the measured ratio of the two per-entry costs above, so that the rule
// switches where the two methods' worst cases break even on synthetic chains; the gearbox
// files' locked sets are all far below it and get the dense map (benchmarks/bench_kkt.cpp; the
// measurements, the break-even and the check of the rule on every locked set are in
// benchmarks/RESULTS.md, "The automatic choice" and "Crossover"). The cap of 2^20 entries
// (8 MB) bounds the memory for locked sets whose L fills in badly. With inputs sparser than the
// worst case the map is faster at every size, but its memory and set-up grow like
// (r+m)·free: a caller that knows its inputs are few can force KktSolveMethod::DenseMap.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "atshift/gearbox/gearbox.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/gearbox/locked_body_reduction.hpp"
#include "atshift/core/debug_check.hpp"
#include "atshift/numerics/sparse_ldl.hpp"

namespace atshift {

/// Buffers of one reduced-gearbox evaluation (made by ReducedGearbox::createData()).
struct ReducedGearboxData {
  Eigen::VectorXd rhs;               ///< r+m
  Eigen::VectorXd solution;          ///< r+m: [dw_r/dt; F]
  Eigen::VectorXd work;              ///< r+m
  Eigen::VectorXd body_accelerations;///< n: dw/dt of every body (grounded: 0)
  Eigen::VectorXd residual;          ///< n: scratch for the reactions
  Eigen::VectorXd reaction_torques;  ///< per locked element, in ReducedGearbox::locked() order
  ModelTag model;                    ///< the ReducedGearbox that made it (debug checks)

  Eigen::Ref<const Eigen::VectorXd> reducedAccelerations(int r) const { return solution.head(r); }
};

/// How ReducedGearbox::solve maps torques to [dw_r/dt; F].
enum class KktSolveMethod {
  Automatic,  ///< choose by size (the rule above); solveMethod() reports the choice
  SparseLdl,  ///< rhs = [kappa_r·T; 0], then the two triangular solves of the LDL' factor
  DenseMap,   ///< solution = M·T_free with M = KKT⁻¹·[kappa_r; 0] restricted to its nonzero
              ///< columns, precomputed with the factorisation (one solve per column)
};

const char* toString(KktSolveMethod method);

/// Constants of the automatic rule (see the top of this file).
inline constexpr long kDenseMapCostRatio = 6;
inline constexpr long kDenseMapMaxEntries = 1L << 20;

class ReducedGearbox {
 public:
  /// Throws std::invalid_argument when the locked set's KKT matrix is singular (K_r rank deficient).
  ReducedGearbox(const Gearbox& gearbox, const GearboxAssembly& assembly, std::vector<int> locked,
        KktSolveMethod method = KktSolveMethod::Automatic);

  const std::vector<int>& locked() const { return locked_; }
  const LockedBodyReduction& reduction() const { return reduction_; }
  int numBodies() const { return static_cast<int>(inertia_.size()); }
  int numReduced() const { return reduction_.numReduced(); }
  int numGearsets() const { return static_cast<int>(K_.cols()); }
  int numTorques() const { return static_cast<int>(kappa_reduced_.cols()); }

  const Eigen::SparseMatrix<double>& kktMatrix() const { return kkt_; }
  const Eigen::SparseMatrix<double>& reducedKappa() const { return kappa_reduced_; }
  const Eigen::VectorXd& reducedInertia() const { return inertia_reduced_; }
  const SparseLdl& factorization() const { return ldl_; }
  /// SparseLdl or DenseMap: the method solve() uses (never Automatic).
  KktSolveMethod solveMethod() const { return method_; }
  /// Torque indices whose column of kappa_r is nonzero (not locked, acting on a free body).
  const std::vector<int>& freeTorques() const { return free_torques_; }
  /// (r+m) × freeTorques().size(); empty unless solveMethod() is DenseMap.
  const Eigen::MatrixXd& denseMap() const { return dense_map_; }

  /// The rule Automatic applies (see the top of this file): `kkt_size` = r+m, `free_torques`
  /// = freeTorques().size(), `factor_nonzeros` = nonzeros of the strict lower factor L.
  static KktSolveMethod automaticSolveMethod(int kkt_size, int free_torques, int factor_nonzeros);

  ReducedGearboxData createData() const;

  /// Solves the reduced KKT system for the torques T (size numTorques()), fills
  /// data.solution and data.body_accelerations, by solveMethod(); allocates nothing.
  void solve(const Eigen::Ref<const Eigen::VectorXd>& torques, ReducedGearboxData& data) const;
  /// After solve() with the same torques: the reaction torque of every locked element.
  void computeReactionTorques(const Eigen::Ref<const Eigen::VectorXd>& torques,
                              ReducedGearboxData& data) const;

  /// w = P·w_r: every body's speed from the reduced speeds.
  void expandSpeeds(const Eigen::Ref<const Eigen::VectorXd>& reduced,
                    Eigen::Ref<Eigen::VectorXd> bodies) const;

  /// Numeric refactorisation of the same matrix (benchmarks compare it with reuse); a
  /// DenseMap reduced gearbox recomputes its map from the new factor too.
  void refactorize();

 private:
  struct ReactionStep {  // tau_e = residual[leaf] / leaf_sign; residual[parent] -= parent_sign·tau_e
    int slot;            // position of the element in locked_
    int leaf;
    double leaf_sign;
    int parent;          // body, or kHousing
    double parent_sign;
  };

  ModelTag tag_;
  std::vector<int> locked_;
  std::vector<char> is_locked_torque_;  // per torque index
  LockedBodyReduction reduction_;
  Eigen::VectorXd inertia_;             // n
  Eigen::SparseMatrix<double> K_;       // n × m
  Eigen::SparseMatrix<double> kappa_;   // n × nT
  Eigen::VectorXd inertia_reduced_;     // r
  Eigen::SparseMatrix<double> kappa_reduced_;  // r × nT, locked columns dropped
  Eigen::SparseMatrix<double> kkt_;     // (r+m) × (r+m), both triangles
  SparseLdl ldl_;
  KktSolveMethod method_ = KktSolveMethod::SparseLdl;
  std::vector<int> free_torques_;
  Eigen::MatrixXd dense_map_;           // (r+m) × free_torques_.size(), DenseMap only
  Eigen::VectorXd map_scratch_;         // r+m, for computeDenseMap()
  std::vector<ReactionStep> reaction_steps_;

  void computeDenseMap();
};

}  // namespace atshift
