#include "support/cli_runner.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace atshift::testing {

/// A fresh path in the test temporary directory (the file is not created).
std::string tempPath(const std::string& stem) {
  static int counter = 0;
  return ::testing::TempDir() + "atshift_cli_" + std::to_string(::getpid()) + "_" + std::to_string(++counter) +
         "_" + stem;
}

/// Single-quotes a word for /bin/sh.
std::string quote(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  return std::vector<std::string>(std::istream_iterator<std::string>(in), std::istream_iterator<std::string>());
}


/// Runs the CLI with the given words as arguments.
CliRun runCli(const std::vector<std::string>& args) {
  CliRun run;
  const std::string err_file = tempPath("stderr.txt");
  run.command = quote(ATSHIFT_CLI_PATH);
  for (const std::string& arg : args) run.command += " " + quote(arg);
  const std::string shell = run.command + " 2>" + quote(err_file) + " </dev/null";
  FILE* pipe = ::popen(shell.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "popen failed for " << shell;
    return run;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) run.out.append(buffer, n);
  const int raw = ::pclose(pipe);
  run.status = (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
  run.err = readText(err_file);
  std::remove(err_file.c_str());
  return run;
}

/// Exit status 2, exactly one non-empty line on stderr, nothing on stdout.
void expectInvalidInput(const CliRun& run) {
  SCOPED_TRACE(run.command);
  EXPECT_EQ(run.status, 2) << "stderr: " << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << "stderr: [" << run.err << "]";
  ASSERT_FALSE(run.err.empty());
  EXPECT_EQ(run.err.back(), '\n');
  EXPECT_GT(run.err.size(), 10u) << "a one-line message that says something";
  EXPECT_EQ(run.out, "") << "nothing may look like a result on stdout";
}

int startCli(const std::vector<std::string>& args, const std::string& out_file, const std::string& err_file) {
  std::vector<std::string> words{ATSHIFT_CLI_PATH};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace atshift::testing
