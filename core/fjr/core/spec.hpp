#pragma once
// Plain configuration structs with defaults: what one episode is. No DDS in here; the
// wire types in idl/ mirror these, and cosim/ converts between the two.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fjr/core/pacing.hpp"

namespace fjr {

// B <= 64: docs/architecture.md, "One step of the lock-step loop" (Ensembles).
inline constexpr int kMaxMembers = 64;  // members per episode
inline constexpr int kMaxNodes = 8;     // Gauss-Legendre nodes per communication step
inline constexpr int kRefDerivs = 6;    // x_d, x_d', ..., x_d^(5)

using Vec4 = std::array<double, 4>;
using Gains = std::array<double, 4>;              // lambda_1..lambda_4
using RefPoint = std::array<double, kRefDerivs>;  // x_d^(0..5) at one instant

// Immutable physical parameters of eq. (1). gravity_sign s enters nu2 = s*Mgl/I; the paper's
// printed state equation (and its figures) use s = +1 (link angle measured from upright).
struct PlantParams {
  double k = 31.0;    // joint stiffness [N m/rad]
  double Mgl = 0.8;   // [N m]
  double Jm = 0.004;  // motor inertia [kg m^2]
  double I = 0.031;   // link inertia [kg m^2]
  double gravity_sign = 1.0;
  bool operator==(const PlantParams&) const = default;
};

enum class Hold : std::uint8_t { zoh = 0, affine = 1 };

// Gaussian torque noise, held constant over intervals of hold_ns (a whole number of steps
// in the sampled modes). sigma = 0 switches it off.
struct NoiseSpec {
  double sigma = 0.0;
  std::int64_t hold_ns = 1'000'000;
  bool operator==(const NoiseSpec&) const = default;
};

enum class TorqueChannel : std::uint8_t { motor = 0, link = 1 };

// A constant torque `value` added on `channel` from start_ns on (a step disturbance).
struct StepTorqueSpec {
  bool enabled = false;
  TorqueChannel channel = TorqueChannel::motor;
  double value = 0.0;
  std::int64_t start_ns = 0;
  bool operator==(const StepTorqueSpec&) const = default;
};

struct Disturbances {
  NoiseSpec motor;                // added to u in the x4 equation
  NoiseSpec link;                 // torque on the link, in the x2 equation
  Vec4 sensor_sigma{0, 0, 0, 0};  // additive noise on the measured state, per step
  StepTorqueSpec step;
  bool operator==(const Disturbances&) const = default;
};

// Modelled network, actuator and sensor effects (docs/studies.md, with their equations). Steps
// are steps of h; 0 switches an effect off. The plant applies all of them
// (core/fjr/core/effects.hpp).
struct CommandEffects {
  std::int64_t delay_steps = 0;       // disturbances.delay.steps: c_k applied from step k + K
  std::int64_t jitter_max_steps = 0;  // disturbances.jitter.max_steps
  double jitter_p = 0.0;              // disturbances.jitter.p: a command is late with this p
  double loss_p = 0.0;                // disturbances.command_loss.p
  bool operator==(const CommandEffects&) const = default;
};

struct ActuatorSpec {
  double saturation = 0.0;  // U [N m]: |u| <= U (0: none)
  double rate_limit = 0.0;  // R [N m/s]: |u_k - u_{k-1}| <= R h (0: none)
  double deadzone = 0.0;    // D [N m]: |u| <= D gives 0, else u - D sign(u)
  bool operator==(const ActuatorSpec&) const = default;
};

struct SensorSpec {
  Vec4 quantization{0, 0, 0, 0};  // q_i: y_i = q_i round(y_i / q_i) (0: exact)
  std::int64_t delay_steps = 0;   // the controller gets the measurement of step k - K
  bool operator==(const SensorSpec&) const = default;
};

struct EffectsSpec {
  CommandEffects command;
  ActuatorSpec actuator;
  SensorSpec sensor;
  bool any_command() const {
    return command.delay_steps > 0 || (command.jitter_max_steps > 0 && command.jitter_p > 0) ||
           command.loss_p > 0 || actuator.saturation > 0 || actuator.rate_limit > 0 ||
           actuator.deadzone > 0;
  }
  bool any_sensor() const {
    bool q = false;
    for (double v : sensor.quantization) q = q || v > 0;
    return q || sensor.delay_steps > 0;
  }
  bool any() const { return any_command() || any_sensor(); }
  bool operator==(const EffectsSpec&) const = default;
};

struct SineTerm {
  double amplitude = 0.0;  // x_d += amplitude * sin(omega t + phase)
  double omega = 0.0;
  double phase = 0.0;
  bool operator==(const SineTerm&) const = default;
};

enum class ReferenceKind : std::uint8_t { paper = 0, sines = 1, rest_to_rest = 2 };

struct ReferenceSpec {
  ReferenceKind kind = ReferenceKind::paper;
  double offset = 0.0;          // sines
  std::vector<SineTerm> terms;  // sines
  double from = 0.0, to = 1.0;  // rest_to_rest [rad]
  std::int64_t start_ns = 0, duration_ns = 1'000'000'000;
  bool operator==(const ReferenceSpec&) const = default;
};

// One ensemble member: its gains and optionally its own plant truth, controller model and seed.
struct MemberSpec {
  Gains gains{3.28, -703.66, 1416.4, 25.2};
  std::optional<PlantParams> plant;  // defaults to EpisodeSpec::plant
  std::optional<PlantParams> model;  // defaults to EpisodeSpec::model
  std::uint64_t seed = 1;
  bool operator==(const MemberSpec&) const = default;
};

// Everything a lane needs to run one episode, identical in every mode.
struct EpisodeSpec {
  std::int64_t h_ns = 1'000'000;  // communication step h, integer nanoseconds
  std::int64_t steps = 7000;      // N; T = N h
  Hold hold = Hold::zoh;
  int nodes = 2;                  // Gauss-Legendre nodes per step for the in-step cost
  double max_substep_s = 2.5e-4;  // the fixed RK4 substep inside a step is at most this
  PlantParams plant;              // the truth
  PlantParams model;              // the controller's copy of the parameters
  Vec4 x0{0, 0, 0, 0};
  Vec4 Q{1.0, 0.01, 0.01, 0.01};  // diagonal of Q
  double R = 10.0;
  double tube_radius = 0.01;
  std::int64_t settle_ns = 3'000'000'000;  // max |e_i| is reported after this time
  ReferenceSpec reference;
  Disturbances disturbances;
  PacingSpec pacing;  // lock-step (default) or real time (pacing.hpp)
  EffectsSpec effects;
  std::vector<MemberSpec> members{MemberSpec{}};

