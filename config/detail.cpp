// The helpers shared inside config/ (config/detail.hpp).
#include "detail.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace fjr::config_detail {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += sep;
    out += v[i];
  }
  return out;
}

std::string one_of(const std::vector<std::string>& v) {
  return "one of " + join(v);
}

// The shortest text that reads back as the same double.
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Integer nanoseconds as an exact decimal number of seconds: 1000000 -> "0.001".
std::string ns_to_s(std::int64_t ns) {
  const bool neg = ns < 0;
  // |INT64_MIN| does not fit; times are bounded far below it by to_ns().
  const std::uint64_t a =
      neg ? static_cast<std::uint64_t>(-(ns + 1)) + 1u : static_cast<std::uint64_t>(ns);
  std::string s = std::to_string(a / 1'000'000'000u);
  std::uint64_t frac = a % 1'000'000'000u;
  if (frac) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%09llu", static_cast<unsigned long long>(frac));
    std::string f(buf);
    while (!f.empty() && f.back() == '0') f.pop_back();
    s += "." + f;
  }
  return neg ? "-" + s : s;
}

// The wall-clock time of a real-time episode, T / rtf, in seconds.
double realtime_wall_s(const EpisodeSpec& ep, double rtf) {
  return static_cast<double>(ep.steps) * static_cast<double>(ep.h_ns) * 1e-9 / rtf;
}

std::string rtf_text(double rtf, double wall_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " (T / rtf = %.3g s)", wall_s);
  return num(rtf) + buf;
}

std::string vec_text(const Vec4& v, std::string (*f)(double)) {
  std::string out("[");  // appends, not operator+ chains (GCC 12 -Wrestrict false positive)
  for (std::size_t i = 0; i < 4; ++i) {
    if (i) out.append(", ");
    out.append(f(v[i]));
  }
  out.push_back(']');
  return out;
}

// Seconds -> integer ns; nullopt if not finite, out of range, or not a whole number of ns.
std::optional<std::int64_t> to_ns(double seconds) {
  if (!std::isfinite(seconds)) return std::nullopt;
  const double scaled = seconds * 1e9;
  if (!(std::fabs(scaled) < 9.0e18)) return std::nullopt;
  const long long ns = std::llround(scaled);
  if (std::fabs(scaled - static_cast<double>(ns)) > 1e-9 * std::max(1.0, std::fabs(scaled)))
    return std::nullopt;
  return static_cast<std::int64_t>(ns);
}

std::optional<double> scalar_to_double(const std::string& text) {
  std::string t = text;
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  if (t == ".inf" || t == ".Inf" || t == ".INF") return std::numeric_limits<double>::infinity();
  if (t == "-.inf" || t == "-.Inf" || t == "-.INF") return -std::numeric_limits<double>::infinity();
  if (t == ".nan" || t == ".NaN" || t == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (t.empty()) return std::nullopt;
  double v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  // d[i][j]: distance between the first i characters of a and the first j of b.
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string nearest_word(const std::string& typed, const std::vector<std::string>& allowed) {
  const std::size_t limit = std::min<std::size_t>(2, (typed.size() + 1) / 3);
  std::string best;
  std::size_t best_d = limit + 1;
  for (const std::string& w : allowed) {
    const std::size_t d = edit_distance(typed, w);
    if (d < best_d) {
      best = w;
      best_d = d;
    }
  }
  return best;
}

}  // namespace fjr::config_detail
