#include "atshift/powertrain/powertrain_dynamics.hpp"

#include <Eigen/LU>
#include <stdexcept>

namespace atshift {

PowertrainDynamics::PowertrainDynamics(const Powertrain& powertrain, const std::vector<int>& locked,
                                           std::vector<int> slipping, double grade_percent)
    : powertrain_(powertrain),
      reduced_(&powertrain.gearboxModel().reducedGearbox(locked)),
      slipping_(std::move(slipping)),
      grade_percent_(grade_percent),
      grade_angle_(gradeAngleFromPercent(grade_percent)) {
  chooseCoordinates();
  state_.d = static_cast<int>(coordinate_bodies_.size());
  state_.s = static_cast<int>(slipping_.size());
  outputs_.n = powertrain.gearbox().numBodies();
  outputs_.L = static_cast<int>(reduced_->locked().size());
  outputs_.s = state_.s;
  outputs_.m = powertrain.gearbox().numGearsets();
  buildLinearStructure();
  compressStructure();
}

void PowertrainDynamics::compressStructure() {
  for (int r = 0; r < L_.rows(); ++r)
    for (int c = 0; c < L_.cols(); ++c)
      if (L_(r, c) != 0.0) L_entries_.push_back({r, c, L_(r, c)});
  C_columns_.assign(C_.cols(), {});
  for (int c = 0; c < C_.cols(); ++c)
    for (int r = 0; r < C_.rows(); ++r)
      if (C_(r, c) != 0.0) C_columns_[c].push_back({r, C_(r, c)});
  B_rows_.assign(B_.rows(), {});
  for (int r = 0; r < B_.rows(); ++r)
    for (int c = 0; c < B_.cols(); ++c)
      if (B_(r, c) != 0.0) B_rows_[r].push_back({c, B_(r, c)});
}

PowertrainDynamics PowertrainDynamics::inGear(const Powertrain& powertrain, int gear, double grade_percent) {
  return PowertrainDynamics(powertrain, powertrain.gearbox().gears[gear].engaged, {}, grade_percent);
}

PowertrainDynamics PowertrainDynamics::inShift(const Powertrain& powertrain, const Shift& shift,
                                                   double grade_percent) {
  std::vector<int> slipping = shift.off_going;
  slipping.insert(slipping.end(), shift.on_coming.begin(), shift.on_coming.end());
  return PowertrainDynamics(powertrain, shift.locked, slipping, grade_percent);
}

void PowertrainDynamics::chooseCoordinates() {
  const Gearbox& gearbox = powertrain_.gearbox();
  const int n = gearbox.numBodies();
  const int r = reduced_->numReduced();
  // Null space of K_r' in reduced coordinates, expanded to every body.
  const Eigen::MatrixXd Kr = Eigen::MatrixXd(reduced_->kktMatrix()).block(0, r, r, reduced_->numGearsets());
  const Eigen::MatrixXd kernel = Eigen::MatrixXd(Kr.transpose()).fullPivLu().kernel();
  const int d = static_cast<int>(kernel.cols());
  Eigen::MatrixXd N(n, d);
  for (int k = 0; k < d; ++k) {
    Eigen::VectorXd column(n);
    reduced_->expandSpeeds(kernel.col(k), column);
    N.col(k) = column;
  }
  std::vector<int> candidates{gearbox.input, gearbox.output};
  for (int e : slipping_) candidates.push_back(gearbox.elements[e].first);
  for (int i = 0; i < n; ++i) candidates.push_back(i);
  int rank = 0;
  for (int body : candidates) {
    if (rank == d) break;
    bool seen = false;
    for (int chosen : coordinate_bodies_) seen = seen || chosen == body;
    if (seen) continue;
    Eigen::MatrixXd rows(rank + 1, d);
    for (int k = 0; k < rank; ++k) rows.row(k) = N.row(coordinate_bodies_[k]);
    rows.row(rank) = N.row(body);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(rows);
    lu.setThreshold(1e-10);
    if (lu.rank() == rank + 1) {
      coordinate_bodies_.push_back(body);
      ++rank;
    }
  }
  if (rank != d || coordinate_bodies_.front() != gearbox.input)
    throw std::invalid_argument("the locked set leaves no speed coordinates starting with the input body");
  Eigen::MatrixXd selected(d, d);
  for (int k = 0; k < d; ++k) selected.row(k) = N.row(coordinate_bodies_[k]);
  G_ = N * selected.fullPivLu().inverse();
}

void PowertrainDynamics::buildFeatures(const Eigen::Vector3d& shaft) {
  // Features s = B z: the engine, turbine and wheel speeds, the wheel torque, and each slipping
  // element's torque and slip; each nonlinear term of the dynamics reads one or two of them.
  const Gearbox& gearbox = powertrain_.gearbox();
  const int d = state_.d, s = state_.s, nz = this->nz();
  const int u0 = state_.nx();  // first control in z
  const int n_features = 4 + 2 * s;
  B_ = Eigen::MatrixXd::Zero(n_features, nz);
  feature_we_ = 0;
  feature_wt_ = 1;
  feature_ww_ = 2;
  feature_tw_ = 3;
  B_(feature_we_, StateLayout::engineSpeed()) = 1.0;
  B_.row(feature_wt_).segment(1, d) = G_.row(gearbox.input);
  B_(feature_ww_, state_.wheelSpeed()) = 1.0;
  B_(feature_tw_, state_.torsion()) = shaft[0];
  B_.row(feature_tw_).segment(1, d) += shaft[1] * G_.row(gearbox.output);
  B_(feature_tw_, state_.wheelSpeed()) += shaft[2];
  feature_tau_.resize(s);
  feature_slip_.resize(s);
  for (int j = 0; j < s; ++j) {
    feature_tau_[j] = 4 + j;
    feature_slip_[j] = 4 + s + j;
    B_(feature_tau_[j], u0 + state_.elementTorque(j)) = 1.0;
    const ShiftElement& element = gearbox.elements[slipping_[j]];
    B_.row(feature_slip_[j]).segment(1, d) = G_.row(element.first);
    if (element.second != kHousing) B_.row(feature_slip_[j]).segment(1, d) -= G_.row(element.second);
  }
  const int np = kFirstDissipation + s;
  feature_a_.assign(np, -1);
  feature_b_.assign(np, -1);
  feature_a_[kPump] = feature_we_;     feature_b_[kPump] = feature_wt_;
  feature_a_[kTurbine] = feature_we_;  feature_b_[kTurbine] = feature_wt_;
  feature_a_[kFriction] = feature_we_;
  feature_a_[kRoadLoad] = feature_ww_;
  feature_a_[kRoadRate] = feature_ww_; feature_b_[kRoadRate] = feature_tw_;
  feature_a_[kPhi] = feature_we_;      feature_b_[kPhi] = feature_wt_;
  feature_a_[kFullLoad] = feature_we_;
  for (int j = 0; j < s; ++j) {
    feature_a_[kFirstDissipation + j] = feature_tau_[j];
    feature_b_[kFirstDissipation + j] = feature_slip_[j];
  }

}

void PowertrainDynamics::buildLinearStructure() {
  const Powertrain& pt = powertrain_;
  const Gearbox& gearbox = pt.gearbox();
  const int n = gearbox.numBodies();
  const int d = state_.d, s = state_.s, nx = state_.nx(), nz = this->nz();
  // The drive shaft's equations are linear, so the dynamics take their coefficients from the
  // component itself (driveline.hpp): T_w (19) = shaft·(x_flex, w_out, w_w), gradient
  // (k, c/gamma_fd, −c), and dx_flex/dt (21) = twist·(w_out, w_w), gradient (1/gamma_fd, −1).
  const Eigen::Vector3d shaft = pt.driveline.wheelTorqueDerivatives(0.0, 0.0, 0.0).gradient;
  const Eigen::Vector2d twist = pt.driveline.torsionRateDerivatives(0.0, 0.0).gradient;
  // (20) T_f = T_w/gamma_fd and (22) dw_w/dt = (T_w − T_load)/M are linear too: their
  // coefficients come from the components (driveline.hpp, vehicle_model.hpp).
  const auto finalDrive = [&](double wheel_torque) { return pt.driveline.finalDriveTorque(wheel_torque); };
  const auto acceleration = [&](double wheel_torque, double road_load) {
    return pt.vehicle.accelerationFromTorques(wheel_torque, road_load);
  };
  const auto accelerationOf = [&](const Eigen::Ref<const Eigen::RowVectorXd>& wheel_torque) -> Eigen::RowVectorXd {
    return wheel_torque.unaryExpr([&](double t) { return acceleration(t, 0.0); });
  };
  const double per_road_load = acceleration(0.0, 1.0);  // −1/M
  const double Je = pt.engine.inertia() + pt.torque_converter.pumpInertia();
  const double Tpf = pt.engine.indicatedTorquePerFuel();
  const int u0 = nx;  // first control in z

  buildFeatures(shaft);
  const int np = kFirstDissipation + s;

  // Linear maps of the reduced gearbox: unit solves for T_t, each slipping tau, T_f.
  const GearboxAssembly& assembly = powertrain_.gearboxModel().assembly();
  const int n_inputs = s + 2;
  const int m = outputs_.m, r = reduced_->numReduced();
  Eigen::MatrixXd accelerations(n, n_inputs), reactions(outputs_.L, n_inputs), tooth_forces(m, n_inputs);
  ReducedGearboxData reduced_data = reduced_->createData();
  for (int column = 0; column < n_inputs; ++column) {
    Eigen::VectorXd T = Eigen::VectorXd::Zero(assembly.numTorques());
    if (column == 0) T[GearboxAssembly::turbineTorqueIndex()] = 1.0;
    else if (column == n_inputs - 1) T[assembly.finalDriveTorqueIndex()] = 1.0;
    else T[GearboxAssembly::elementTorqueIndex(slipping_[column - 1])] = 1.0;
    reduced_->solve(T, reduced_data);
    reduced_->computeReactionTorques(T, reduced_data);
    accelerations.col(column) = reduced_data.body_accelerations;
    reactions.col(column) = reduced_data.reaction_torques;
    tooth_forces.col(column) = reduced_data.solution.segment(r, m);  // [dw_r/dt; F]
  }
  const int tf = n_inputs - 1;

  const int nout = nx + outputs_.size();
  L_ = Eigen::MatrixXd::Zero(nout, nz);
  C_ = Eigen::MatrixXd::Zero(nout, np);
  // A torque vector T = [p_turbine, tau, T_f(B_tw)] mapped by `map` into row `row`.
  auto addTorqueMap = [&](int row, const Eigen::Ref<const Eigen::RowVectorXd>& map, double scale) {
    C_(row, kTurbine) += scale * map[0];
    for (int j = 0; j < s; ++j) L_(row, u0 + state_.elementTorque(j)) += scale * map[1 + j];
    L_.row(row) += finalDrive(scale * map[tf]) * B_.row(feature_tw_);
  };

  // f
  L_(0, u0 + StateLayout::fuel()) = Tpf / Je;
  C_(0, kPump) = -1.0 / Je;
  C_(0, kFriction) = -1.0 / Je;
  for (int q = 0; q < d; ++q) addTorqueMap(state_.transmissionSpeed(q), accelerations.row(coordinate_bodies_[q]), 1.0);
  L_.row(state_.torsion()).segment(1, d) = twist[0] * G_.row(gearbox.output);
  L_(state_.torsion(), state_.wheelSpeed()) = twist[1];
  L_.row(state_.wheelSpeed()) = accelerationOf(B_.row(feature_tw_));
  C_(state_.wheelSpeed(), kRoadLoad) = per_road_load;

  // y
  const OutputLayout& y = outputs_;
  for (int i = 0; i < n; ++i) L_.row(nx + y.bodySpeed(i)).segment(1, d) = G_.row(i);
  C_(nx + y.turbineTorque(), kTurbine) = 1.0;
  C_(nx + y.pumpTorque(), kPump) = 1.0;
  C_(nx + y.speedRatio(), kPhi) = 1.0;
  L_(nx + y.engineNetTorque(), u0 + StateLayout::fuel()) = Tpf;
  C_(nx + y.engineNetTorque(), kFriction) = -1.0;
  L_(nx + y.fullLoadMargin(), u0 + StateLayout::fuel()) = Tpf;
  C_(nx + y.fullLoadMargin(), kFriction) = -1.0;
  C_(nx + y.fullLoadMargin(), kFullLoad) = -1.0;
  L_.row(nx + y.wheelTorque()) = B_.row(feature_tw_);
  for (int l = 0; l < y.L; ++l) addTorqueMap(nx + y.reactionTorque(l), reactions.row(l), 1.0);
  for (int j = 0; j < s; ++j) {
    L_.row(nx + y.slip(j)) = B_.row(feature_slip_[j]);
    C_(nx + y.dissipatedPower(j), kFirstDissipation + j) = 1.0;
  }
  for (int j = 0; j < m; ++j) addTorqueMap(nx + y.toothForce(j), tooth_forces.row(j), 1.0);
  L_.row(nx + y.acceleration()) = accelerationOf(B_.row(feature_tw_));
  C_(nx + y.acceleration(), kRoadLoad) = per_road_load;
  // da/dt = (dT_w/dt − dT_load/dt)/M, (22) applied to the rates (it is linear), with dT_w/dt
  // the chain rule through T_w's gradient, k·dx_flex/dt + (c/gamma)·dw_out/dt − c·a, and
  // dT_load/dt = h'(w_w)·a the road-load rate primitive.
  const int jerk = nx + y.jerk();
  L_.row(jerk).segment(1, d) += acceleration(shaft[0] * twist[0], 0.0) * G_.row(gearbox.output);
  L_(jerk, state_.wheelSpeed()) += acceleration(shaft[0] * twist[1], 0.0);
  addTorqueMap(jerk, accelerations.row(gearbox.output), acceleration(shaft[1], 0.0));
  // The damping term −c·a/M with a = (T_w − T_load)/M: acceleration(acceleration(−c, 0), 0) in
  // exact arithmetic, written as −c/M² because its rounding moves the degenerate min-jerk solves
  // at the front's end (their Ipopt iterations change with one ulp here).
  const double M = pt.vehicle.effectiveInertia();
  const double damping_rate = shaft[2] / (M * M);
  L_.row(jerk) += damping_rate * B_.row(feature_tw_);
  C_(jerk, kRoadLoad) -= damping_rate;
  C_(jerk, kRoadRate) = per_road_load;
}


PowertrainDynamicsData PowertrainDynamics::createData() const {
  PowertrainDynamicsData data;
  data.model = tag_;
  const int np = static_cast<int>(feature_a_.size());
  data.z = Eigen::VectorXd::Zero(nz());
  data.features = Eigen::VectorXd::Zero(B_.rows());
  data.primitives = Eigen::VectorXd::Zero(np);
  data.primitive_gradients = Eigen::MatrixXd::Zero(np, 2);
  data.primitive_hessians = Eigen::MatrixXd::Zero(np, 3);
  data.values = Eigen::VectorXd::Zero(L_.rows());
  data.jacobian = Eigen::MatrixXd::Zero(L_.rows(), nz());
  data.hessian = Eigen::MatrixXd::Zero(nz(), nz());
  data.weights_c = Eigen::VectorXd::Zero(np);
  return data;
}

void PowertrainDynamics::evaluatePrimitives(PowertrainDynamicsData& data, TableBounds bounds) const {
  const Powertrain& pt = powertrain_;
  const Eigen::VectorXd& s = data.features;
  const double we = s[feature_we_], wt = s[feature_wt_], ww = s[feature_ww_], tw = s[feature_tw_];
  auto set2 = [&](int k, const Derivatives<2>& v) {
    data.primitives[k] = v.value;
    data.primitive_gradients(k, 0) = v.gradient[0];
    data.primitive_gradients(k, 1) = v.gradient[1];
    data.primitive_hessians(k, 0) = v.hessian(0, 0);
    data.primitive_hessians(k, 1) = v.hessian(0, 1);
    data.primitive_hessians(k, 2) = v.hessian(1, 1);
  };
  auto set1 = [&](int k, const Derivatives1D& v) {
    data.primitives[k] = v.value;
    data.primitive_gradients(k, 0) = v.first;
    data.primitive_gradients(k, 1) = 0.0;
    data.primitive_hessians(k, 0) = v.second;
    data.primitive_hessians(k, 1) = 0.0;
    data.primitive_hessians(k, 2) = 0.0;
  };
  set2(kPump, pt.torque_converter.pumpTorque(we, wt, bounds));
  set2(kTurbine, pt.torque_converter.turbineTorque(we, wt, bounds));
  set1(kFriction, pt.engine.frictionTorque(we));
  const Derivatives1D road = pt.vehicle.roadLoadTorque(ww, grade_angle_);
  set1(kRoadLoad, road);
  // The vehicle model orders the rate's variables (T_w, w_w), the features here (w_w, T_w).
  const Derivatives<2> rate = pt.vehicle.roadLoadRate(tw, ww, grade_angle_);
  Derivatives<2> rate_ww_tw;
  rate_ww_tw.value = rate.value;
  rate_ww_tw.gradient << rate.gradient[1], rate.gradient[0];
  rate_ww_tw.hessian << rate.hessian(1, 1), rate.hessian(1, 0), rate.hessian(0, 1), rate.hessian(0, 0);
  set2(kRoadRate, rate_ww_tw);
  set2(kPhi, TorqueConverterModel::speedRatio(we, wt));
  set1(kFullLoad, pt.engine.maxNetTorque(we, bounds));
  for (int j = 0; j < state_.s; ++j) {
    const int k = kFirstDissipation + j;
    const double tau = s[feature_tau_[j]], slip = s[feature_slip_[j]];
    data.primitives[k] = -tau * slip;
    data.primitive_gradients(k, 0) = -slip;
    data.primitive_gradients(k, 1) = -tau;
    data.primitive_hessians(k, 0) = 0.0;
    data.primitive_hessians(k, 1) = -1.0;
    data.primitive_hessians(k, 2) = 0.0;
  }
}

void PowertrainDynamics::evaluateFeatures(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                            const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds) const {
  ATSHIFT_DEBUG_CHECK(data.model == tag_, "PowertrainDynamicsData made by another PowertrainDynamics");
  ATSHIFT_DEBUG_CHECK(x.size() == nx() && u.size() == nu(), "x: nx states, u: nu controls");
  data.z.head(nx()) = x;
  data.z.tail(nu()) = u;
  for (std::size_t f = 0; f < B_rows_.size(); ++f) {
    double sum = 0.0;
    for (const Entry& e : B_rows_[f]) sum += e.value * data.z[e.index];
    data.features[static_cast<Eigen::Index>(f)] = sum;
  }
  evaluatePrimitives(data, bounds);
}

void PowertrainDynamics::calc(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds) const {
  evaluateFeatures(data, x, u, bounds);
  data.values.setZero();
  for (const MatrixEntry& e : L_entries_) data.values[e.row] += e.value * data.z[e.col];
  for (std::size_t k = 0; k < C_columns_.size(); ++k) {
    const double p = data.primitives[static_cast<Eigen::Index>(k)];
    for (const Entry& e : C_columns_[k]) data.values[e.index] += e.value * p;
  }
}

void PowertrainDynamics::calcDiff(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                    const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds) const {
  calc(data, x, u, bounds);
  data.jacobian.setZero();
  for (const MatrixEntry& e : L_entries_) data.jacobian(e.row, e.col) += e.value;
  for (int k = 0; k < static_cast<int>(feature_a_.size()); ++k) {
    for (int side = 0; side < 2; ++side) {
      const int feature = side == 0 ? feature_a_[k] : feature_b_[k];
      const double g = data.primitive_gradients(k, side);
      if (feature < 0 || g == 0.0) continue;
      for (const Entry& b : B_rows_[feature]) {
        const double gb = g * b.value;
        for (const Entry& c : C_columns_[k]) data.jacobian(c.index, b.index) += c.value * gb;
      }
    }
  }
}

void PowertrainDynamics::calcHessian(PowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                                       const Eigen::Ref<const Eigen::VectorXd>& u,
                                       const Eigen::Ref<const Eigen::VectorXd>& weights, TableBounds bounds) const {
  ATSHIFT_DEBUG_CHECK(weights.size() == nx() + ny(), "weights: one per value of [f; y]");
  evaluateFeatures(data, x, u, bounds);  // the values are not needed: only p'' enters
  for (std::size_t k = 0; k < C_columns_.size(); ++k) {
    double sum = 0.0;
    for (const Entry& e : C_columns_[k]) sum += e.value * weights[e.index];
    data.weights_c[static_cast<Eigen::Index>(k)] = sum;
  }
  data.hessian.setZero();
  auto addOuter = [&](int fa, int fb, double scale) {
    if (scale == 0.0) return;
    for (const Entry& bi : B_rows_[fa])
      for (const Entry& bj : B_rows_[fb]) data.hessian(bi.index, bj.index) += scale * bi.value * bj.value;
  };
  for (int k = 0; k < static_cast<int>(feature_a_.size()); ++k) {
    const double w = data.weights_c[k];
    if (w == 0.0) continue;
    const int a = feature_a_[k], b = feature_b_[k];
    addOuter(a, a, w * data.primitive_hessians(k, 0));
    if (b >= 0) {
      addOuter(a, b, w * data.primitive_hessians(k, 1));
      addOuter(b, a, w * data.primitive_hessians(k, 1));
      addOuter(b, b, w * data.primitive_hessians(k, 2));
    }
  }
}

Eigen::VectorXd PowertrainDynamics::stateFromBodySpeeds(double w_e, const Eigen::Ref<const Eigen::VectorXd>& body_speeds,
                                                          double x_flex, double w_w) const {
  Eigen::VectorXd x(nx());
  x[StateLayout::engineSpeed()] = w_e;
  for (int k = 0; k < state_.d; ++k) x[state_.transmissionSpeed(k)] = body_speeds[coordinate_bodies_[k]];
  x[state_.torsion()] = x_flex;
  x[state_.wheelSpeed()] = w_w;
  return x;
}

double PowertrainDynamics::storedEnergy(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  const Powertrain& pt = powertrain_;
  const double Je = pt.engine.inertia() + pt.torque_converter.pumpInertia();
  const Eigen::VectorXd w = G_ * x.segment(1, state_.d);
  double energy = 0.5 * Je * x[0] * x[0];
  for (int i = 0; i < w.size(); ++i) energy += 0.5 * pt.gearbox().bodies[i].inertia * w[i] * w[i];
  energy += 0.5 * pt.driveline.stiffness() * x[state_.torsion()] * x[state_.torsion()];
  energy += 0.5 * pt.vehicle.effectiveInertia() * x[state_.wheelSpeed()] * x[state_.wheelSpeed()];
  return energy;
}

}  // namespace atshift
