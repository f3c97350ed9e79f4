// The YAML reading primitives of the scenario parser: typed scalars, lists, times, checked
// mappings (yaml_read.hpp). Every failure is an InputError naming the key.
#include "yaml_read.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace fjr::config_detail {

namespace {
// Ignores every event: used only to count the documents of a text.
class NoEvents : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

// True if the text holds more than one YAML document. Stops after the second: yaml-cpp 0.7's
// LoadAll never ends on a stray top-level ',' (each call yields another empty document) and
// grows memory without bound.
bool more_than_one_document(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  NoEvents ignore;
  int docs = 0;
  while (docs < 2 && parser.HandleNextDocument(ignore)) ++docs;
  return docs > 1;
}

// A quoted scalar ("31", '31') or one tagged !!str is a string, never a number.
bool is_quoted(const YAML::Node& n) {
  return n.IsScalar() && (n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str");
}

// What a node is, for the "got" part of a message.
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsScalar()) return is_quoted(n) ? "the string \"" + n.Scalar() + "\"" : n.Scalar();
  if (n.IsSequence()) return "a list of " + std::to_string(n.size()) + " items";
  return "a mapping";
}

// "FILE:LINE:COLUMN" of a node (yaml-cpp counts both from 0), or FILE for a node without a mark.
std::string where_at(const std::string& where, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.is_null() || m.line < 0 || m.column < 0) return where;
  return where + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

// A path in the scenario file `where` (dds.profile, dds.security): a relative one is relative
// to that file's folder; the result is absolute, so that scenario.resolved.yaml reruns from
// any directory. "" stays "".
std::string path_of_scenario(const std::string& where, const std::string& p) {
  namespace fs = std::filesystem;
  if (p.empty()) return p;
  std::error_code ec;
  fs::path r(p);
  // `where` is the file, or the file and a sweep point ("FILE [KEY=V, ...]", config/sweep.cpp).
  std::string file = where;
  if (!fs::is_regular_file(fs::path(file), ec) && file.find(" [") != std::string::npos)
    file = file.substr(0, file.rfind(" ["));
  if (r.is_relative() && fs::is_regular_file(fs::path(file), ec))
    r = fs::path(file).parent_path() / r;
  return fs::absolute(r, ec).lexically_normal().string();
}

double read_number(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "a number", describe(n));
  auto v = scalar_to_double(n.Scalar());
  if (!v) c.fail(key, "a number", describe(n));
  if (!std::isfinite(*v)) c.fail(key, "a finite number", describe(n));
  return *v;
}

long long read_integer(const Ctx& c, const YAML::Node& n, const std::string& key, long long lo,
                       long long hi) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "an integer", describe(n));
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  long long v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    c.fail(key, "an integer", describe(n));
  if (v < lo || v > hi) c.fail(key, Ctx::range_text(lo, hi), describe(n));
  return v;
}

std::uint64_t read_seed(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "a non-negative integer", describe(n));
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  std::uint64_t v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    c.fail(key, "a non-negative integer", describe(n));
  return v;
}

bool read_bool(const Ctx& c, const YAML::Node& n, const std::string& key) {
  bool v = false;
  if (!n.IsScalar() || is_quoted(n) || !YAML::convert<bool>::decode(n, v))
    c.fail(key, "true or false", describe(n));
  return v;
}

std::string read_string(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (n.IsNull()) return "";
  if (!n.IsScalar()) c.fail(key, "a string", describe(n));
  return n.Scalar();
}

// A list of strings ([] or null: empty).
std::vector<std::string> read_string_list(const Ctx& c, const YAML::Node& n,
                                          const std::string& key) {
  std::vector<std::string> v;
  if (n.IsNull()) return v;
  if (!n.IsSequence()) c.fail(key, "a list of strings", describe(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) c.fail(key, "a list of strings", describe(n[i]));
    v.push_back(n[i].Scalar());
  }
  return v;
}

std::size_t read_choice(const Ctx& c, const YAML::Node& n, const std::string& key,
                        const std::vector<std::string>& words) {
  if (!n.IsScalar()) c.fail(key, one_of(words), describe(n));
  auto it = std::find(words.begin(), words.end(), n.Scalar());
  if (it == words.end()) c.fail(key, one_of(words), describe(n));
  return static_cast<std::size_t>(it - words.begin());
}

Vec4 read_vec4(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 4) c.fail(key, "a list of 4 numbers", describe(n));
  Vec4 v{};
  for (std::size_t i = 0; i < 4; ++i)
    v[i] = read_number(c, n[i], key + "[" + std::to_string(i) + "]");
  return v;
}

// A time in seconds, returned in integer nanoseconds.
std::int64_t read_time_ns(const Ctx& c, const YAML::Node& n, const std::string& key) {
  const double s = read_number(c, n, key);
  auto ns = to_ns(s);
  if (!ns && !(std::fabs(s) < 9.0e9))  // what to_ns can hold in int64 nanoseconds
    c.fail(key, "a time in seconds of at most 9e9 s (285 years)", describe(n));
  if (!ns) c.fail(key, "a time in seconds that is a whole number of nanoseconds", describe(n));
  return *ns;
}

}  // namespace fjr::config_detail
