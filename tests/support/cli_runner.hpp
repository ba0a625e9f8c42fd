#pragma once
// Running the built `atshift` binary from tests: stdout through a pipe, stderr to a file of its
// own, and the exit status (tests/cli).
#include <string>
#include <vector>

#include "support/test_paths.hpp"  // readText

namespace atshift::testing {

struct CliRun {
  int status = -1;  ///< exit status, -1 when the program did not exit normally
  std::string out;  ///< stdout
  std::string err;  ///< stderr
  std::string command;
};

/// A fresh path in the test temporary directory (the file is not created).
std::string tempPath(const std::string& stem);
/// Single-quotes a word for /bin/sh.
std::string quote(const std::string& word);
std::vector<std::string> splitLines(const std::string& text);
std::vector<std::string> words(const std::string& line);
/// Runs the CLI with the given words as arguments.
CliRun runCli(const std::vector<std::string>& args);
/// Starts the CLI in the background, stdin from /dev/null and stdout and stderr to the files;
/// returns its pid (for the caller to signal and wait for).
int startCli(const std::vector<std::string>& args, const std::string& out_file, const std::string& err_file);

/// Exit status 2, exactly one non-empty line on stderr, nothing on stdout.
void expectInvalidInput(const CliRun& run);

}  // namespace atshift::testing
