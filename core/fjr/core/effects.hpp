#pragma once
// The modelled network, actuator and sensor effects of one episode (EffectsSpec in
// core/fjr/core/spec.hpp; the equations in docs/studies.md). Pure functions of the commands sent,
// the states measured and the member's seed, so the plant (which applies them) and the episode
// observer (which integrates the cost of the input actually applied) compute the same bits in
// every mode. Random draws use the counter-based streams of core/fjr/core/random.hpp with the
// member slot 0, keyed by the member's seed, as the noise.
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

// The limits of the effects (each steps count at most this: the in-flight queue stays bounded).
inline constexpr std::int64_t kMaxEffectSteps = 100000;

// What is wrong with an EffectsSpec, by its scenario key; nullopt when every value is in range.
struct EffectsProblem {
  std::string key, expected, got;
  std::string text() const { return key + ": expected " + expected + ", got " + got; }
};
std::optional<EffectsProblem> effects_problem(const EffectsSpec& e);

// The network between controller and plant for one member: delay K, jitter, loss.
//   arrival a_j = max(a_{j-1}, j + K + d_j)   (FIFO: a command never overtakes an earlier one)
//   d_j = 0 with probability 1 - p_j, else 1 + floor(U' max_steps)    (jitter)
//   c_j is lost when U'' < p_loss, for j >= 1 (c_0 always arrives: nothing before it to hold)
// The plant holds, over step k, the newest command that has arrived by step k, and the zero
// command (u = 0, K = 0, g = 0) until the first one arrives.
class CommandLink {
 public:
  CommandLink(const CommandEffects& e, std::uint64_t seed);
  // c_k sent at step k (k = 0, 1, 2, ... in order); returns the command held over step k.
  const MemberCommand& deliver(std::int64_t k, const MemberCommand& c);
  // True when c_j is lost (a pure function of the seed and j).
  bool lost(std::int64_t j) const;
  // The extra delay d_j (a pure function of the seed and j).
  std::int64_t jitter(std::int64_t j) const;

 private:
  CommandEffects e_;
  std::uint64_t seed_;
  std::int64_t last_arrival_ = 0;
  std::deque<std::pair<std::int64_t, MemberCommand>> in_flight_;  // (arrival step, command)
  MemberCommand held_{};
};

// The actuator of one member, on the held value u_k of a zero-order hold:
//   v = 0 if |u| <= D else u - D sign(u)                 (deadzone D)
//   r = a_{k-1} + clamp(v - a_{k-1}, -R h, R h), a_{-1} = 0   (rate limit R)
//   a_k = clamp(r, -U, U)                                  (saturation U)
// each step left out when its parameter is 0.
class Actuator {
 public:
  Actuator(const ActuatorSpec& a, double h) : a_(a), h_(h) {}
  double apply(double u);

 private:
  ActuatorSpec a_;
  double h_;
  double prev_ = 0.0;
};

// The command side of every member: the link, then the actuator. apply(sent) gives the command
// the plant integrates over step k; its status is the sent one's (a failed law ends the member
// at once, whatever the link does).
class CommandPath {
 public:
  explicit CommandPath(const EpisodeSpec& spec);
  const CommandData& apply(const CommandData& sent);

 private:
  bool active_;
  std::vector<CommandLink> links_;
  std::vector<Actuator> actuators_;
  CommandData out_;
};

// The sensor of one member: y_k = Q(m_{k-K}) with m_j = x_j + n_j the noisy measurement of step
// j (m_0 for k < K) and Q(y)_i = q_i round(y_i / q_i) (round half away from zero; q_i = 0 exact).
class Sensor {
 public:
  explicit Sensor(const SensorSpec& s) : s_(s) {}
  // The measurement m_k of step k in, the y_k the controller receives out (k = 0, 1, ...).
  Vec4 measure(const Vec4& m_k);
  static Vec4 quantize(const Vec4& y, const Vec4& q);

 private:
  SensorSpec s_;
  std::deque<Vec4> past_;  // m_{k-K} .. m_k
};

}  // namespace fjr