  PlantParams plant_of(std::size_t m) const { return members[m].plant.value_or(plant); }
  PlantParams model_of(std::size_t m) const { return members[m].model.value_or(model); }
  double h() const { return static_cast<double>(h_ns) * 1e-9; }
  bool operator==(const EpisodeSpec&) const = default;
};

// Status words of the result contract (docs/outputs.md, "Statuses and exit codes").
enum class Status : std::uint8_t {
  ok = 0,
  diverged,
  timeout,
  peer_lost,
  rejected,
  invalid_input,
  deadline_missed  // real time: a command came too late (on_miss fail) or the watchdog fired
};
const char* to_string(Status s);

// Metrics of one member at the end of an episode.
struct MemberResult {
  Status status = Status::ok;
  std::string reason;
  double J = 0, J_e = 0, int_du2 = 0, u0 = 0;
  Vec4 tube_s{0, 0, 0, 0};       // last time |e_i| > radius
  Vec4 max_e_after{0, 0, 0, 0};  // max |e_i| for t >= settle
  std::int64_t diverged_step = -1;

  // The one way a member is marked failed: the status and reason, and no cost (J, J_e and
  // int (u - u_ss)^2 are NaN, null in summary.json); u(0) and the metrics stay as measured.
  void fail(Status s, std::string why);
  // A member that never ran (the episode failed before its first step): u(0) is NaN too.
  static MemberResult never_ran(Status s, std::string why);
};

// A member is diverged when a state component is non-finite or beyond this magnitude.
inline constexpr double kDivergenceBound = 1e6;
// |x_i| > kDivergenceBound or non-finite for some i: the one divergence test of every runner.
bool diverged(const Vec4& x);

}  // namespace fjr
