#pragma once
// ControlHistory: the controls of a simulation as piecewise-linear functions of time
// (linear between samples, constant before the first and after the last).
//
// Columns: u_f [mg], then the torque [N·m] of each element in `elements` (shift-element
// indices), or with `pressure_commands` its actuator's pressure command [bar]. Read from a
// CSV file by formats/control_history_csv.hpp, made by the built-in profile (shift_profile.hpp)
// or from an optimiser's solution.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>


namespace atshift {

struct ControlHistory {
  std::vector<int> elements;
  std::vector<double> times;
  Eigen::MatrixXd values;  ///< times.size() × (1 + elements.size())
  /// Piecewise constant instead of linear: row i holds on [times[i], times[i+1]) (the
  /// controls of a multiple-shooting solution).
  bool zero_order_hold = false;
  /// The element columns are pressure commands [bar] of the elements' actuators
  /// (gearbox/element_actuator.hpp), not torques: the simulator then integrates each element's
  /// pressure through its lag and takes its capacity from it (simulator.hpp, "Pressure control").
  bool pressure_commands = false;

  int columns() const { return 1 + static_cast<int>(elements.size()); }
  /// Column of element e, or -1 when the history does not give it (its torque is then 0).
  int columnOf(int element) const;
  /// All columns at time t into out (size columns()); allocates nothing.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> out) const;
  /// The first jump of a zero-order-hold history after t (a sample time more than round-off
  /// past t), or +infinity: an integrator must not step across it. Linear histories have none.
  double nextJump(double t) const;
};

}  // namespace atshift
