#include "fjr/core/effects.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "fjr/core/random.hpp"

namespace fjr {

namespace {
constexpr std::uint32_t kMemberSlot = 0;  // as the noise: streams keyed by the seed alone
constexpr auto kJitter = static_cast<std::uint32_t>(NoiseChannel::command_jitter);
constexpr auto kLoss = static_cast<std::uint32_t>(NoiseChannel::command_loss);
}  // namespace

CommandLink::CommandLink(const CommandEffects& e, std::uint64_t seed) : e_(e), seed_(seed) {}

bool CommandLink::lost(std::int64_t j) const {
  return j >= 1 && e_.loss_p > 0 &&
         random_uniform(seed_, kMemberSlot, kLoss, static_cast<std::uint64_t>(j)) < e_.loss_p;
}

std::int64_t CommandLink::jitter(std::int64_t j) const {
  if (e_.jitter_max_steps <= 0 || e_.jitter_p <= 0) return 0;
  const auto i = static_cast<std::uint64_t>(j);
  if (!(random_uniform(seed_, kMemberSlot, kJitter, i, 0) < e_.jitter_p)) return 0;
  // 1 + floor(U' max_steps), U' in (0,1): 1..max_steps
  const double u = random_uniform(seed_, kMemberSlot, kJitter, i, 1);
  const auto d = static_cast<std::int64_t>(u * static_cast<double>(e_.jitter_max_steps));
  return 1 + std::min(d, e_.jitter_max_steps - 1);
}

const MemberCommand& CommandLink::deliver(std::int64_t k, const MemberCommand& c) {
  if (!lost(k)) {
    last_arrival_ = std::max(last_arrival_, k + e_.delay_steps + jitter(k));
    in_flight_.emplace_back(last_arrival_, c);
  }
  while (!in_flight_.empty() && in_flight_.front().first <= k) {
    held_ = in_flight_.front().second;
    in_flight_.pop_front();
  }
  return held_;
}

double Actuator::apply(double u) {
  double v = u;
  if (a_.deadzone > 0) v = std::abs(u) <= a_.deadzone ? 0.0 : u - std::copysign(a_.deadzone, u);
  if (a_.rate_limit > 0) {
    const double step = a_.rate_limit * h_;
    v = prev_ + std::clamp(v - prev_, -step, step);
  }
  if (a_.saturation > 0) v = std::clamp(v, -a_.saturation, a_.saturation);
  prev_ = v;
  return v;
}

CommandPath::CommandPath(const EpisodeSpec& spec) : active_(spec.effects.any_command()) {
  if (!active_) return;
  for (const MemberSpec& m : spec.members) {
    links_.emplace_back(spec.effects.command, m.seed);
    actuators_.emplace_back(spec.effects.actuator, spec.h());
  }
}

const CommandData& CommandPath::apply(const CommandData& sent) {
  if (!active_) return sent;
  out_.step = sent.step;
  out_.members.resize(sent.members.size());
  for (std::size_t m = 0; m < sent.members.size() && m < links_.size(); ++m) {
    MemberCommand c = links_[m].deliver(sent.step, sent.members[m]);
    c.u = actuators_[m].apply(c.u);
    c.status = sent.members[m].status;
    out_.members[m] = c;
  }
  return out_;
}

Vec4 Sensor::quantize(const Vec4& y, const Vec4& q) {
  Vec4 r = y;
  for (std::size_t i = 0; i < 4; ++i)
    if (q[i] > 0) r[i] = q[i] * std::round(y[i] / q[i]);
  return r;
}

Vec4 Sensor::measure(const Vec4& m_k) {
  past_.push_back(quantize(m_k, s_.quantization));
  // Keep m_{k-K} .. m_k; for k < K the front is m_0.
  while (static_cast<std::int64_t>(past_.size()) > s_.delay_steps + 1) past_.pop_front();
  return past_.front();
}

namespace {
std::string num_text(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}
std::optional<EffectsProblem> steps_problem(const char* key, std::int64_t v) {
  if (v >= 0 && v <= kMaxEffectSteps) return std::nullopt;
  return EffectsProblem{key, "an integer from 0 to " + std::to_string(kMaxEffectSteps),
                        std::to_string(v)};
}
std::optional<EffectsProblem> amount_problem(const char* key, double v) {
  if (std::isfinite(v) && v >= 0) return std::nullopt;
  return EffectsProblem{key, "a non-negative number (0: off)", num_text(v)};
}
std::optional<EffectsProblem> p_problem(const char* key, double v) {
  if (v >= 0 && v <= 1) return std::nullopt;
  return EffectsProblem{key, "a probability from 0 to 1", num_text(v)};
}
}  // namespace

std::optional<EffectsProblem> effects_problem(const EffectsSpec& e) {
  const std::optional<EffectsProblem> checks[] = {
      steps_problem("disturbances.delay.steps", e.command.delay_steps),
      steps_problem("disturbances.jitter.max_steps", e.command.jitter_max_steps),
      p_problem("disturbances.jitter.p", e.command.jitter_p),
      p_problem("disturbances.command_loss.p", e.command.loss_p),
      amount_problem("actuator.saturation", e.actuator.saturation),
      amount_problem("actuator.rate_limit", e.actuator.rate_limit),
      amount_problem("actuator.deadzone", e.actuator.deadzone),
      amount_problem("sensor.quantization", e.sensor.quantization[0]),
      amount_problem("sensor.quantization", e.sensor.quantization[1]),
      amount_problem("sensor.quantization", e.sensor.quantization[2]),
      amount_problem("sensor.quantization", e.sensor.quantization[3]),
      steps_problem("sensor.delay_steps", e.sensor.delay_steps)};
  for (const auto& c : checks)
    if (c) return c;
  return std::nullopt;
}

}  // namespace fjr
