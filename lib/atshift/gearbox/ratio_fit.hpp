#pragma once
// Gearbox parametrisation (the paper's §2.3, docs/model.md §7): the set ratios alpha_j = S_j/R_j
// that best reproduce given gear ratios.
//
// The ratio of gear g is a function of alpha through the topology: gamma_g = 1 / w_out with
// M(alpha)·w = e_in, M = [A(alpha); e_in'], A the constraint matrix of gear_kinematics.hpp
// (rows scaled by 1/R: simple −alpha, −1, 1+alpha; double pinion −alpha, 1, −(1−alpha)).
// Both set types have dA_j/dalpha_j = −e_sun' + e_carrier' in row j, so
//     dw/dalpha_j = −M⁻¹·e_j·(w_carrier − w_sun),   dgamma_g/dalpha_j = −gamma_g²·dw_out/dalpha_j
// exactly. The fit minimises the relative residuals sum_g ((gamma_g(alpha) − gamma*_g)/gamma*_g)²
// by Levenberg–Marquardt with alpha kept in [alpha_min, alpha_max], from the file's alphas and
// from a fixed set of further starts (the problem can have several local minima); the best
// result is returned. Nine equations and five unknowns for the paper's box: least squares.

#include <Eigen/Core>
#include <string>

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

/// Ratios of every gear at the given alphas; jacobian (gears × sets) when not null.
/// Throws std::invalid_argument when a gear has no finite ratio at these alphas.
Eigen::VectorXd gearRatiosForAlpha(const Gearbox& gearbox, const Eigen::VectorXd& alpha,
                                   Eigen::MatrixXd* jacobian = nullptr);

/// The gearbox with sun_radius = alpha_j·ring_radius (ring radii kept).
Gearbox withSetRatios(const Gearbox& gearbox, const Eigen::VectorXd& alpha);

Eigen::VectorXd setRatios(const Gearbox& gearbox);

struct RatioFitOptions {
  double alpha_min = 0.05;
  double alpha_max = 0.95;
  int max_iterations = 200;
  int extra_starts = 24;  ///< deterministic pseudo-random starts besides the file's alphas
};

struct RatioFitResult {
  Eigen::VectorXd alpha;
  Eigen::VectorXd target;
  Eigen::VectorXd fitted;
  Eigen::VectorXd relative_residuals;  ///< (fitted − target) / target
  double rms_relative = 0.0;
  int iterations = 0;  ///< of the best start
  bool converged = false;
};

/// target holds one ratio per gear in file order. Throws InputError-free std::invalid_argument
/// on a size mismatch (the CLI checks sizes first and names the option).
RatioFitResult fitSetRatios(const Gearbox& gearbox, const Eigen::VectorXd& target,
                            const RatioFitOptions& options = {});

}  // namespace atshift
