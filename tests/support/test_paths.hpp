#pragma once
// Paths the test executables are built with (tests/CMakeLists.txt).
#include <string>
#include <vector>

namespace atshift::testing {

inline std::string gearboxPath(const std::string& name) { return std::string(ATSHIFT_GEARBOX_DIR) + "/" + name; }
inline std::string dataPath(const std::string& name) { return std::string(ATSHIFT_TEST_DATA_DIR) + "/" + name; }
inline std::string referenceGearbox() { return gearboxPath("nezhadali2015-9speed.yaml"); }
inline std::string referencePowertrain() { return gearboxPath("a40g-hauler.yaml"); }

/// Every gearbox file (format atshift-gearbox/1) in gearboxes/, sorted.
std::vector<std::string> allGearboxFiles();

/// The whole content of a file, byte for byte ("" when it cannot be read).
std::string readText(const std::string& path);

/// The inputs kept in a regression directory of tests/data (fuzz_regressions/X): its regular
/// files but its README.md, sorted.
std::vector<std::string> regressionInputs(const std::string& directory);

/// A GoogleTest parameter name from a file path: its base name with [^A-Za-z0-9] as '_'.
template <class ParamInfo>
std::string fileParameterName(const ParamInfo& info) {
  std::string name = info.param.substr(info.param.find_last_of('/') + 1);
  for (char& ch : name)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9'))) ch = '_';
  return name;
}

}  // namespace atshift::testing
