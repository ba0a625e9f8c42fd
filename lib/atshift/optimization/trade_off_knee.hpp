#pragma once
// The compromise of a time/jerk trade-off front (the paper's §3 reading of its Fig. 6): the knee,
// the point farthest below the chord between the normalised end points,
//     x_i = (T_i − T_0)/(T_n − T_0),  y_i = (A_i − A_n)/(A_0 − A_n),  distance_i = (1 − x_i − y_i)/√2,
// with T_0, A_0 min T's duration and jerk integral and T_n, A_n the front's end.

#include <vector>

namespace atshift {

/// The index of the knee of the front (durations increasing, jerk integrals alongside); 0 for a
/// front of fewer than three points.
int frontKnee(const std::vector<double>& durations, const std::vector<double>& jerk_integrals);

}  // namespace atshift
