#pragma once
// Direct multiple shooting (the paper's transcription, docs/model.md §17) of an OcpProblem into an
// Nlp with exact sparse derivatives.
//
// Grid: N intervals of length h = t_f/N, piecewise-constant controls u_k, and on each interval
// M steps of the classical Runge–Kutta method (RK4) of size h/M on the augmented state
// [x; q], dq/dt = L(x, u) = Σ c_j·h_j(x, u)², q(0) = 0 per interval.
//
// Decision vector (this order), one block z_k = (x_k, u_k, t_k) per interval:
//     w = [ x_0, u_0, t_0, x_1, u_1, t_1, ..., x_{N-1}, u_{N-1}, t_{N-1}, x_N ]
// t_k is interval k's copy of the duration t_f, and t_k − t_{k+1} = 0 ties the copies together
// (a standard device for free final time in multiple shooting). Why copies: with one t_f
// every interval's dynamics, and so every interval block of the Hessian, depend on it; t_f is
// then a dense row and column of Ipopt's KKT matrix, and the sparse LDL' inside Ipopt (MUMPS)
// loses the band structure, so that its time per iteration grows faster than N (the growth
// with and without the copies: docs/development.md, "Design notes"). With copies every
// coupling is between neighbouring blocks and the KKT matrix is banded.
// t_f is always a variable; a fixed duration fixes every copy (equal bounds) and has no links.
//
// Constraints, interval by interval (k = 0..N-1):
//     F(x_k, u_k, t_k) − x_{k+1} = 0                       continuity (nx)
//     t_k − t_{k+1} = 0                                     duration link (k < N-1, free t_f only)
//     path constraints at (x_k, u_k) and at (x_{k+1}, u_k)  both ends of every interval
//         (a constraint on the state alone only at (x_k, u_k), and at the last node: at
//         (x_{k+1}, u_k) it would repeat the next interval's row at (x_{k+1}, u_{k+1}); when it
//         is active the two equal rows make the constraint Jacobian rank deficient and the
//         multipliers non-unique, which Ipopt pays for in regularisation and iterations)
//     interior node constraints at (x_k, u_k), k >= 1
//     state-only path constraints at the RK4 stage points of the interval but its start node
//         (the step points Y_1..Y_{M-1} and the stages between them, where the integrator
//         evaluates the model): a slip direction or a speed ratio imposed at the nodes only can
//         be violated in between (docs/model.md §17). At the step points alone a slip can
//         still cross zero inside a step, between two stage points the integrator evaluates;
//         with the stage points too, a replay finds friction holding to its own tolerance
//         (the figures: benchmarks/RESULTS.md, "Friction holds between the nodes"). Up to
//         M = 7 at every one of the 4M − 1;
//         from M = 8 at every s-th, s = floor(M/4) (pointStride()): 15 to 21 points, spread
//         over the interval as M = 4's are. Why not all: the points resolve the trajectory
//         between the controls' switches, which M = 4's already do, while a larger M resolves a
//         stiff mode for the integration; and the rows of one interval all depend on the same
//         z_k, so MUMPS amalgamates them into one dense front of their number (docs/model.md
//         §17 has a long shift's cost either way).
// and after the intervals, the final conditions e(x_N) of the problem (if any), and where the
// integral is bounded (OcpProblem::integral_upper) one row Σ_k q_k(end) / Q_max <= 1, dense in
// every interval's z_k (its Jacobian is the objective's integral gradient, its Hessian the
// integral's with the row's multiplier / Q_max as the quadrature state's adjoint seed).
// Objective: c_T·t_0 + Σ_k q_k(end), or c_T·t_0 alone where the integral is bounded.
//
// The ends are what the problem fixes in x_initial and x_final; nothing is imposed on the
// first and last interval's controls. (Stationarity rows f(x_0, u_0) = 0, f(x_N, u_{N-1}) = 0
// would freeze the states over both end intervals with piecewise-constant controls and inflate
// a minimum time by N/(N−2): a steady end state is held by its holding controls before t = 0
// and after t_f, and the controls may jump at both ends.)
//
// Derivatives: forward sensitivities through every RK4 stage give the Jacobian of F and q;
// the Hessian of λ_k'F + σ·q per interval is exact, by forward-over-reverse differentiation
// of the RK4 steps (one StageFunction Hessian of the adjoint-weighted dynamics per stage).
// The node constraints contribute the StageFunction's Hessian with their multipliers; the
// start node (x_k, u_k) is the first RK4 stage point, so its values, Jacobian and Hessian come
// with that stage's evaluations (one model call fewer of each per interval); the inner step
// points are the first stage points of their steps, and their constraints likewise.
// StageFunction::calcHessian is self-contained (stage_function.hpp): the transcription calls
// calcDiff before it only where it needs the Jacobian itself (the integrand's outer products).
// Forward sweeps are cached by w: f, ∇f, g and the Jacobian at one w cost one sweep.

