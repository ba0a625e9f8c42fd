#pragma once
// The loads of a shift (docs/model.md §18, "Loads"): what its trajectory puts on the drive shaft,
// the shift elements and the gearsets, from the samples evaluateShift (shift_metrics.hpp) takes on the
// NLP's own RK4 steps (SampledTrajectory: every step point of every interval, the inertia
// phase's output layout, the settle phase's samples included).
//
//   shaft torque      T_w (19) = k·x_flex + c·(w_out/gamma_fd − w_w): its peak |T_w| with the
//                     time of the peak, and its signed extremes (a power-on shift whose T_w
//                     goes negative reverses the driveline's backlash)
//   element torques   per element of the gearbox: the peak |tau| over the samples where it is
//                     held (its reaction torque, an output) or slips (its friction torque, a
//                     control), with its time; 0 for an element open throughout
//   tooth forces      per gearset: the peak |F_j| (F_j the set's kinematic-constraint
//                     multiplier of the KKT system (17), the tangential force at each of its
//                     meshes, all planets together; powertrain_dynamics.hpp) with its time
//   output speed      w_out, the gearbox output body's speed: `output_speed_drop` is the
//                     largest drop below its value at the start, max(0, max_t(w_out(0) − w_out(t))),
//                     the figure of the kickdown that brakes the output through the shaft
//                     (benchmarks/RESULTS.md, "What the load limits change"); `output_speed_range` is
//                     max_t w_out − min_t w_out (in a shift at road load, where both ends turn
//                     the output at the same speed, all of it is the driveline's whip)
//
// A peak between two samples is not seen: at M RK4 steps per interval the samples are M per
// interval. The shaft-torque limit is imposed at every RK4 stage point (shift_problem.hpp), and
// the replay checks it between them (tests/optimization/test_shift_loads.cpp).

#include <vector>

#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

struct SampledTrajectory;

struct PeakLoad {
  double value = 0.0;  ///< the peak of the magnitude
  double time = 0.0;   ///< when it is reached [s]
};

struct ShiftLoads {
  PeakLoad shaft_torque;                ///< |T_w| [N·m]
  double shaft_torque_min = 0.0;        ///< min_t T_w [N·m]
  double shaft_torque_max = 0.0;        ///< max_t T_w [N·m]
  std::vector<PeakLoad> element_torque; ///< per element of the gearbox [N·m]
  std::vector<PeakLoad> tooth_force;    ///< per gearset [N, or N·m of ring mesh torque for a set given by teeth]
  double output_speed_drop = 0.0;       ///< [rad/s], see the header
  double output_speed_range = 0.0;      ///< [rad/s]
};

/// The loads of `trajectory`, whose samples are in the layout of `model` (the shift's inertia
/// phase). An empty trajectory has zero loads.
ShiftLoads shiftLoads(const PowertrainDynamics& model, const SampledTrajectory& trajectory);

}  // namespace atshift
