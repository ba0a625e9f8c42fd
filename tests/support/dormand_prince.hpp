#pragma once
// A small adaptive Dormand–Prince 5(4) integrator for the tests' re-simulations, independent of
// the library's simulator: dx/dt = f(x) from t0 to exactly t1 (the last step is shortened to
// land on t1), local extrapolation (the 5th-order solution is kept), the error of each step
// measured per component against atol_i + rtol·max(|x_i|, |x_new_i|) in the max norm, and
// the usual step control h ← h·clamp(0.9·err^(-1/5), 0.2, 5).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace atshift::testing {

struct DormandPrinceOptions {
  double relative_tolerance = 1e-10;
  /// Per component; empty: relative_tolerance times 1 for every component.
  Eigen::VectorXd absolute_tolerance;
  double initial_step = 0.0;  ///< 0: (t1 − t0)/100
  long max_steps = 10000000;
};

struct DormandPrinceStats {
  long accepted = 0, rejected = 0, evaluations = 0;
  double last_step = 0.0;  ///< the step proposed after the last accepted one: a next call starts with it
};

/// Integrates from (t0, x) to t1; calls observe(t, x) after every accepted step (the last at
/// t == t1 exactly). Returns x(t1). `stats` (optional) accumulates counts; its last_step is
/// the step size to start the next call with.
template <class F, class Observer>
Eigen::VectorXd integrateDormandPrince(const F& f, Eigen::VectorXd x, double t0, double t1,
                                       const DormandPrinceOptions& options, const Observer& observe,
                                       DormandPrinceStats* stats = nullptr) {
  // Butcher tableau of Dormand & Prince (1980), RK5(4)7M.
  constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
  // b − b* (the embedded 4th-order weights subtracted): the error estimate.
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                   e6 = 22.0 / 525, e7 = -1.0 / 40;
  (void)c2, (void)c3, (void)c4, (void)c5;  // autonomous: the nodes are not needed
  const Eigen::Index n = x.size();
  const Eigen::VectorXd atol = options.absolute_tolerance.size() == n
                                   ? options.absolute_tolerance
                                   : Eigen::VectorXd::Constant(n, options.relative_tolerance);
  DormandPrinceStats local;
  DormandPrinceStats& s = stats ? *stats : local;
  double t = t0;
  double h = s.last_step > 0.0 ? s.last_step : (options.initial_step > 0.0 ? options.initial_step : (t1 - t0) / 100);
  Eigen::VectorXd k1 = f(x), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), x_new(n);
  ++s.evaluations;
  long steps = 0;
  while (t < t1) {
    if (++steps > options.max_steps) throw std::runtime_error("integrateDormandPrince: too many steps");
    const bool last = t + h >= t1;
    const double step = last ? t1 - t : h;
    k2 = f(x + step * (a21 * k1));
    k3 = f(x + step * (a31 * k1 + a32 * k2));
    k4 = f(x + step * (a41 * k1 + a42 * k2 + a43 * k3));
    k5 = f(x + step * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4));
    k6 = f(x + step * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5));
    x_new = x + step * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    k7 = f(x_new);
    s.evaluations += 6;
    const Eigen::VectorXd error = step * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double norm = 0.0;
    for (Eigen::Index i = 0; i < n; ++i)
      norm = std::max(norm, std::abs(error[i]) /
                                (atol[i] + options.relative_tolerance * std::max(std::abs(x[i]), std::abs(x_new[i]))));
    if (!std::isfinite(norm)) throw std::runtime_error("integrateDormandPrince: non-finite step");
    const double factor = std::clamp(0.9 * std::pow(std::max(norm, 1e-10), -0.2), 0.2, 5.0);
    if (norm <= 1.0) {
      t = last ? t1 : t + step;
      x = x_new;
      k1 = k7;  // first same as last
      ++s.accepted;
      observe(t, x);
      // A step shortened to land on t1 says nothing about the next one: keep the proposal.
      if (step == h) h = step * factor;
      s.last_step = h;
    } else {
      ++s.rejected;
      h = step * std::min(factor, 1.0);
    }
  }
  return x;
}

}  // namespace atshift::testing
