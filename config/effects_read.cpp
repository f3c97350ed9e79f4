#include "effects_read.hpp"

#include "fjr/core/effects.hpp"

namespace fjr::config_detail {

namespace {

std::int64_t read_steps(const Ctx& c, const MapReader& r, const std::string& k) {
  return read_integer(c, r.get(k), r.key(k), 0, kMaxEffectSteps);
}

double read_probability(const Ctx& c, const MapReader& r, const std::string& k) {
  const double p = read_number(c, r.get(k), r.key(k));
  if (!(p >= 0 && p <= 1))
    throw InputError(where_at(c.where, r.get(k)), r.key(k), "a probability from 0 to 1",
                     describe(r.get(k)));
  return p;
}

// A non-negative amount where 0 switches the effect off.
double read_amount(const Ctx& c, const MapReader& r, const std::string& k) {
  const double v = read_number(c, r.get(k), r.key(k));
  if (!(v >= 0))
    throw InputError(where_at(c.where, r.get(k)), r.key(k), "a non-negative number (0: off)",
                     describe(r.get(k)));
  return v;
}

}  // namespace

void read_command_effects(const Ctx& c, const MapReader& dm, CommandEffects& e) {
  if (dm.has("delay")) {
    const MapReader r(c, dm.get("delay"), dm.key("delay"), {"steps"});
    if (r.has("steps")) e.delay_steps = read_steps(c, r, "steps");
  }
  if (dm.has("jitter")) {
    const MapReader r(c, dm.get("jitter"), dm.key("jitter"), {"max_steps", "p"});
    if (r.has("max_steps")) e.jitter_max_steps = read_steps(c, r, "max_steps");
    if (r.has("p")) e.jitter_p = read_probability(c, r, "p");
  }
  if (dm.has("command_loss")) {
    const MapReader r(c, dm.get("command_loss"), dm.key("command_loss"), {"p"});
    if (r.has("p")) e.loss_p = read_probability(c, r, "p");
  }
}

void read_io_effects(const Ctx& c, const MapReader& m, EffectsSpec& e) {
  if (m.has("actuator")) {
    const MapReader r(c, m.get("actuator"), "actuator", {"saturation", "rate_limit", "deadzone"});
    if (r.has("saturation")) e.actuator.saturation = read_amount(c, r, "saturation");
    if (r.has("rate_limit")) e.actuator.rate_limit = read_amount(c, r, "rate_limit");
    if (r.has("deadzone")) e.actuator.deadzone = read_amount(c, r, "deadzone");
  }
  if (m.has("sensor")) {
    const MapReader r(c, m.get("sensor"), "sensor", {"quantization", "delay_steps"});
    if (r.has("quantization")) {
      e.sensor.quantization = read_vec4(c, r.get("quantization"), r.key("quantization"));
      for (double q : e.sensor.quantization)
        if (!(q >= 0))
          throw InputError(where_at(c.where, r.get("quantization")), r.key("quantization"),
                           "4 non-negative numbers (0: exact)", describe(r.get("quantization")));
    }
    if (r.has("delay_steps")) e.sensor.delay_steps = read_steps(c, r, "delay_steps");
  }
}

}  // namespace fjr::config_detail
