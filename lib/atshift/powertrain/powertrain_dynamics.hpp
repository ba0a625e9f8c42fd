#pragma once
// PowertrainDynamics: the powertrain's dynamics dx/dt = f(x, u) and outputs y(x, u) with one
// set of locked and slipping elements (a gear, or the inertia phase of a shift), docs/model.md
// §11, the paper's (2)–(5) and (17)–(22).
//
// State  x = [ w_e, q_0 .. q_{d-1}, x_flex, w_w ]      (nx = d + 3)
// Control u = [ u_f, tau_0 .. tau_{s-1} ]               (nu = s + 1)
// where q are the speeds of d chosen bodies ("coordinate bodies") that determine every body
// speed through w = G·q, d the degrees of freedom of the locked set (1 in a gear, 1 + the number
// of off-going elements in a shift). The coordinates are picked in the order input, output,
// then the first bodies of the slipping elements, then any body: the turbine speed w_t = q_0
// always, and in a shift q_1 is the output speed (the paper's w_in, w_out). The paper's (25)
// uses every free body speed instead; any minimal set is equally valid and smaller
// (docs/model.md §11).
// tau are the torques of the slipping elements, off-going first, then on-coming.
//
//   (J_e + J_tc,p)·dw_e/dt = T_i(u_f) − T_fr(w_e) − T_p(w_e, w_t)                  (2), (3), (4)
//   dq/dt = S·(reduced accelerations of (18) for T = [T_t, tau, T_f])            (17), (18)
//   dx_flex/dt = w_out/gamma_fd − w_w                                              (21)
//   (m·r_w² + J_w)·dw_w/dt = T_w − T_load(w_w)                                     (22)
// with T_t = xi(phi)·T_p (5, corrected), T_w = k·x_flex + c·(w_out/gamma_fd − w_w) (19),
// T_f = T_w/gamma_fd (20). Because the reduced gearbox's KKT matrix is constant, the map from T to the
// accelerations and to the locked reaction torques is linear: it is computed once (by solves
// with its factorisation) and applied as small dense matrices.
//
// Outputs y (see OutputLayout for the layout): every body speed, T_t, T_p, phi = w_t/w_e, the
// engine's net torque T_i − T_fr, the full-load margin T_i − T_fr − T_e,max(w_e) (<= 0 when
// feasible), T_w, the reaction torque of every locked element, each slipping element's slip
// (w_first − w_second; w_body for a brake) and dissipated power −tau·slip, the vehicle's
// a = dw_w/dt and da/dt, and the tooth force F_j of every gearset.
//
// Tooth forces. F is the multiplier of the kinematic constraints K'·w = 0 in the KKT system (17):
// the internal force of each set, the solution's tail [dw_r/dt; F] of (18). Set j exerts −K_j·F_j
// on its members: for a simple set +S·F_j on the sun, +R·F_j on the ring and −(S+R)·F_j on the
// carrier (double pinion: +S·F_j, −R·F_j, +(R−S)·F_j), so F_j is the tangential force at the
// sun's pitch circle and, by the moment balance of the (massless) planets, at every other mesh of
// the set too (sun–planet, planet–planet, planet–ring), all planets together. A steady simple set
// with the ring held and the sun driven by T: F = T/S, the carrier reacting −(S+R)·T/S (tested).
// Like the reactions, F is linear in T = [T_t, tau, T_f] (a fixed map of the locked set), so its
// rows are L·z + C·p with the turbine-torque primitive. Its unit is N for sets given by radii; a
// set given by teeth has lever arms in ring radii (gearbox.hpp), and F is then the ring mesh
// torque F·R_ring [N·m].
//
// Structure used for exact derivatives: every entry of [f; y] is
//     L·z + C·p(z),    z = [x; u],
// with L and C constant and p a vector of scalar nonlinear primitives, each a function of one
// or two linear features s = B·z (pump torque, turbine torque, friction, road load, the road
// load's rate h'(w_w)·a, phi, the full-load curve, and −tau_k·slip_k). Hence
//     d[f;y]/dz = L + C·(dp/ds)·B,    Hessian of w'[f;y] = sum_k (w'C)_k · B_k'·(d²p_k/ds²)·B_k,
// exact and cheap; each primitive's derivatives come from its component model. Evaluation
// writes only into PowertrainDynamicsData: no allocation.

