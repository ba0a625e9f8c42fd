#pragma once
// A fresh directory under /tmp for the files a test writes, removed with all it holds when the
// object goes out of scope, whether the test passed or not.
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace atshift::testing {

class TemporaryDirectory {
 public:
  /// /tmp/atshift-<name>-XXXXXX.
  explicit TemporaryDirectory(const std::string& name) {
    std::string pattern = "/tmp/atshift-" + name + "-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("cannot make a directory like " + pattern);
    path_ = pattern;
  }
  ~TemporaryDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` in the directory.
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace atshift::testing