#include <algorithm>
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "atshift/numerics/runge_kutta.hpp"
#include "atshift/ocp/nlp.hpp"
#include "atshift/ocp/ocp_problem.hpp"
#include "atshift/ocp/shooting_layout.hpp"

namespace atshift::ocp {

struct MultipleShootingOptions {
  int intervals = 50;  ///< N
  int substeps = 4;    ///< M, RK4 steps per interval
};

/// A trajectory on the grid: X is nx × (N+1), U is nu × N.
struct GridTrajectory {
  Eigen::MatrixXd X, U;
  double t_final = 0.0;
};

class MultipleShooting : public Nlp {
 public:
  MultipleShooting(OcpProblem problem, const MultipleShootingOptions& options);

  const OcpProblem& problem() const { return problem_; }
  int intervals() const { return N_; }
  int substeps() const { return M_; }
  /// Where each variable sits in w (shooting_layout.hpp), without the transcription.
  ShootingLayout layout() const { return {nx_, nu_, N_}; }
  int stateIndex(int node) const { return node * nz_; }
  int controlIndex(int interval) const { return interval * nz_ + nx_; }
  /// Interval k's copy of the duration (k = 0..N-1); timeIndex() is copy 0, which carries the
  /// objective's c_T and the duration bounds.
  int timeIndex(int interval = 0) const { return timeIndexOf(nx_, nu_, interval); }
  /// The same for any problem of nx states and nu controls, without building its transcription.
  static int timeIndexOf(int nx, int nu, int interval = 0) { return ShootingLayout{nx, nu, interval + 1}.timeIndex(interval); }
  /// Sets every copy of the duration in w to t_final.
  void setDuration(Eigen::Ref<Eigen::VectorXd> w, double t_final) const;
  int continuityRow(int interval) const { return interval_row_[interval]; }
  /// First row of the final conditions e(x_N) (OcpProblem::final_conditions), after every interval's rows.
  int finalConditionRow() const { return final_row_; }
  /// The row of the bounded integral (OcpProblem::integral_upper), the last one; -1 without.
  int integralRow() const { return problem_.integralConstrained() ? final_row_ + nf_ : -1; }

  Eigen::VectorXd pack(const GridTrajectory& trajectory) const;
  GridTrajectory unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const;

  /// What a row of g or an entry of w stands for (a verdict names what must give, elastic_nlp.hpp).
  struct Meaning {
    enum Kind {
      Continuity,    ///< F(x_k, u_k, t_k) − x_{k+1}, entry = the state
      DurationLink,  ///< t_k − t_{k+1}
      Path,          ///< a path constraint at a node or an RK4 stage point; entry = its index into h
      InteriorNode,  ///< an interior node constraint; entry = its index into h
      Final,         ///< a final condition; entry = its index into the final conditions' values
      Integral,      ///< the bounded integral
      State,         ///< x at node `interval` (its node), entry = the state
      Control,       ///< u_k, entry = the control
      Duration,      ///< a copy of t_f
    } kind = Continuity;
    int interval = 0;  ///< the interval (the node for State)
    int entry = 0;
    /// Where it holds, as a fraction of the duration t_f (the node's, or the stage point's time).
    double time_fraction = 0.0;
  };
  Meaning constraintMeaning(int row) const;
  Meaning variableMeaning(int index) const;
  /// Not relaxable: the continuity rows and duration links (they are the dynamics), the given
  /// start x_0 and the duration's copies (the caller chooses the durations a verdict admits).
  bool relaxableConstraint(int row) const override;
  bool relaxableBound(int index) const override;

