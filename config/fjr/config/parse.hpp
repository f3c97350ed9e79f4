#pragma once
// Reading a scenario file: YAML text -> Scenario, validated (the format is described at the top
// of config/parse.cpp).
#include <string>

#include "fjr/config/scenario.hpp"

namespace fjr {

// Reads and validates a scenario file; throws InputError.
Scenario load_scenario(const std::string& path, Use use = Use::all);
// Parses YAML text (`where` names the source in messages); throws InputError.
Scenario parse_scenario(const std::string& yaml_text, const std::string& where, Use use = Use::all);
Hold parse_hold(const std::string& text, const std::string& where, const std::string& key);

}  // namespace fjr
