#pragma once
// The classical fourth-order Runge–Kutta method (docs/model.md §17), once for the library:
//
//   k_i = f(t + a_i·h, x + a_i·h·k_{i-1})   (i = 0..3, a = 0, 1/2, 1/2, 1)
//   x(t + h) ≈ x + h·Σ_i b_i·k_i            (b = 1/6, 1/3, 1/3, 1/6)
//
// The tableau serves the transcription, whose forward sweep carries sensitivities through the
// same stages (ocp/multiple_shooting.cpp), and step() the simulator's fixed-step integrator
// (powertrain/simulator.cpp).

#include <Eigen/Core>

namespace atshift::rk4 {

inline constexpr double kStageOffset[4] = {0.0, 0.5, 0.5, 1.0};
inline constexpr double kWeight[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};

/// The stage derivatives and the stage point of one step; sized once, so step() allocates nothing.
struct Workspace {
  Eigen::VectorXd k[4], stage;
  void resize(Eigen::Index n) {
    for (Eigen::VectorXd& ki : k) ki.resize(n);
    stage.resize(n);
  }
};

/// One step of size h from (t, x) into `out` (which may not be x); rhs(t, x, dx) writes f.
template <class Rhs>
void step(Rhs&& rhs, double t, const Eigen::VectorXd& x, double h, Workspace& w, Eigen::VectorXd& out) {
  for (int i = 0; i < 4; ++i) {
    if (i == 0) {
      rhs(t, x, w.k[0]);
    } else {
      w.stage = x + (kStageOffset[i] * h) * w.k[i - 1];
      rhs(t + kStageOffset[i] * h, w.stage, w.k[i]);
    }
  }
  out = x;
  for (int i = 0; i < 4; ++i) out += (kWeight[i] * h) * w.k[i];
}

}  // namespace atshift::rk4
