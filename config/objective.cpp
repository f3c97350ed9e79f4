// optimizer.objective and the sampled plants of `uncertainty:`.
#include "fjr/config/objective.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail.hpp"

namespace fjr {

using namespace config_detail;

std::optional<ObjectiveKind> objective_of(const std::string& text) {
  if (text == "nominal") return ObjectiveKind{ObjectiveKind::nominal, 1.0};
  if (text == "mean") return ObjectiveKind{ObjectiveKind::mean, 1.0};
  if (text == "worst") return ObjectiveKind{ObjectiveKind::worst, 0.0};
  if (text.rfind("cvar:", 0) == 0) {
    const auto a = scalar_to_double(text.substr(5));
    if (a && std::isfinite(*a) && *a > 0 && *a <= 1) return ObjectiveKind{ObjectiveKind::cvar, *a};
  }
  return std::nullopt;
}

double aggregate_J(const ObjectiveKind& k, const std::vector<double>& J) {
  if (J.empty()) return std::numeric_limits<double>::quiet_NaN();
  for (double v : J)
    if (!std::isfinite(v)) return std::numeric_limits<double>::quiet_NaN();
  if (k.kind == ObjectiveKind::nominal || k.kind == ObjectiveKind::mean) {
    double sum = 0.0;  // (1/N) sum_j J_j, in sample order
    for (double v : J) sum += v;
    return sum / static_cast<double>(J.size());
  }
  std::vector<double> sorted = J;
  std::sort(sorted.begin(), sorted.end());
  if (k.kind == ObjectiveKind::worst) return sorted.back();  // max_j J_j
  // CVaR: the mean of the m = ceil(alpha N) largest, summed in ascending order.
  const auto n = sorted.size();
  const auto m = std::min<std::size_t>(
      n, std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(k.alpha * n - 1e-12))));
  double sum = 0.0;
  for (std::size_t i = n - m; i < n; ++i) sum += sorted[i];
  return sum / static_cast<double>(m);
}

EpisodeSpec sampled_episode(const Scenario& s, std::uint64_t seed, int n) {
  EpisodeSpec e = s.episode;
  const MemberSpec proto = e.members.at(0);
  const PlantParams nominal = e.plant_of(0);
  e.members.clear();
  for (int j = 0; j < n; ++j) {
    MemberSpec m = proto;
    m.plant = sample_plant(s.uncertainty, nominal, seed, static_cast<std::uint32_t>(j));
    m.model = proto.model.value_or(e.model);  // the controller keeps the nominal model
    if (s.uncertainty.noise_seeds) m.seed = sample_noise_seed(seed, static_cast<std::uint32_t>(j));
    e.members.push_back(m);
  }
  return e;
}

}  // namespace fjr
