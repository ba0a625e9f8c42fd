#pragma once
// The library's domain errors (core/domain_error.hpp) said in terms of the user's input: the
// library names the model's item ("gear 1 at 40 km/h", "shift 6-7"), the application knows the
// file or the option it came from and rethrows an InputError naming it, which the CLI prints
// as its one line on stderr with exit status 2.

#include <utility>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift::cli {

/// `call()`, with a DomainError turned into an InputError about the powertrain file (a steady
/// point it cannot hold, a shift whose element cannot slip).
template <class Call>
decltype(auto) aboutPowertrainFile(const Powertrain& powertrain, Call&& call) {
  try {
    return std::forward<Call>(call)();
  } catch (const DomainError& e) {
    throw InputError(powertrain.source_file, 0, e.item(), e.detail());
  }
}

}  // namespace atshift::cli
