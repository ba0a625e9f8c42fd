#pragma once
// The paper's trade-off (its §3, docs/model.md §16): min T, the end of the front
// (front_end_search.hpp), and min-jerk at K − 2 durations evenly between them, each warm-started
// from its neighbour; every point a min-A shift (an end found as a jerk-bounded min T is solved
// again as min A at its duration). The compromise is the point farthest from the chord of the
// normalised front (its knee, trade_off_knee.hpp).

#include <functional>
#include <string>

#include "atshift/optimization/shift_solver.hpp"

namespace atshift {

/// `points` >= 3; `progress` is told each point as it is solved.
TradeOffFront tradeOffFront(ShiftSolver& solver, int points, const std::function<void(const std::string&)>& progress);

}  // namespace atshift
