#pragma once
// The checks every malformed input file gets (tests/data/malformed*/): loading it throws an
// InputError whose file, line, item and reason are the expected ones, in a one-line message;
// and the file itself says what its defect is ("# Defect: ..." on line 1) and marks the line
// ("# <- defect"). Shared by the gearbox and powertrain loader tests.
#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <sstream>
#include <string>

#include "atshift/core/input_error.hpp"
#include "support/test_paths.hpp"

namespace atshift::testing {

struct MalformedCase {
  const char* file;    ///< under the test's malformed directory
  int line;            ///< 1-based line of the defect, as reported
  const char* item;    ///< the offending item ("" for a YAML syntax error)
  const char* reason;  ///< a substring of the reason
  const char* detail;  ///< a second substring of the reason (or "")
};

inline void PrintTo(const MalformedCase& c, std::ostream* os) { *os << c.file; }

inline std::string malformedCaseName(const ::testing::TestParamInfo<MalformedCase>& info) {
  std::string name = info.param.file;
  name = name.substr(0, name.find('.'));
  for (char& ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9'))) ch = '_';
  return name;
}

/// load(path) must throw the InputError the case describes.
template <class Load>
void expectInputErrorFor(const std::string& path, const MalformedCase& c, Load load) {
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    load(path);
    FAIL() << path << " loaded without error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    SCOPED_TRACE(message);
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(message.rfind(path, 0), 0u) << "message does not start with the file path";
    EXPECT_EQ(e.line(), c.line);
    EXPECT_NE(message.find(path + ":" + std::to_string(c.line) + ":"), std::string::npos);
    EXPECT_EQ(e.item(), c.item);
    if (*c.item != '\0') {
      EXPECT_NE(message.find(":" + std::to_string(c.line) + ": " + c.item + ": "), std::string::npos);
    }
    EXPECT_NE(message.find(c.reason), std::string::npos) << "expected reason: " << c.reason;
    if (*c.detail != '\0') {
      EXPECT_NE(message.find(c.detail), std::string::npos) << "expected detail: " << c.detail;
    }
    EXPECT_EQ(message.find('\n'), std::string::npos) << "one line, always (the CLI prints it as its only line)";
  } catch (const std::exception& e) {
    FAIL() << path << " threw a non-InputError: " << e.what();
  }
}

/// The file's first line names its defect and exactly one line, the case's, is marked.
inline void expectDefectMarkedAt(const std::string& path, const MalformedCase& c) {
  const std::string text = readText(path);
  EXPECT_EQ(text.rfind("# Defect: ", 0), 0u) << "first line must be a comment naming the defect";
  std::istringstream lines(text);
  std::string line;
  int number = 0, marked = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.find("# <- defect") != std::string::npos) {
      EXPECT_EQ(marked, 0) << "two lines marked";
      marked = number;
    }
  }
  EXPECT_EQ(marked, c.line);
}

}  // namespace atshift::testing
