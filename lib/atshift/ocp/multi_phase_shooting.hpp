#pragma once
// Multiple shooting of a MultiPhaseProblem (multi_phase_problem.hpp) into one Nlp with exact
// sparse derivatives, by composition: one MultipleShooting per phase (multiple_shooting.hpp),
// stacked, plus the junctions' linear rows.
//
// Decision vector: the phases' own vectors one after the other,
//     w = [ w^0, w^1, ..., w^{P-1} ],   w^p = [ x_0, u_0, t_0, ..., x_{N_p-1}, u_{N_p-1}, t_{N_p-1}, x_{N_p} ]
// with w^p exactly phase p's MultipleShooting layout (its nx_p, nu_p, N_p and duration copies
// t_k = T_p), starting at variableOffset(p) = Σ_{q<p} n_q.
//
// Constraint rows: each phase's own rows, then the junction to the next phase,
//     g = [ g^0, j^0, g^1, j^1, ..., j^{P-2}, g^{P-1} ],   j^p = A_p·x^p_{N_p} + B_p·x^{p+1}_0 ∈ [c_p, c_p]
// with g^p exactly phase p's MultipleShooting rows (from constraintOffset(p)) and j^p's r_p rows
// from junctionRow(p). Why this order: the junction couples x^p_{N_p}, the last nx_p entries of
// w^p, with x^{p+1}_0, the first nx_{p+1} entries of w^{p+1}; those are neighbours in w, and its
// rows sit between the last interval rows of phase p and the first of phase p+1, which touch the
// same variables. Ipopt's KKT matrix [H J'; J 0] therefore stays banded, as for one phase (see
// multiple_shooting.hpp on why that matters for MUMPS): no row or column couples distant phases.
//
// Derivatives:
//   objective      Σ_p f^p(w^p)                     (each phase's c_T,p·T_p + Σ_k q_k)
//   gradient       [ ∇f^0; ∇f^1; ... ]              (phase segments)
//   Jacobian       block diagonal in the phases' own patterns, shifted by (constraintOffset(p),
//                  variableOffset(p)), and per junction the constant entries of A_p (columns of
//                  x^p_{N_p}) and B_p (columns of x^{p+1}_0); only the nonzero entries of A and B
//                  are in the pattern. Triplet order: phase 0, junction 0, phase 1, ...
//   Hessian of σ·f + λ'g: the union (here a direct sum: the phases share no variable) of the
//                  phases' own Hessians with σ and their segments of λ; the junctions are linear
//                  and contribute nothing. Triplet order: phase 0, phase 1, ...
// Bounds and variable scales are the phases' own; the junction rows are equalities at c_p.
// With a bound on the total duration (MultiPhaseProblem::hasTotalDuration) one more row comes
// last, totalDurationRow(): Σ_p t^p_0 (each phase's duration copy 0), Jacobian entries 1 after
// every other triplet, linear (no Hessian term).
// objectiveScale() is the MultiPhaseProblem's (the phases' own objective_scale is unused).
//
// A single phase with no junction is its MultipleShooting: the same layout, the same triplets
// in the same order, and every callback forwards to it, so values agree to the bit.
//
// Why composition and not a second transcription: the RK4 sensitivities and the
// forward-over-reverse Hessian of MultipleShooting are the intricate part; reusing them keeps
// one implementation (and its finite-difference tests) behind both, and what is added here is
// linear algebra on offsets. A phase's MultipleShooting caches its forward sweep by its own
// segment w^p, so a callback that changes one phase's variables re-integrates that phase only.
//
// Ownership: the MultiPhaseShooting owns copies of the phases' OcpProblems (inside their
// MultipleShooting objects) and of the junctions; the caller's MultiPhaseProblem need not outlive
// it. The stage functions are shared (std::shared_ptr<const StageFunction>) with the caller and
// between phases if the caller passes the same one twice; each phase evaluates into its own
// StageData, so sharing is safe within one thread. References returned by phase() and
// junction() live as long as this object. Like MultipleShooting, it is not thread-safe (the
// callbacks mutate caches) and must outlive any solve it is passed to.
//
// Callbacks (objective, objectiveGradient, constraints, jacobianValues, hessianValues) allocate
// nothing once every phase has been evaluated once: they forward to the phases with contiguous
// segments (Eigen::Ref maps them, no copy) and evaluate the junction rows from stored triplets.

#include <Eigen/Core>
#include <vector>

#include "atshift/ocp/multi_phase_problem.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/nlp.hpp"

