#include "atshift/core/input_error.hpp"

#include <utility>

namespace atshift {

InputError::InputError(std::string file, int line, std::string item, const std::string& message)
    : std::runtime_error(format(file, line, item, message)),
      file_(std::move(file)),
      line_(line),
      item_(std::move(item)),
      detail_(message) {}

std::string InputError::format(const std::string& file, int line, const std::string& item,
                               const std::string& message) {
  std::string out = file.empty() ? std::string("<input>") : file;
  if (line > 0) out += ":" + std::to_string(line);
  if (!item.empty()) out += ": " + item;
  out += ": " + message;
  // One line, always: the CLI prints this as its only line on stderr.
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  return out;
}

}  // namespace atshift
