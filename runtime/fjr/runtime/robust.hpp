#pragma once
// The distribution of J and of the tube times over sampled plants (`uncertainty:`): what
// `fjr run` reports for such a scenario and what `fjr optimize` compares on a held-out sample.
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"

namespace fjr {

// Of n finite values: mean (1/n) sum v_j, min, max (the worst J or tube time) and the
// quantiles q(p) by linear interpolation between order statistics: with s sorted ascending,
// q(p) = s[i] + (r - i)(s[i+1] - s[i]), r = p (n - 1), i = floor(r).
struct Distribution {
  int n = 0;
  double mean = 0, min = 0, max = 0, q05 = 0, q25 = 0, q50 = 0, q75 = 0, q95 = 0;
};
Distribution distribution_of(std::vector<double> v);
nlohmann::json distribution_json(const Distribution& d);

// Over the members that ended ok: {"samples", "ok", "J": {...}, "tube_s": {"e1": {...}, ...}}.
nlohmann::json sample_stats_json(const std::vector<MemberResult>& results);

// One table line per statistic: "J  mean worst q05 q50 q95" and the four tube times.
void print_sample_stats(std::ostream& os, const std::string& title,
                        const std::vector<MemberResult>& results);

}  // namespace fjr
