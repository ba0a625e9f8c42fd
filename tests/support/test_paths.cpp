#include "support/test_paths.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace atshift::testing {

std::vector<std::string> allGearboxFiles() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(ATSHIFT_GEARBOX_DIR)) {
    if (entry.path().extension() != ".yaml") continue;
    if (readText(entry.path().string()).find("format: atshift-gearbox/1") != std::string::npos)
      files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<std::string> regressionInputs(const std::string& directory) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(directory))
    if (entry.is_regular_file() && entry.path().filename() != "README.md") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace atshift::testing
