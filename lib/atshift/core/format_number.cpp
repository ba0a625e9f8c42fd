#include "atshift/core/format_number.hpp"

#include <sstream>

namespace atshift {

std::string formatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

}  // namespace atshift
