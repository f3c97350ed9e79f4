#include "fjr/runtime/robust.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace fjr {

Distribution distribution_of(std::vector<double> v) {
  Distribution d;
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  d.n = static_cast<int>(v.size());
  if (v.empty()) {
    d.mean = d.min = d.max = d.q05 = d.q25 = d.q50 = d.q75 = d.q95 =
        std::numeric_limits<double>::quiet_NaN();
    return d;
  }
  double sum = 0.0;
  for (double x : v) sum += x;
  d.mean = sum / static_cast<double>(v.size());
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    const double r = p * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(r));
    if (i + 1 >= v.size()) return v.back();
    return v[i] + (r - static_cast<double>(i)) * (v[i + 1] - v[i]);
  };
  d.min = v.front();
  d.max = v.back();
  d.q05 = q(0.05);
  d.q25 = q(0.25);
  d.q50 = q(0.50);
  d.q75 = q(0.75);
  d.q95 = q(0.95);
  return d;
}

nlohmann::json distribution_json(const Distribution& d) {
  const auto n = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  return {{"n", d.n},         {"mean", n(d.mean)}, {"worst", n(d.max)},
          {"best", n(d.min)}, {"q05", n(d.q05)},   {"q25", n(d.q25)},
          {"q50", n(d.q50)},  {"q75", n(d.q75)},   {"q95", n(d.q95)}};
}

namespace {

// The samples of J and of the four tube times over the members that finished ok.
struct OkSamples {
  int ok = 0;
  std::vector<double> J;
  std::array<std::vector<double>, 4> tube;
  explicit OkSamples(const std::vector<MemberResult>& results) {
    for (const MemberResult& r : results) {
      if (r.status != Status::ok) continue;
      ++ok;
      J.push_back(r.J);
      for (std::size_t i = 0; i < 4; ++i) tube[i].push_back(r.tube_s[i]);
    }
  }
};

const char* const kTubeKeys[4] = {"e1", "e2", "e3", "e4"};

}  // namespace

nlohmann::json sample_stats_json(const std::vector<MemberResult>& results) {
  const OkSamples s(results);
  nlohmann::json j;
  j["samples"] = results.size();
  j["ok"] = s.ok;
  j["J"] = distribution_json(distribution_of(s.J));
  nlohmann::json t;
  for (std::size_t i = 0; i < 4; ++i)
    t[kTubeKeys[i]] = distribution_json(distribution_of(s.tube[i]));
  j["tube_s"] = t;
  return j;
}

void print_sample_stats(std::ostream& os, const std::string& title,
                        const std::vector<MemberResult>& results) {
  const OkSamples s(results);
  const int ok = s.ok;
  char line[256];
  std::snprintf(line, sizeof line, "%s: %d of %zu plants ok\n", title.c_str(), ok, results.size());
  os << line;
  std::snprintf(line, sizeof line, "  %-9s %14s %14s %14s %14s %14s\n", "", "mean", "worst", "q05",
                "q50", "q95");
  os << line;
  const auto row = [&](const char* name, const std::vector<double>& v) {
    const Distribution d = distribution_of(v);
    std::snprintf(line, sizeof line, "  %-9s %14.10g %14.10g %14.10g %14.10g %14.10g\n", name,
                  d.mean, d.max, d.q05, d.q50, d.q95);
    os << line;
  };
  row("J", s.J);
  for (std::size_t i = 0; i < 4; ++i)
    row((std::string("tube_") + kTubeKeys[i] + " [s]").c_str(), s.tube[i]);
}

}  // namespace fjr