namespace atshift::ocp {

class MultiPhaseShooting : public Nlp {
 public:
  /// Throws std::invalid_argument, naming the phase or junction, when there is no phase, the
  /// number of junctions is not P − 1, a junction's A, B, c do not match the rows of each other
  /// or the columns of the phases' nx, an entry of a junction is not finite, or a phase's
  /// problem is rejected by MultipleShooting.
  explicit MultiPhaseShooting(MultiPhaseProblem problem);

  int phaseCount() const { return static_cast<int>(phases_.size()); }
  const MultipleShooting& phase(int p) const { return phases_[p]; }
  /// Non-const for the phase's own evaluations (e.g. integralObjective on its segment).
  MultipleShooting& phase(int p) { return phases_[p]; }
  const LinearJunction& junction(int p) const { return junctions_[p]; }

  /// First entry of phase p's variables w^p in w (p = 0..P; p = P gives n).
  int variableOffset(int p) const { return var_offset_[p]; }
  /// First row of phase p's own constraints g^p (p = 0..P-1).
  int constraintOffset(int p) const { return row_offset_[p]; }
  /// First row of junction p (phase p → p+1), p = 0..P-2; it has junction(p).rows() rows.
  int junctionRow(int p) const { return junction_row_[p]; }
  /// The row of Σ_p T_p, or −1 without a bound on the total duration.
  int totalDurationRow() const { return total_row_; }

  // Phase p's MultipleShooting indices, shifted to w.
  int stateIndex(int p, int node) const { return var_offset_[p] + phases_[p].stateIndex(node); }
  int controlIndex(int p, int interval) const { return var_offset_[p] + phases_[p].controlIndex(interval); }
  int timeIndex(int p, int interval = 0) const { return var_offset_[p] + phases_[p].timeIndex(interval); }

  /// Sets every copy of phase p's duration in w to T.
  void setDuration(Eigen::Ref<Eigen::VectorXd> w, int p, double T) const;
  /// T_p (its copy 0).
  double duration(const Eigen::Ref<const Eigen::VectorXd>& w, int p) const { return w[timeIndex(p)]; }
  /// t_p = Σ_{q<p} T_q on the common clock, p = 0..P: t_0 = 0, t_P = the end of the horizon.
  double phaseStartTime(const Eigen::Ref<const Eigen::VectorXd>& w, int p) const;
  /// The P − 1 switch times t_1 .. t_{P-1}.
  Eigen::VectorXd switchTimes(const Eigen::Ref<const Eigen::VectorXd>& w) const;

  /// Where each variable sits in w (shooting_layout.hpp), without the transcription.
  MultiPhaseLayout layout() const;
  /// One GridTrajectory per phase, each on its own clock [0, T_p] and grid.
  Eigen::VectorXd pack(const std::vector<GridTrajectory>& trajectories) const;
  std::vector<GridTrajectory> unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const;

  /// Σ_p of the phases' integral terms (without the c_T,p·T_p).
  double integralObjective(const Eigen::Ref<const Eigen::VectorXd>& w);

  // Nlp
  int numVariables() const override { return var_offset_.back(); }
  int numConstraints() const override { return m_; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper,
              Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const override;
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override;
  double objectiveScale() const override { return objective_scale_; }
  const std::vector<int>& jacobianRows() const override { return jac_rows_; }
  const std::vector<int>& jacobianCols() const override { return jac_cols_; }
  const std::vector<int>& hessianRows() const override { return hess_rows_; }
  const std::vector<int>& hessianCols() const override { return hess_cols_; }
  double objective(const Eigen::Ref<const Eigen::VectorXd>& w) override;
  void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> gradient) override;
  void constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) override;
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> values) override;
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>& w, double sigma,
                     const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> values) override;

 private:
  int phaseVariables(int p) const { return var_offset_[p + 1] - var_offset_[p]; }

  std::vector<MultipleShooting> phases_;
  std::vector<LinearJunction> junctions_;
  double objective_scale_;
  int m_ = 0;
  int total_row_ = -1;
  double total_lower_ = -kInfinity, total_upper_ = kInfinity;
  int total_jac_offset_ = 0;        // first Jacobian value of the total-duration row
  std::vector<int> var_offset_;     // P + 1
  std::vector<int> row_offset_;     // P
  std::vector<int> junction_row_;   // P − 1
  std::vector<int> jac_offset_;     // P: first Jacobian value of phase p
  std::vector<int> junction_jac_offset_;  // P − 1: first Jacobian value of junction p
  std::vector<int> hess_offset_;    // P + 1
  // The junctions' nonzero entries, all junctions in triplet order: global row and column, value.
  std::vector<int> junction_entry_row_, junction_entry_col_;
  std::vector<double> junction_entry_value_;
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
};

}  // namespace atshift::ocp
