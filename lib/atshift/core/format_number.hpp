#pragma once
// How messages print a number: up to 10 significant digits (enough to tell a value from a
// limit it missed by round-off, short enough to read).

#include <string>

namespace atshift {

std::string formatNumber(double value);

/// printf with up to three numbers into a message (at most 255 characters). Absurd values
/// (|x| >= 1e9, parameters far out of scale) would print hundreds of digits in fixed point and
/// be cut off, so then every "%.Nf" of the pattern becomes "%.6g".
std::string formatMessage(const char* pattern, double a, double b = 0.0, double c = 0.0);

}  // namespace atshift
