// atshift: the command-line program. See README.md for a tour.
#include "cli.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "commands.hpp"

namespace atshift::cli {

std::string numberText(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

void checkOption(double value, const char* option, const OptionRange& range) {
  const auto text = numberText;
  const std::string unit = range.unit[0] ? std::string(" ") + range.unit : std::string();
  const std::string expected = std::string("expected a finite number in ") + (range.lower_inclusive ? "[" : "(") +
                               text(range.lower) + ", " + text(range.upper) + "]" + unit;
  if (!std::isfinite(value)) throw InputError("command line", 0, option, expected + ", got " + text(value));
  const bool above = range.lower_inclusive ? value >= range.lower : value > range.lower;
  if (!above || value > range.upper) throw InputError("command line", 0, option, expected + ", got " + text(value));
}

int reportInterrupted(const std::string& what) {
  const int signal = interruptSignal() > 0 ? interruptSignal() : SIGINT;
  std::cerr << "atshift: interrupted by " << (signal == SIGTERM ? "SIGTERM" : "SIGINT") << ' ' << what << '\n';
  return kExitInterruptedBase + signal;
}

int runAtshift(int argc, char** argv) {
  CLI::App app{"atshift: planetary automatic transmissions and their optimal gearshifts"};
  app.require_subcommand(1);
  Action run;
  registerRatios(app, run);
  registerCheck(app, run);
  registerFit(app, run);
  registerOperatingPoint(app, run);
  registerSimulate(app, run);
  registerOptimize(app, run);
  registerPareto(app, run);
  registerSweep(app, run);
  registerMap(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "atshift: " << e.what() << " (see atshift --help)\n";
    return kExitInvalidInput;
  }
  try {
    return run();
  } catch (const atshift::InputError& e) {
    std::cerr << e.what() << '\n';
    return kExitInvalidInput;
  } catch (const atshift::DomainError& e) {  // one a command did not map onto its input
    std::cerr << "atshift: " << e.what() << '\n';
    return kExitInvalidInput;
  } catch (const std::exception& e) {
    std::cerr << "atshift: internal error: " << e.what() << '\n';
    return kExitInternal;
  }
}

}  // namespace atshift::cli
