#pragma once
// The first root of a scalar function on an interval, from its low end: r is sampled at
// `samples` equal steps from lo until its sign changes (or it is zero), and the bracket found
// is bisected until it is shorter than `tolerance` times the midpoint (or r is zero there).
// Used where a physical branch is the one nearest the low end (the engine speed of an
// operating point: the converter's turbine torque rises with w_e on phi < 1).

#include <functional>

namespace atshift {

/// The root, or NaN when r keeps one sign over the samples or a sample is not finite.
double firstRootFromBelow(const std::function<double(double)>& r, double lo, double hi, double tolerance,
                          int samples = 400);

}  // namespace atshift