  // Nlp
  int numVariables() const override { return n_; }
  int numConstraints() const override { return m_; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper,
              Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const override;
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override;
  double objectiveScale() const override { return problem_.objective_scale; }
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

  /// The integral Σ_k q_k at w (without c_T·t_f), in the objective or bounded.
  double integralObjective(const Eigen::Ref<const Eigen::VectorXd>& w);

  /// One RK4 step of the forward sweep at w, as the transcription took it: its start time
  /// (from the phase's start), its length, its start point x and the interval's control u, and
  /// the stage function's values h_i at its four stage points (h_0 at x), with RK4's weights
  /// b_i = 1/6, 1/3, 1/3, 1/6, so that Σ_i step·b_i·g(h_i) is the sweep's own quadrature of
  /// any integrand g of the values.
  struct Step {
    double t = 0.0, length = 0.0;
    const Eigen::VectorXd* x = nullptr;
    Eigen::Ref<const Eigen::VectorXd> u;
    const Eigen::VectorXd* h[4] = {nullptr, nullptr, nullptr, nullptr};
    static constexpr const double (&kWeights)[4] = rk4::kWeight;
  };
  /// Calls `visit` for every RK4 step of every interval at w, in time order, from the cached
  /// forward sweep (the samples and quadratures of a solution then come from the very steps
  /// the NLP integrated, not from an integration written again). `last` gets h at the last
  /// node (x_N, u_{N-1}).
  template <class Visit>
  void visitSteps(const Eigen::Ref<const Eigen::VectorXd>& w, Visit&& visit, Eigen::VectorXd* last = nullptr);

 private:
  struct StageRecord {      // one RK4 stage of one step of one interval
    Eigen::VectorXd X;      // stage point (nx)
    Eigen::MatrixXd SX;     // dX/dz (nx × nz), z = (x_k, u_k, t_k)
    Eigen::VectorXd K;      // f_aug at the stage (nx+1)
    Eigen::MatrixXd SK;     // dK/dz
    Eigen::MatrixXd J;      // d f_aug / d(x, u) ((nx+1) × (nx+nu))
    Eigen::VectorXd h;      // stage function values (nh)
    Eigen::MatrixXd Jc;     // d(state-only constraints)/dx at the stage point (nc × nx; all but the start node)
  };
  struct NodeRecord {       // the stage function at a node, with its Jacobian
    Eigen::VectorXd h;
    Eigen::MatrixXd J;
  };

  /// Path constraints imposed at the end node (x_{k+1}, u_k) of interval k: those that depend
  /// on the control, and on the last interval all of them (see the header comment).
  const std::vector<int>& endPath(int interval) const {
    return interval + 1 < N_ ? end_path_control_ : end_path_all_;
  }
  int linkRows(int interval) const { return interval + 1 < N_ && problem_.freeFinalTime() ? 1 : 0; }
  int pathRow(int interval) const { return interval_row_[interval] + nx_ + linkRows(interval); }
  /// Points of an interval where the state-only constraints hold besides its start node: every
  /// pointStride()-th RK4 stage point after the first (the inner step points and the stages
  /// between them; every one for M < 2·kSubstepsPerStride = 8).
  int innerPoints() const { return (4 * M_ - 1) / pointStride(); }
  int pointStride() const { return std::max(1, M_ / kSubstepsPerStride); }
  static constexpr int kSubstepsPerStride = 4;
  /// Whether stage j (0..4M−1, in the order of the steps) of an interval is an inner point, and which.
  int innerPointIndex(int stage) const {
    return stage > 0 && stage % pointStride() == 0 ? stage / pointStride() - 1 : -1;
  }
  const StageRecord& innerPoint(int interval, int q) const {
    return stages_[static_cast<std::size_t>(interval) * M_ * 4 + static_cast<std::size_t>(q + 1) * pointStride()];
  }
  /// First row of interval k's state-only constraints at its inner points (innerPoints()·nc rows).
  int stageRow(int interval) const {
    return pathRow(interval) + np_ + static_cast<int>(endPath(interval).size()) + (interval >= 1 ? ni_ : 0);
  }
  /// h at the start node (x_k, u_k), the first RK4 stage point of interval k.
  const Eigen::VectorXd& startValues(int interval) const {
    return stages_[static_cast<std::size_t>(interval) * M_ * 4].h;
  }
  void buildPatterns();
  void sweep(const Eigen::Ref<const Eigen::VectorXd>& w);
  void evaluateAugmented(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                         StageRecord& record);
  void intervalHessian(int k, const Eigen::Ref<const Eigen::VectorXd>& w, const Eigen::Ref<const Eigen::VectorXd>& lambda_x,
                       double sigma, Eigen::Ref<Eigen::MatrixXd> H);
  void nodeHessian(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& weights, Eigen::Ref<Eigen::MatrixXd> H);

  OcpProblem problem_;
  int N_, M_, nx_, nu_, nh_, nz_, n_, m_;
  int np_, ni_, nc_, nf_ = 0, final_row_ = 0;
  std::vector<int> end_path_all_, end_path_control_;  // indices into problem_.path_constraints
  std::vector<int> stage_path_;      // the state-only ones, imposed at the inner stage points too
  std::vector<int> interval_row_;   // first row of each interval's block
  std::vector<int> jac_rows_, jac_cols_, hess_rows_, hess_cols_;
  std::vector<std::vector<int>> interval_hessian_index_;  // per interval, nz×nz local → nnz (or -1)
  std::vector<std::vector<int>> end_node_hessian_index_;  // per interval, (nx+nu)² local (x_{k+1}, u_k) → nnz

  std::unique_ptr<StageData> stage_data_;
  std::unique_ptr<StageData> final_data_;  // of problem_.final_conditions
  Eigen::VectorXd no_control_;             // the final conditions' (empty) control
  std::vector<StageRecord> stages_;       // N × M × 4
  std::vector<NodeRecord> end_nodes_;          // per interval: h and its Jacobian at (x_{k+1}, u_k)
  std::vector<Eigen::MatrixXd> start_jacobians_;  // per interval: dh/d(x, u) at (x_k, u_k)
  Eigen::MatrixXd F_;                      // nx × N: end states of each interval
  Eigen::MatrixXd SF_;                     // per interval blocks: (nx+1) × nz, stacked as (nx+1) × (N·nz)
  Eigen::VectorXd q_;                      // N
  Eigen::VectorXd cached_w_;
  bool cache_valid_ = false;
  // scratch
  Eigen::VectorXd weights_, start_weights_, stage_weights_, Y_, x_scratch_;
  Eigen::MatrixXd SY_, H_local_, H_node_, H_stage_;
  std::vector<Eigen::VectorXd> Kbar_, Xbar_;
  std::vector<Eigen::MatrixXd> dKbar_, dXbar_;
  Eigen::MatrixXd dZ_;
};

template <class Visit>
void MultipleShooting::visitSteps(const Eigen::Ref<const Eigen::VectorXd>& w, Visit&& visit, Eigen::VectorXd* last) {
  sweep(w);
  for (int k = 0; k < N_; ++k) {
    const double length = w[timeIndex(k)] / (N_ * M_);
    for (int s = 0; s < M_; ++s) {
      const StageRecord* rec = &stages_[(static_cast<std::size_t>(k) * M_ + s) * 4];
      Step step{(k * M_ + s) * length, length, &rec[0].X, w.segment(controlIndex(k), nu_), {}};
      for (int i = 0; i < 4; ++i) step.h[i] = &rec[i].h;
      visit(static_cast<const Step&>(step));
    }
  }
  if (last) *last = end_nodes_[N_ - 1].h;
}

}  // namespace atshift::ocp
