#pragma once
// InputError: the one exception type for invalid user input (files, command-line values).
//
// Its message always has the form
//     FILE:LINE: ITEM: what is wrong, and what was expected
// (":LINE" is left out when no line is known), so that the CLI can print it as the single
// line on stderr that the project promises. Solver outcomes are never InputErrors: they are
// values in result structs.

#include <stdexcept>
#include <string>

namespace atshift {

class InputError : public std::runtime_error {
 public:
  /// line is 1-based; 0 means "unknown".
  InputError(std::string file, int line, std::string item, const std::string& message);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& item() const { return item_; }
  /// What is wrong, without the file, line and item.
  const std::string& detail() const { return detail_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& item,
                            const std::string& message);
  std::string file_;
  int line_;
  std::string item_;
  std::string detail_;
};

}  // namespace atshift
