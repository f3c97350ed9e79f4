#pragma once
// optimizer.objective and the sampled plants of a scenario's `uncertainty:` section.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fjr/config/scenario.hpp"

namespace fjr {

// optimizer.objective parsed: kind nominal | mean | worst | cvar, alpha for cvar.
struct ObjectiveKind {
  enum Kind { nominal, mean, worst, cvar } kind = nominal;
  double alpha = 1.0;
};
std::optional<ObjectiveKind> objective_of(const std::string& text);
// The aggregate of the sampled J: mean, max, or the mean of the ceil(alpha N) largest (a sum in
// ascending order of the sorted values, so the bits do not depend on the input order for cvar
// and worst; mean sums in sample order).
double aggregate_J(const ObjectiveKind& k, const std::vector<double>& J);
// The scenario's episode with one member per sampled plant (seed `seed`, n plants): the gains
// and seed of member 0, the sampled plant as the member's truth, the nominal model.
EpisodeSpec sampled_episode(const Scenario& s, std::uint64_t seed, int n);

}  // namespace fjr
