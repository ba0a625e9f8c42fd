#pragma once
// Writing a Gearbox back as a gearbox file (format atshift-gearbox/1), for instance after a
// ratio fit. Numbers are written with 17 significant digits, so loading the text gives back
// the same doubles. Sets given by tooth counts are written with their teeth; other sets with
// their radii.

#include <string>

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

/// `header` lines are written as YAML comments at the top.
std::string gearboxToYaml(const Gearbox& gearbox, const std::string& header = "");

}  // namespace atshift
