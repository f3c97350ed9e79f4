#pragma once
// Internal to config/: the helpers and limits that parse, validate, overrides and the resolved
// writer share (message texts, number formats, the error context). Not a public header.
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fjr/config/scenario.hpp"

namespace fjr::config_detail {

inline constexpr int kMaxDomain = 232;
inline constexpr std::size_t kMaxNameBytes = 128;
inline constexpr const char* kRealtimeWallBound =
    "a real-time factor for which the episode lasts at most 1e7 s of wall-clock time (T / rtf)";
static_assert(kMaxRealtimeWallS == 1e7);
inline constexpr int kMaxLanes = 64;

std::string join(const std::vector<std::string>& v, const char* sep = ", ");
std::string one_of(const std::vector<std::string>& v);
// The shortest text that reads back as the same double (std::to_chars): 3.28, not
// 3.2799999999999998; .nan, .inf, -.inf as YAML spells them. For messages and the resolved file.
std::string num(double v);
// Integer nanoseconds as an exact decimal number of seconds: 1000000 -> "0.001".
std::string ns_to_s(std::int64_t ns);
// The wall-clock time of a real-time episode, T / rtf, in seconds.
double realtime_wall_s(const EpisodeSpec& ep, double rtf);
std::string rtf_text(double rtf, double wall_s);
std::string vec_text(const Vec4& v, std::string (*f)(double));
// Seconds -> integer ns; nullopt if not finite, out of range, or not a whole number of ns.
std::optional<std::int64_t> to_ns(double seconds);
std::optional<double> scalar_to_double(const std::string& text);
// The edit distance between a and b: insertions, deletions, substitutions and swaps of two
// neighbouring characters each count 1 (optimal string alignment).
std::size_t edit_distance(const std::string& a, const std::string& b);
// The allowed word nearest to `typed`, when it is close: at most 2 edits, and at most one per
// three characters of `typed` (rounded up from length + 1), so a one-letter key never gets a
// guess; the first of equally near ones. "" when none is that close.
std::string nearest_word(const std::string& typed, const std::vector<std::string>& allowed);

// ---------------------------------------------------------------------------------------------
// Reading YAML nodes with messages that name the file and the dotted key.

struct Ctx {
  std::string where;
  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& got) const {
    throw InputError(where, key, expected, got);
  }
  // lo <= v <= hi, else "expected an integer from lo to hi".
  void check_range(const std::string& key, long long v, long long lo, long long hi) const {
    if (v < lo || v > hi) fail(key, range_text(lo, hi), std::to_string(v));
  }
  // v >= lo (0 or 1), else "expected a non-negative integer" / "a positive integer".
  void check_at_least(const std::string& key, long long v, long long lo) const {
    if (v < lo)
      fail(key, lo > 0 ? "a positive integer" : "a non-negative integer", std::to_string(v));
  }
  static std::string range_text(long long lo, long long hi) {
    return "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  }
};

template <class T>
void check_choice(const Ctx& c, const std::string& v, const std::vector<T>& words,
                  const std::string& key) {
  if (std::find(words.begin(), words.end(), v) == words.end())
    c.fail(key, one_of(words), "\"" + v + "\"");
}

}  // namespace fjr::config_detail
