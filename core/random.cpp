#include "fjr/core/random.hpp"

#include <cmath>

namespace fjr {
namespace {

// SplitMix64 finaliser (Steele, Lea, Flood 2014):
//   z ^= z >> 30; z *= 0xbf58476d1ce4e5b9; z ^= z >> 27; z *= 0x94d049bb133111eb; z ^= z >> 31.
// A bijection on 64-bit words with full avalanche.
std::uint64_t finalise(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Fold one key word into the state: h' = finalise(h + word * K) with K a distinct odd constant
// per key position (multiplying by an odd K is a bijection, so distinct words stay distinct).
std::uint64_t fold(std::uint64_t h, std::uint64_t word, std::uint64_t odd_constant) {
  return finalise(h + word * odd_constant);
}

constexpr std::uint64_t kInit = 0x9e3779b97f4a7c15ULL;  // golden-ratio increment of SplitMix64
constexpr std::uint64_t kSeedK = 0xd1b54a32d192ed03ULL;
constexpr std::uint64_t kMemberK = 0xaef17502108ef2d9ULL;
constexpr std::uint64_t kChannelK = 0xf1357aea2e62a9c5ULL;
constexpr std::uint64_t kIntervalK = 0xc2b2ae3d27d4eb4fULL;
constexpr std::uint64_t kLaneK = 0x165667b19e3779f9ULL;

constexpr double kTwoPi = 6.28318530717958647692;
constexpr double kTwoPowMinus52 = 1.0 / 4503599627370496.0;  // 2^-52

}  // namespace

// bits = F(F(F(F(F(init + seed K_s) + member K_m) + channel K_c) + interval K_i) + lane K_l),
// F the SplitMix64 finaliser.
std::uint64_t random_bits(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                          std::uint64_t interval, std::uint32_t lane) {
  std::uint64_t h = kInit;
  h = fold(h, seed, kSeedK);
  h = fold(h, member, kMemberK);
  h = fold(h, channel, kChannelK);
  h = fold(h, interval, kIntervalK);
  h = fold(h, lane, kLaneK);
  return h;
}

// u = ((bits >> 12) + 1/2) 2^-52: the top 52 bits, centred in their cell, so
// 2^-53 <= u <= 1 - 2^-53 and u, 1 - u are equally likely.
// Why 52 and not 53 bits: ((bits >> 11) + 1/2) 2^-53 needs 54 significant bits. For
// bits >> 11 >= 2^52 the "+ 1/2" is a rounding tie (round-half-even), and the largest key maps
// to exactly 1.0, outside (0,1). With 52 bits every value 2 m + 1 < 2^53 is exact.
double random_uniform(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                      std::uint64_t interval, std::uint32_t lane) {
  const std::uint64_t top52 = random_bits(seed, member, channel, interval, lane) >> 12;
  return (static_cast<double>(top52) + 0.5) * kTwoPowMinus52;
}

// Box-Muller: z = sqrt(-2 ln u1) cos(2 pi u2), u1 from lane 0, u2 from lane 1. u1 > 0, so the
// logarithm is finite (|z| <= sqrt(-2 ln 2^-53) ~ 8.57).
double random_normal(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                     std::uint64_t interval) {
  const double u1 = random_uniform(seed, member, channel, interval, 0);
  const double u2 = random_uniform(seed, member, channel, interval, 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

}  // namespace fjr
