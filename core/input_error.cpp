#include "fjr/core/input_error.hpp"

#include "fjr/core/text.hpp"

namespace fjr {

InputError::InputError(const std::string& where, const std::string& key,
                       const std::string& expected, const std::string& got)
    : std::runtime_error(one_line(where + ": key '" + key + "': expected " + expected +
                                  (got.empty() ? std::string() : ", got " + got))) {}

}  // namespace fjr
