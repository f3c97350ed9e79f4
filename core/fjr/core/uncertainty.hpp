#pragma once
// Parametric uncertainty of the plant: the robot's k, Mgl, Jm and I are known only to a relative
// spread. N plants are drawn from counter-based streams (core/random), so a seed gives the same
// plants in every process; the controller keeps the nominal model.
#include <cstdint>
#include <vector>

#include "fjr/core/spec.hpp"

namespace fjr {

enum class SpreadKind : std::uint8_t { uniform = 0, normal = 1 };

// p_j = p (1 + rel xi_j): xi uniform on [-1, 1], or standard normal truncated to |xi| <= 3.
struct ParamSpread {
  double rel = 0.0;
  SpreadKind dist = SpreadKind::uniform;
  bool operator==(const ParamSpread&) const = default;
};

struct UncertaintySpec {
  bool enabled = false;  // an `uncertainty:` section is present
  ParamSpread k, Mgl, Jm, I;
  int samples = 16;                // N plants
  std::uint64_t seed = 1;          // of the N plants
  std::uint64_t holdout_seed = 2;  // of the held-out plants (fjr optimize's comparison)
  int holdout_samples = 64;
  bool noise_seeds = false;  // each plant also gets its own noise seed (else the member's seed)
  bool operator==(const UncertaintySpec&) const = default;
};

// Plant j of the sample `seed` (j = 0..n-1): the key is (seed, member j, channel
// NoiseChannel::plant_sample, interval 4 a + p) with p = 0..3 for k, Mgl, Jm, I and a = 0, 1, ...
// the attempt of a truncated normal (a draw with |xi| > 3 is drawn again with a + 1).
PlantParams sample_plant(const UncertaintySpec& u, const PlantParams& nominal, std::uint64_t seed,
                         std::uint32_t j);
std::vector<PlantParams> sample_plants(const UncertaintySpec& u, const PlantParams& nominal,
                                       std::uint64_t seed, int n);
// The noise seed of plant j when noise_seeds is on: the top 32 bits of the key's bits on
// channel NoiseChannel::plant_sample, interval 1000 (so seeds stay printable and exact in YAML).
std::uint64_t sample_noise_seed(std::uint64_t seed, std::uint32_t j);

}  // namespace fjr
