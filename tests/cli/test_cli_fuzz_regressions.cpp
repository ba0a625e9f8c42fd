// Command lines the CLI fuzz target (tests/fuzz/fuzz_cli.cpp) found, kept as regressions in
// tests/data/fuzz_regressions/cli/: one argument per line, file arguments by bare name as in
// the fuzzer's sandbox (gearboxes/X, bad-X for tests/data/malformed/X, pt-bad-X for
// tests/data/malformed_powertrain/X). Each must now be a clean invalid-input exit: status 2,
// one line on stderr, nothing on stdout.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "support/cli_runner.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using namespace atshift::testing;
namespace fs = std::filesystem;

/// The sandbox name of a file argument mapped back to the repository's file.
std::string repositoryPath(const std::string& arg) {
  if (arg.rfind("pt-bad-", 0) == 0 && fs::exists(dataPath("malformed_powertrain/" + arg.substr(7))))
    return dataPath("malformed_powertrain/" + arg.substr(7));
  if (arg.rfind("bad-", 0) == 0 && fs::exists(dataPath("malformed/" + arg.substr(4)))) return dataPath("malformed/" + arg.substr(4));
  if (arg.find('/') == std::string::npos && !arg.empty() && fs::exists(gearboxPath(arg))) return gearboxPath(arg);
  return arg;
}

std::vector<std::string> regressionArguments(const std::string& file) {
  const std::string text = readText(file);
  std::vector<std::string> args;
  std::string current;
  for (char c : text) {
    if (c == '\n') {
      args.push_back(repositoryPath(current));
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) args.push_back(repositoryPath(current));
  return args;
}

TEST(CliFuzzRegressions, EachFoundCommandLineIsACleanInvalidInput) {
  int files = 0;
  for (const std::string& path : regressionInputs(dataPath("fuzz_regressions/cli"))) {
    ++files;
    SCOPED_TRACE(fs::path(path).filename().string());
    expectInvalidInput(runCli(regressionArguments(path)));
  }
  EXPECT_GE(files, 1);
}

}  // namespace
}  // namespace atshift
