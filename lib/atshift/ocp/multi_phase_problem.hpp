#pragma once
// MultiPhaseProblem: a sequence of P optimal-control phases joined at their switch times.
//
// Phase p (p = 0..P-1) is an OcpProblem on its own clock τ ∈ [0, T_p], with its own model
// h_p(x_p, u_p) (state and control dimensions nx_p, nu_p may differ from phase to phase), bounds,
// path and node constraints, ends, objective terms and duration bounds (fixed or free):
//
//   minimise    Σ_p [ c_T,p·T_p + ∫_0^T_p Σ_k c_p,k·h_p,k(x_p, u_p)² dτ ]
//   subject to  every phase's own OcpProblem constraints (ocp_problem.hpp)
//               A_p·x_p(T_p) + B_p·x_{p+1}(0) = c_p      junction p → p+1 (r_p rows), p = 0..P-2
//
// On the common clock phase p runs over [t_p, t_p + T_p] with t_0 = 0 and t_{p+1} = t_p + T_p;
// the switch times are t_1 .. t_{P-1} and the whole horizon ends at t_P = Σ_p T_p.
//
// The objective is the sum of the phases' objectives, each in its own OcpProblem terms (so a
// minimum total time is c_T,p = 1 in every phase). There is one objective scale, this problem's
// objective_scale; the phases' own OcpProblem::objective_scale is not used.
//
// Junctions are linear and only equalities. A_p is r_p × nx_p, B_p is r_p × nx_{p+1}, c_p has r_p
// entries. This covers
//   - the usual state map x_{p+1}(0) = P·x_p(T_p) + o:  A = P, B = −I, c = −o  (stateMap()),
//     including a reduced or re-coordinated state (P of size nx_{p+1} × nx_p);
//   - extra linear end conditions at the switch, e.g. a slip that must be zero: a row of A with
//     a zero row of B (append()).
// The phases' own x_final (phase p) and x_initial (phase p+1) are then usually NaN (free): a
// fixed entry there and a junction row that also fixes it make the constraint Jacobian rank
// deficient (Ipopt copes, at the price of regularisation). Nothing here checks for that.
//
// The duration bounds are per phase, and optionally on the whole horizon:
//               total_lower ≤ Σ_p T_p ≤ total_upper      (one linear row, when either is finite)
// which fixes a multi-phase problem's total duration while its switch times stay free (min A of
// a shift whose phases end at events). That row couples every phase's duration, P entries, one
// per phase: it leaves the KKT matrix banded but for those P columns. A free phase with
// t_final_lower = 0 may collapse to zero length; give free phases a positive lower bound.

#include <Eigen/Core>
#include <stdexcept>
#include <utility>
#include <vector>

#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/ocp_problem.hpp"
#include "atshift/ocp/shooting_layout.hpp"

namespace atshift::ocp {

/// One phase: its problem and how it is transcribed (interval count N_p, RK4 substeps M_p).
struct Phase {
  OcpProblem problem;
  MultipleShootingOptions options;
};

/// A·x_p(T_p) + B·x_{p+1}(0) = c, between phase p (A: r × nx_p) and phase p+1 (B: r × nx_{p+1}).
struct LinearJunction {
  Eigen::MatrixXd A, B;
  Eigen::VectorXd c;

  int rows() const { return static_cast<int>(c.size()); }

  /// Stacks the rows of `more` under these (both between the same two phases). Throws
  /// std::invalid_argument when the column counts differ (Eigen does not check in Release).
  LinearJunction& append(const LinearJunction& more) {
    const Eigen::Index r = c.size(), s = more.c.size();
    if (more.A.rows() != s || more.B.rows() != s || A.rows() != r || B.rows() != r)
      throw std::invalid_argument("LinearJunction::append: A, B and c must have the same number of rows");
    if (r > 0 && (A.cols() != more.A.cols() || B.cols() != more.B.cols()))
      throw std::invalid_argument("LinearJunction::append: the junctions join phases of different nx");
    LinearJunction stacked;
    stacked.A.resize(r + s, more.A.cols());
    stacked.B.resize(r + s, more.B.cols());
    stacked.c.resize(r + s);
    // A junction that has no rows yet may have no columns either: take the columns from `more`.
    if (r > 0) {
      stacked.A.topRows(r) = A;
      stacked.B.topRows(r) = B;
      stacked.c.head(r) = c;
    }
    stacked.A.bottomRows(s) = more.A;
    stacked.B.bottomRows(s) = more.B;
    stacked.c.tail(s) = more.c;
    *this = std::move(stacked);
    return *this;
  }
};

/// x_{p+1}(0) = P·x_p(T_p) + offset, P of size nx_{p+1} × nx_p: A = P, B = −I, c = −offset.
inline LinearJunction stateMap(const Eigen::MatrixXd& P, const Eigen::VectorXd& offset) {
  return {P, -Eigen::MatrixXd::Identity(P.rows(), P.rows()), -offset};
}

/// x_{p+1}(0) = x_p(T_p) (the same nx on both sides).
inline LinearJunction continuity(int nx) {
  return stateMap(Eigen::MatrixXd::Identity(nx, nx), Eigen::VectorXd::Zero(nx));
}

/// Rows a·x_p(T_p) = c that involve the end of phase p alone (e.g. a slip that must vanish at
/// the switch): B is zero, with nx_next columns.
inline LinearJunction endCondition(const Eigen::MatrixXd& a, const Eigen::VectorXd& c, int nx_next) {
  return {a, Eigen::MatrixXd::Zero(a.rows(), nx_next), c};
}

struct MultiPhaseProblem {
  std::vector<Phase> phases;               ///< P >= 1
  std::vector<LinearJunction> junctions;   ///< P − 1: junctions[p] joins phase p to phase p+1
  double objective_scale = 1.0;            ///< the solver minimises objective_scale × Σ_p objective_p
  /// Bounds on Σ_p T_p; both infinite (the default): no such row.
  double total_duration_lower = -kInfinity, total_duration_upper = kInfinity;
  bool hasTotalDuration() const { return total_duration_lower > -kInfinity || total_duration_upper < kInfinity; }
  /// Where each phase's variables sit in w (shooting_layout.hpp), without its transcription.
  MultiPhaseLayout layout() const {
    std::vector<ShootingLayout> each;
    for (const Phase& p : phases) each.push_back({p.problem.nx(), p.problem.nu(), p.options.intervals});
    return MultiPhaseLayout(std::move(each));
  }
};

}  // namespace atshift::ocp
