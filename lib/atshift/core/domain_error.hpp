#pragma once
// DomainError: a request the model cannot meet, said in the library's own terms.
//
// The library speaks of the model: "gear 1 at 40 km/h: no steady operating point: the turbine
// would turn at ...", "shift 6-7: element K1 does not slip in gear 7 ...". It does not know
// which file or command-line option the request came from; the applications do, and they map
// a DomainError onto the input that caused it (an InputError naming the file or the option,
// core/input_error.hpp), so that the CLI still prints one line and exits with status 2.
//
// The message is "ITEM: what is wrong, and what holds instead"; item() and detail() are its
// two parts, for callers that rebuild it around their own source.

#include <stdexcept>
#include <string>

namespace atshift {

class DomainError : public std::invalid_argument {
 public:
  DomainError(std::string item, std::string detail);

  /// What the request was about ("gear 1 at 40 km/h", "ShiftProfileOptions::release_at").
  const std::string& item() const { return item_; }
  /// What is wrong with it, and what was expected.
  const std::string& detail() const { return detail_; }

 private:
  std::string item_;
  std::string detail_;
};

}  // namespace atshift
