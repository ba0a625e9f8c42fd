#include "atshift/core/format_number.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace atshift {

std::string formatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string formatMessage(const char* pattern, double a, double b, double c) {
  std::string spec = pattern;
  if (!(std::abs(a) < 1e9 && std::abs(b) < 1e9 && std::abs(c) < 1e9))
    for (std::size_t at = 0; (at = spec.find("%.", at)) != std::string::npos; at += 4)
      if (at + 3 < spec.size() && std::isdigit(static_cast<unsigned char>(spec[at + 2])) && spec[at + 3] == 'f')
        spec.replace(at, 4, "%.6g");
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, spec.c_str(), a, b, c);
  return buffer;
}

}  // namespace atshift
