#pragma once
// The one error type for what a user can get wrong (a scenario key, a flag, a security file):
// its message names the file, the key and what was expected; every program turns it into one
// line on stderr and exit code 2.
#include <stdexcept>
#include <string>

namespace fjr {

class InputError : public std::runtime_error {
 public:
  // "<where>: key '<key>': expected <expected>[, got <got>]", as one line (one_line)
  InputError(const std::string& where, const std::string& key, const std::string& expected,
             const std::string& got = "");
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace fjr
