// libFuzzer target: the whole command line, runAtshift(argc, argv) (apps/cli.hpp).
//
// The input is split at newlines into arguments (at most 24). Oracle: the exit status is 0,
// 2 or 3 (a solver did not converge; never 1, "internal error", nor anything else); with 2,
// exactly one line on stderr; no crash, no hang.
//
// Kept fast and side-effect free by rejecting inputs (return -1) that would
//   * simulate, optimize, pareto, sweep or map (seconds per run, they write a directory): any argument
//     naming one of them (they also require --out, rejected below);
//   * reach the ratio fit's solver: `fit` whose --ratios values all pass the command's own
//     checks (a solve takes up to 20 s under the sanitizers, a thousand times a rejected
//     command line); `fit` with a bad or missing ratio list still runs, so its validation is
//     fuzzed;
//   * write a file: any argument starting with "--out" (fit --out, also "--out=x");
//   * name a file outside the sandbox: any argument containing '/'.
// The sandbox is a fresh directory, the working directory of the run, holding copies of
// gearboxes/*.yaml, tests/data/malformed/*.yaml as bad-*.yaml and
// tests/data/malformed_powertrain/*.yaml as pt-bad-*.yaml (gearbox paths rewritten to the
// copies), so that file arguments can only be those regular files (or "." and "..").
// stdout goes to /dev/null; std::cerr is captured per run (ASan and libFuzzer write to fd 2
// directly, unaffected).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;

fs::path g_sandbox;

void removeSandbox() {
  std::error_code ec;
  if (!g_sandbox.empty()) fs::remove_all(g_sandbox, ec);
}

void copyWithGearboxPathsFlattened(const fs::path& from, const fs::path& to) {
  std::ifstream in(from);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string prefix = "../../../gearboxes/";
  for (std::size_t at; (at = text.find(prefix)) != std::string::npos;) text.erase(at, prefix.size());
  std::ofstream(to) << text;
}

void makeSandbox() {
  char pattern[] = "/tmp/atshift-fuzz-cli-XXXXXX";
  if (!::mkdtemp(pattern)) atshift::fuzz::finding("cannot create the sandbox directory");
  g_sandbox = pattern;
  std::atexit(removeSandbox);
  for (const auto& entry : fs::directory_iterator(ATSHIFT_GEARBOX_DIR))
    if (entry.path().extension() == ".yaml") fs::copy_file(entry.path(), g_sandbox / entry.path().filename());
  for (const auto& entry : fs::directory_iterator(std::string(ATSHIFT_TEST_DATA_DIR) + "/malformed"))
    if (entry.path().extension() == ".yaml")
      fs::copy_file(entry.path(), g_sandbox / ("bad-" + entry.path().filename().string()));
  for (const auto& entry : fs::directory_iterator(std::string(ATSHIFT_TEST_DATA_DIR) + "/malformed_powertrain"))
    if (entry.path().extension() == ".yaml")
      copyWithGearboxPathsFlattened(entry.path(), g_sandbox / ("pt-bad-" + entry.path().filename().string()));
  fs::current_path(g_sandbox);
}

/// True when `fit` would get past its --ratios checks (every value a number within [1e-3, 1e3]
/// in magnitude), judged conservatively from the words after --ratios (CLI11 takes a vector
/// option's values up to the next word starting with "--") and from "--ratios=...".
bool fitWouldSolve(const std::vector<std::string>& args) {
  if (std::find(args.begin(), args.end(), "fit") == args.end()) return false;
  std::vector<std::string> lists;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i].rfind("--ratios=", 0) == 0) lists.push_back(args[i].substr(9));
    if (args[i] != "--ratios") continue;
    for (std::size_t j = i + 1; j < args.size() && args[j].rfind("--", 0) != 0; ++j) lists.push_back(args[j]);
  }
  if (lists.empty()) return false;  // "--ratios is required": a parse error
  for (const std::string& list : lists) {
    std::stringstream cells(list);
    for (std::string cell; std::getline(cells, cell, ',');) {
      if (cell.empty()) continue;  // CLI11 may drop empty cells: no evidence either way
      char* end = nullptr;
      const double r = std::strtod(cell.c_str(), &end);
      if (*end != '\0' || !(std::abs(r) >= 1e-3 && std::abs(r) <= 1e3)) return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  makeSandbox();
  const int null = ::open("/dev/null", O_WRONLY);
  if (null < 0 || ::dup2(null, STDOUT_FILENO) < 0) atshift::fuzz::finding("cannot send stdout to /dev/null");
  ::close(null);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args{"atshift"};
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  if (!current.empty() || size == 0) args.push_back(current);
  if (args.size() > 25) return -1;
  // A NUL ends an argument, as in exec: cut each one there, so that the checks below see what
  // runAtshift will see.
  for (std::string& arg : args) arg = arg.substr(0, arg.find('\0'));
  for (const std::string& arg : args) {
    if (arg == "simulate" || arg == "optimize" || arg == "pareto" || arg == "sweep" || arg == "map" || arg.rfind("--out", 0) == 0 ||
        arg.find('/') != std::string::npos)
      return -1;
  }
  if (fitWouldSolve(args)) return -1;
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  std::ostringstream err;
  std::streambuf* const saved_err = std::cerr.rdbuf(err.rdbuf());
  int status = -1;
  try {
    status = atshift::cli::runAtshift(static_cast<int>(args.size()), argv.data());
  } catch (const std::exception& e) {
    std::cerr.rdbuf(saved_err);
    atshift::fuzz::finding(std::string("runAtshift let an exception escape: ") + e.what());
  } catch (...) {
    std::cerr.rdbuf(saved_err);
    atshift::fuzz::finding("runAtshift let a non-std exception escape");
  }
  std::cerr.rdbuf(saved_err);
  std::cout.flush();
  const std::string message = err.str();
  if (status == 1) atshift::fuzz::finding("internal error (exit 1): " + message);
  if (status != 0 && status != 2 && status != 3) atshift::fuzz::finding("unexpected exit status " + std::to_string(status) + ": " + message);
  if (status == 2 && (std::count(message.begin(), message.end(), '\n') != 1 || message.back() != '\n'))
    atshift::fuzz::finding("exit 2 without exactly one line on stderr: [" + message + "]");
  return 0;
}
