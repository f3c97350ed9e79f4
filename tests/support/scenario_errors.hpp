#pragma once
// The message a scenario text is refused with ("" when it parses): for tests of the parser's
// error texts, which are a tested contract.
#include <string>

#include "fjr/config/parse.hpp"
#include "fjr/core/input_error.hpp"

namespace fjr::testing {

inline std::string error_of(const std::string& yaml) {
  try {
    parse_scenario(yaml, "s.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace fjr::testing
