#pragma once
// Counter-based random streams: a draw is a pure function of (seed, member, channel, interval),
// so a member's noise does not depend on which other members share its episode, nor on the
// process that computes it. The normal transform is the project's own (Box-Muller), not the
// standard library's distributions (which differ between implementations).
#include <cstdint>

namespace fjr {

enum class NoiseChannel : std::uint32_t {
  motor_torque = 1,
  link_torque = 2,
  sensor_x1 = 10,       // sensor_x1 + i for state component i
  command_jitter = 20,  // the extra delay of a command (core/fjr/core/effects.hpp)
  command_loss = 21,    // whether a command is lost (core/fjr/core/effects.hpp)
  plant_sample = 100,   // parametric uncertainty: the sampled plants (core/uncertainty)
};

// A 64-bit uniform integer from the key (a SplitMix64-style finaliser over the mixed key).
std::uint64_t random_bits(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                          std::uint64_t interval, std::uint32_t lane = 0);
// A uniform double strictly inside (0,1): ((bits >> 12) + 0.5) 2^-52.
double random_uniform(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                      std::uint64_t interval, std::uint32_t lane = 0);
// A standard normal: z = sqrt(-2 ln u1) cos(2 pi u2), u1,u2 from lanes 0 and 1 of the key.
double random_normal(std::uint64_t seed, std::uint32_t member, std::uint32_t channel,
                     std::uint64_t interval);

}  // namespace fjr