#include <Eigen/Core>
#include <vector>

#include "atshift/core/debug_check.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_assembly.hpp"
#include "atshift/gearbox/reduced_gearbox.hpp"
#include "atshift/numerics/derivatives.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

/// Index layout of x and u.
struct StateLayout {
  int d = 1;  ///< transmission coordinates
  int s = 0;  ///< slipping elements
  int nx() const { return d + 3; }
  int nu() const { return s + 1; }
  static constexpr int engineSpeed() { return 0; }
  int transmissionSpeed(int k) const { return 1 + k; }
  int turbineSpeed() const { return 1; }
  int torsion() const { return 1 + d; }
  int wheelSpeed() const { return 2 + d; }
  static constexpr int fuel() { return 0; }
  int elementTorque(int k) const { return 1 + k; }
};

/// Index layout of y.
struct OutputLayout {
  int n = 0;  ///< bodies
  int L = 0;  ///< locked elements
  int s = 0;  ///< slipping elements
  int m = 0;  ///< gearsets
  int bodySpeed(int i) const { return i; }
  int turbineTorque() const { return n; }
  int pumpTorque() const { return n + 1; }
  int speedRatio() const { return n + 2; }
  int engineNetTorque() const { return n + 3; }
  int fullLoadMargin() const { return n + 4; }
  int wheelTorque() const { return n + 5; }
  int reactionTorque(int l) const { return n + 6 + l; }
  int slip(int k) const { return n + 6 + L + k; }
  int dissipatedPower(int k) const { return n + 6 + L + s + k; }
  int acceleration() const { return n + 6 + L + 2 * s; }
  int jerk() const { return n + 7 + L + 2 * s; }
  int toothForce(int j) const { return n + 8 + L + 2 * s + j; }
  int size() const { return n + 8 + L + 2 * s + m; }
};

struct PowertrainDynamicsData {
  Eigen::VectorXd z;          ///< [x; u]
  Eigen::VectorXd features;   ///< s = B·z
  Eigen::VectorXd primitives; ///< p(s)
  Eigen::MatrixXd primitive_gradients;  ///< np × 2: dp_k/ds for its (up to) two features
  Eigen::MatrixXd primitive_hessians;   ///< np × 3: d²p_k/ds_a², d²/ds_a ds_b, d²/ds_b²
  Eigen::VectorXd values;     ///< [f; y]
  Eigen::MatrixXd jacobian;   ///< d[f; y]/dz, (nx+ny) × (nx+nu)
  Eigen::MatrixXd hessian;    ///< of w'[f; y] with respect to z, (nx+nu) × (nx+nu)
  Eigen::VectorXd weights_c;  ///< scratch: C'·w
  ModelTag model;             ///< the PowertrainDynamics that made it (debug checks)

  Eigen::Ref<const Eigen::VectorXd> f(int nx) const { return values.head(nx); }
  Eigen::Ref<const Eigen::VectorXd> y(int nx) const { return values.tail(values.size() - nx); }
};

class PowertrainDynamics {
 public:
  /// `locked`: elements held (a gear's engaged elements, or those common to a shift's two
  /// gears). `slipping`: elements whose torques are controls (off-going, then on-coming).
  /// Keeps a copy of `powertrain` (cheap: its gearbox model is shared), so it depends on no
  /// object the caller must keep alive.
  PowertrainDynamics(const Powertrain& powertrain, const std::vector<int>& locked, std::vector<int> slipping,
                     double grade_percent = 0.0);

  static PowertrainDynamics inGear(const Powertrain& powertrain, int gear, double grade_percent = 0.0);
  static PowertrainDynamics inShift(const Powertrain& powertrain, const Shift& shift,
                                    double grade_percent = 0.0);

