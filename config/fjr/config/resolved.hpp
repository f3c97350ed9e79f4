#pragma once
// The resolved scenario file (scenario.resolved.yaml of a run).
#include <string>

#include "fjr/config/scenario.hpp"

namespace fjr {

// The scenario with every default and override filled in; load_scenario of it gives back the
// same Scenario (doubles printed with 17 significant digits).
std::string resolved_yaml(const Scenario& s);

}  // namespace fjr
