#pragma once
// The YAML reading primitives of the scenario parser (config/parse.cpp): each reads one node as
// the type a key expects, or throws the InputError that names the key, what was expected and
// what the file has. Private to config/.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "detail.hpp"

namespace fjr::config_detail {

// True if the text holds more than one YAML document.
bool more_than_one_document(const std::string& text);
// A quoted scalar ("31", '31') or one tagged !!str is a string, never a number.
bool is_quoted(const YAML::Node& n);
// What a node is, for the "got" part of a message.
std::string describe(const YAML::Node& n);
// "FILE:LINE:COLUMN" of a node (counted from 1), or FILE for a node without a mark.
std::string where_at(const std::string& where, const YAML::Node& n);

// A YAML mapping whose keys are checked against a list of allowed keys.
class MapReader {
 public:
  MapReader(const Ctx& ctx, const YAML::Node& node, std::string prefix,
            std::vector<std::string> allowed)
      : ctx_(ctx), prefix_(std::move(prefix)) {
    if (!node.IsDefined() || node.IsNull()) return;  // an empty mapping
    if (!node.IsMap())
      ctx_.fail(prefix_.empty() ? "(top level)" : prefix_,
                "a mapping of keys (" + join(allowed) + ")", describe(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        ctx_.fail(prefix_.empty() ? "(top level)" : prefix_, "scalar key names",
                  describe(it->first));
      const std::string k = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        // The only message with the key's line: a typo is found in the file, not in its meaning.
        const std::string near = nearest_word(k, allowed);
        throw InputError(
            where_at(ctx_.where, it->first), key(k), "one of the keys " + join(allowed),
            "an unknown key" +
                (near.empty() ? std::string() : " (did you mean '" + key(near) + "'?)"));
      }
      for (const auto& e : entries_)
        if (e.first == k) ctx_.fail(key(k), "each key at most once", "it twice");
      entries_.emplace_back(k, it->second);
    }
  }
  bool has(const std::string& k) const { return find(k) != nullptr; }
  const YAML::Node& get(const std::string& k) const { return *find(k); }
  std::string key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  const Ctx& ctx() const { return ctx_; }

 private:
  const YAML::Node* find(const std::string& k) const {
    for (const auto& e : entries_)
      if (e.first == k) return &e.second;
    return nullptr;
  }
  const Ctx& ctx_;
  std::string prefix_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

// A path in the scenario file `where` (or a sweep point of it, "FILE [KEY=V, ...]"): a relative
// one is relative to that file's folder; the result is absolute. "" stays "".
std::string path_of_scenario(const std::string& where, const std::string& p);

double read_number(const Ctx& c, const YAML::Node& n, const std::string& key);
long long read_integer(const Ctx& c, const YAML::Node& n, const std::string& key,
                       long long lo = std::numeric_limits<int>::min(),
                       long long hi = std::numeric_limits<int>::max());
std::uint64_t read_seed(const Ctx& c, const YAML::Node& n, const std::string& key);
bool read_bool(const Ctx& c, const YAML::Node& n, const std::string& key);
std::string read_string(const Ctx& c, const YAML::Node& n, const std::string& key);
// A list of strings ([] or null: empty).
std::vector<std::string> read_string_list(const Ctx& c, const YAML::Node& n,
                                          const std::string& key);
std::size_t read_choice(const Ctx& c, const YAML::Node& n, const std::string& key,
                        const std::vector<std::string>& words);
Vec4 read_vec4(const Ctx& c, const YAML::Node& n, const std::string& key);
// A time in seconds, returned in integer nanoseconds.
std::int64_t read_time_ns(const Ctx& c, const YAML::Node& n, const std::string& key);

}  // namespace fjr::config_detail