  const Powertrain& powertrain() const { return powertrain_; }
  /// The gearbox with locked() held, from the gearbox model's cache.
  const ReducedGearbox& reducedGearbox() const { return *reduced_; }
  const StateLayout& state() const { return state_; }
  const OutputLayout& outputs() const { return outputs_; }
  int nx() const { return state_.nx(); }
  int nu() const { return state_.nu(); }
  int ny() const { return outputs_.size(); }
  int nh() const { return nx() + ny(); }  ///< values of [f; y]
  int nz() const { return nx() + nu(); }
  const std::vector<int>& locked() const { return reduced_->locked(); }
  const std::vector<int>& slipping() const { return slipping_; }
  const std::vector<int>& coordinateBodies() const { return coordinate_bodies_; }
  const Eigen::MatrixXd& speedMap() const { return G_; }  ///< w = G·q, n × d
  double gradePercent() const { return grade_percent_; }

  PowertrainDynamicsData createData() const;

  /// Values of f and y at (x, u) into data.values.
  void calc(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds = TableBounds::Check) const;
  /// Values and the Jacobian d[f; y]/d[x; u] into data.jacobian.
  void calcDiff(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds = TableBounds::Check) const;
  /// The Hessian of weights'·[f; y] with respect to [x; u] into data.hessian. data.values is
  /// left as it was: a caller of the Hessian has the values from calc or calcDiff at the same
  /// point, and skipping them saves that pass.
  void calcHessian(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& weights,
                   TableBounds bounds = TableBounds::Check) const;

  /// The state whose body speeds are `body_speeds` (must satisfy the locked set's constraints).
  Eigen::VectorXd stateFromBodySpeeds(double w_e, const Eigen::Ref<const Eigen::VectorXd>& body_speeds,
                                      double x_flex, double w_w) const;

  /// Total kinetic and spring energy at x: ½(J_e+J_p)w_e² + ½ΣJ_i w_i² + ½k·x_flex² + ½(m r² + J_w)w_w².
  double storedEnergy(const Eigen::Ref<const Eigen::VectorXd>& x) const;

 private:
  ModelTag tag_;
  enum Primitive { kPump, kTurbine, kFriction, kRoadLoad, kRoadRate, kPhi, kFullLoad, kFirstDissipation };
  /// z = [x; u], the features s = B·z and the primitives p(s) with their derivatives.
  void evaluateFeatures(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds) const;
  void evaluatePrimitives(PowertrainDynamicsData& data, TableBounds bounds) const;
  void chooseCoordinates();
  void buildLinearStructure();
  /// B and the features' indices (buildLinearStructure's first part); `shaft` is T_w's gradient.
  void buildFeatures(const Eigen::Vector3d& shaft);

  Powertrain powertrain_;           // a copy: components by value, the gearbox model shared
  const ReducedGearbox* reduced_;   // owned by powertrain_.gearbox_model, which outlives it
  std::vector<int> slipping_;
  double grade_percent_;
  double grade_angle_;
  StateLayout state_;
  OutputLayout outputs_;
  std::vector<int> coordinate_bodies_;
  Eigen::MatrixXd G_;
  // [f; y] = L z + C p(z), features s = B z; primitive k uses features feature_a_[k], feature_b_[k] (or -1).
  Eigen::MatrixXd L_, C_, B_;
  // The same three matrices as lists of their nonzeros (they are mostly zero): L by entry, C by
  // column, B by row. Evaluation loops over these only.
  struct Entry {
    int index;
    double value;
  };
  struct MatrixEntry {
    int row, col;
    double value;
  };
  std::vector<MatrixEntry> L_entries_;
  std::vector<std::vector<Entry>> C_columns_, B_rows_;
  void compressStructure();
  std::vector<int> feature_a_, feature_b_;
  int feature_we_ = 0, feature_wt_ = 0, feature_ww_ = 0, feature_tw_ = 0;
  std::vector<int> feature_tau_, feature_slip_;
};

}  // namespace atshift
