#pragma once
// The first value that differs between two YAML documents.
#include <optional>
#include <string>

namespace fjr {

// The first value that differs between two YAML documents (maps compared key by key, sequences
// element by element): its dotted key ("cost.R", "members[0].gains[1]") and both values, numbers
// in their shortest form; nothing when the documents are equal. Throws InputError(where_a, ...)
// when `a` is not YAML.
struct YamlDifference {
  std::string key, a, b;
};
std::optional<YamlDifference> first_yaml_difference(const std::string& a, const std::string& b,
                                                    const std::string& where_a);

}  // namespace fjr
