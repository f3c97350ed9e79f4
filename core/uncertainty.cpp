#include "fjr/core/uncertainty.hpp"

#include <cmath>

#include "fjr/core/random.hpp"

namespace fjr {
namespace {

constexpr std::uint32_t kChannel = static_cast<std::uint32_t>(NoiseChannel::plant_sample);

// xi for parameter p of plant j: 2u - 1 (uniform on [-1, 1]) or z ~ N(0, 1) with |z| <= 3.
double draw(const ParamSpread& s, std::uint64_t seed, std::uint32_t j, std::uint64_t p) {
  if (s.rel == 0.0) return 0.0;
  if (s.dist == SpreadKind::uniform) return 2.0 * random_uniform(seed, j, kChannel, p) - 1.0;
  for (std::uint64_t a = 0;; ++a) {
    const double z = random_normal(seed, j, kChannel, 4 * a + p);
    if (std::abs(z) <= 3.0) return z;  // P(|z| > 3) = 0.27 %: a second attempt is rare
  }
}

}  // namespace

PlantParams sample_plant(const UncertaintySpec& u, const PlantParams& nominal, std::uint64_t seed,
                         std::uint32_t j) {
  PlantParams p = nominal;
  p.k = nominal.k * (1.0 + u.k.rel * draw(u.k, seed, j, 0));
  p.Mgl = nominal.Mgl * (1.0 + u.Mgl.rel * draw(u.Mgl, seed, j, 1));
  p.Jm = nominal.Jm * (1.0 + u.Jm.rel * draw(u.Jm, seed, j, 2));
  p.I = nominal.I * (1.0 + u.I.rel * draw(u.I, seed, j, 3));
  return p;
}

std::vector<PlantParams> sample_plants(const UncertaintySpec& u, const PlantParams& nominal,
                                       std::uint64_t seed, int n) {
  std::vector<PlantParams> out;
  for (int j = 0; j < n; ++j)
    out.push_back(sample_plant(u, nominal, seed, static_cast<std::uint32_t>(j)));
  return out;
}

std::uint64_t sample_noise_seed(std::uint64_t seed, std::uint32_t j) {
  return random_bits(seed, j, kChannel, 1000) >> 32;
}

}  // namespace fjr
