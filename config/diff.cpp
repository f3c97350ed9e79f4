// The first difference between two YAML documents (`fjr check`-style comparisons).
#include "fjr/config/diff.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <system_error>

#include "fjr/core/input_error.hpp"

namespace fjr {

namespace {

// A scalar as the user would write it: a number in its shortest round-trip form, else the text.
std::string scalar_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (!n.IsScalar()) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }
  const std::string s = n.Scalar();
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc() && end == s.data() + s.size() && std::isfinite(v)) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  }
  return s;
}

std::optional<YamlDifference> yaml_diff(const YAML::Node& a, const YAML::Node& b,
                                        const std::string& key) {
  const auto differ = [&] { return YamlDifference{key, scalar_text(a), scalar_text(b)}; };
  if (!a.IsDefined() || !b.IsDefined())
    return a.IsDefined() == b.IsDefined() ? std::nullopt : std::optional(differ());
  if (a.Type() != b.Type()) return differ();
  if (a.IsMap()) {
    for (const auto& kv : a) {
      const std::string k = kv.first.as<std::string>();
      const std::string sub = key.empty() ? k : key + "." + k;
      if (auto d = yaml_diff(kv.second, b[k], sub)) return d;
    }
    for (const auto& kv : b) {
      const std::string k = kv.first.as<std::string>();
      if (!a[k])
        return YamlDifference{key.empty() ? k : key + "." + k, "nothing", scalar_text(kv.second)};
    }
    return std::nullopt;
  }
  if (a.IsSequence()) {
    const std::size_t n = std::max(a.size(), b.size());
    for (std::size_t i = 0; i < n; ++i)
      if (auto d = yaml_diff(a[i], b[i], key + "[" + std::to_string(i) + "]")) return d;
    return std::nullopt;
  }
  if (a.IsScalar() && scalar_text(a) != scalar_text(b)) return differ();
  return std::nullopt;
}

}  // namespace

std::optional<YamlDifference> first_yaml_difference(const std::string& a, const std::string& b,
                                                    const std::string& where_a) {
  YAML::Node na, nb;
  try {
    na = YAML::Load(a);
  } catch (const YAML::Exception& e) {
    throw InputError(where_a + ": not YAML (" + e.what() + ")");
  }
  nb = YAML::Load(b);
  return yaml_diff(na, nb, "");
}

}  // namespace fjr
