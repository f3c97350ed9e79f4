#pragma once
// The scenario keys of the modelled effects (core/fjr/core/effects.hpp, docs/studies.md): the
// network keys inside disturbances:, and the actuator: and sensor: sections. A value out of
// range is refused with the FILE:LINE:COLUMN of its node. Private to config/.
#include "fjr/core/spec.hpp"
#include "yaml_read.hpp"

namespace fjr::config_detail {

// The keys of disturbances: that read_command_effects reads.
inline const std::vector<std::string> kCommandEffectKeys{"delay", "jitter", "command_loss"};

// disturbances.delay: {steps: K}, disturbances.jitter: {max_steps: K, p: P},
// disturbances.command_loss: {p: P}, from the disturbances: mapping `dm`.
void read_command_effects(const Ctx& c, const MapReader& dm, CommandEffects& e);
// actuator: {saturation: U, rate_limit: R, deadzone: D} and
// sensor: {quantization: [q1, q2, q3, q4], delay_steps: K}, from the top-level mapping `m`.
void read_io_effects(const Ctx& c, const MapReader& m, EffectsSpec& e);

}  // namespace fjr::config_detail
