#pragma once
// How messages print a number: up to 10 significant digits (enough to tell a value from a
// limit it missed by round-off, short enough to read).

#include <string>

namespace atshift {

std::string formatNumber(double value);

}  // namespace atshift
