// The modelled network, actuator and sensor effects (core/fjr/core/effects.hpp): each equation
// in closed form, against a reference run where one exists, and their scenario keys.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "../support/scenario_errors.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/core/effects.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {
namespace {

const std::string kScenarios = std::string(FJR_SOURCE_ROOT) + "/scenarios/";

MemberCommand command_u(double u) {
  MemberCommand c;
  c.u = u;
  return c;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// The u the link delivers at steps 0..n-1 for sent u_k = k + 1.
std::vector<double> delivered(const CommandEffects& e, std::uint64_t seed, int n) {
  CommandLink link(e, seed);
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(link.deliver(k, command_u(k + 1.0)).u);
  return out;
}

TEST(CommandLink, ADelayOfKStepsShiftsTheCommandsByExactlyKWithZeroBefore) {
  for (std::int64_t K : {0, 1, 3, 7}) {
    CommandEffects e;
    e.delay_steps = K;
    const auto u = delivered(e, 1, 50);
    for (int k = 0; k < 50; ++k)
      EXPECT_EQ(u[static_cast<std::size_t>(k)], k < K ? 0.0 : static_cast<double>(k - K + 1))
          << "K " << K << " k " << k;
  }
}

TEST(CommandLink, LossZeroIsTheIdentityAndLossOneHoldsTheFirstCommand) {
  CommandEffects none;
  none.loss_p = 0.0;
  const auto u0 = delivered(none, 5, 100);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(u0[static_cast<std::size_t>(k)], k + 1.0);
  CommandEffects all;
  all.loss_p = 1.0;
  for (double u : delivered(all, 5, 100)) EXPECT_EQ(u, 1.0);
}

TEST(CommandLink, ALostCommandIsReplacedByTheLastOneThatArrivedAtTheRateP) {
  CommandEffects e;
  e.loss_p = 0.2;
  const CommandLink probe(e, 9);
  const auto u = delivered(e, 9, 20000);
  int lost = 0;
  double held = 0;
  for (int k = 0; k < 20000; ++k) {
    if (probe.lost(k))
      ++lost;
    else
      held = k + 1.0;
    ASSERT_EQ(u[static_cast<std::size_t>(k)], held) << k;
  }
  EXPECT_NEAR(lost / 20000.0, 0.2, 0.01);
}

TEST(CommandLink, JitterDelaysButNeverReordersAndStaysWithinItsBound) {
  CommandEffects e;
  e.delay_steps = 2;
  e.jitter_max_steps = 4;
  e.jitter_p = 0.5;
  const CommandLink probe(e, 4);
  const auto u = delivered(e, 4, 5000);
  int late = 0;
  for (int k = 0; k < 5000; ++k) {
    const std::int64_t d = probe.jitter(k);
    ASSERT_GE(d, 0);
    ASSERT_LE(d, 4);
    late += d > 0;
    const double v = u[static_cast<std::size_t>(k)];
    if (k > 0) {
      ASSERT_GE(v, u[static_cast<std::size_t>(k - 1)]) << "reordered at " << k;
    }
    ASSERT_LE(v, std::max(0.0, k - 2 + 1.0));  // never earlier than the delay
    if (k >= 6) {
      ASSERT_GE(v, static_cast<double>(k - 6 + 1));  // at most K + max late
    }
  }
  EXPECT_NEAR(late / 5000.0, 0.5, 0.03);
}

TEST(Actuator, SaturationClipsDeadzoneShiftsAndRateLimitRamps) {
  Actuator sat({2.0, 0.0, 0.0}, 1e-3);
  EXPECT_EQ(sat.apply(5.0), 2.0);
  EXPECT_EQ(sat.apply(-7.0), -2.0);
  EXPECT_EQ(sat.apply(1.5), 1.5);
  Actuator dz({0.0, 0.0, 0.5}, 1e-3);
  EXPECT_EQ(dz.apply(0.25), 0.0);
  EXPECT_EQ(dz.apply(-0.5), 0.0);
  EXPECT_EQ(dz.apply(2.0), 1.5);
  EXPECT_EQ(dz.apply(-2.0), -1.5);
  Actuator rl({0.0, 1000.0, 0.0}, 1e-3);  // 1 N m per step from a_{-1} = 0
  EXPECT_EQ(rl.apply(3.5), 1.0);
  EXPECT_EQ(rl.apply(3.5), 2.0);
  EXPECT_EQ(rl.apply(3.5), 3.0);
  EXPECT_EQ(rl.apply(3.5), 3.5);
  EXPECT_EQ(rl.apply(-10.0), 2.5);
}

TEST(Sensor, QuantizationRoundsToTheGridHalfAwayFromZero) {
  const Vec4 q{0.25, 0.0, 0.5, 2.0};
  const Vec4 y = Sensor::quantize({0.3, 0.123456, -0.75, 3.0}, q);
  EXPECT_EQ(y[0], 0.25);
  EXPECT_EQ(y[1], 0.123456);  // q = 0: exact
  EXPECT_EQ(y[2], -1.0);      // -1.5 grid steps rounds away from zero
  EXPECT_EQ(y[3], 4.0);       // 1.5 grid steps
}

TEST(Sensor, ADelayOfKStepsGivesTheMeasurementOfStepKMinusKAndTheFirstBefore) {
  SensorSpec s;
  s.delay_steps = 3;
  Sensor sensor(s);
  for (int k = 0; k < 20; ++k) {
    const Vec4 y = sensor.measure({k + 10.0, 0, 0, 0});
    EXPECT_EQ(y[0], k < 3 ? 10.0 : k - 3 + 10.0) << k;
  }
}

// The plant's states for a fixed (open-loop) command sequence.
std::vector<Vec4> open_loop(const EpisodeSpec& spec, const std::vector<double>& u) {
  PlantRole plant(spec);
  std::vector<Vec4> xs{plant.initial().members[0].x};
  CommandData cmd;
  cmd.members.resize(1);
  for (std::size_t k = 0; k < u.size(); ++k) {
    cmd.step = static_cast<std::int64_t>(k);
    cmd.members[0].u = u[k];
    xs.push_back(plant.advance(cmd).members[0].x);
  }
  return xs;
}

TEST(PlantEffects, ADelayedPlantEqualsTheUndelayedPlantFedTheShiftedCommandsBitForBit) {
  EpisodeSpec spec;
  spec.steps = 300;
  std::vector<double> u(300);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = 0.3 * std::sin(0.05 * static_cast<double>(k));
  const std::int64_t K = 4;
  EpisodeSpec delayed = spec;
  delayed.effects.command.delay_steps = K;
  std::vector<double> shifted(u.size(), 0.0);
  for (std::size_t k = K; k < u.size(); ++k) shifted[k] = u[k - K];
  const auto a = open_loop(delayed, u);
  const auto b = open_loop(spec, shifted);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    for (std::size_t i = 0; i < 4; ++i) ASSERT_TRUE(same_bits(a[k][i], b[k][i])) << k << " " << i;
}

// u of member 0's trace rows of an in-process run.
std::vector<double> traced_u(const EpisodeSpec& spec, EpisodeOutcome* out = nullptr) {
  std::vector<double> u;
  const auto o = run_in_process(
      spec, [&](std::uint32_t, const TraceRow& r) { u.push_back(r.u); }, {0}, 1);
  if (out) *out = o;
  return u;
}

TEST(RunEffects, SaturationBoundsTheAppliedInputAndReachesTheBound) {
  Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  const auto free_u = traced_u(s.episode);
  double peak = 0;
  for (double v : free_u) peak = std::max(peak, std::abs(v));
  s.episode.effects.actuator.saturation = 0.5 * peak;
  EpisodeOutcome out;
  const auto u = traced_u(s.episode, &out);
  int at_bound = 0;
  for (double v : u) {
    ASSERT_LE(std::abs(v), 0.5 * peak);
    at_bound += std::abs(v) == 0.5 * peak;
  }
  EXPECT_GT(at_bound, 0);
  EXPECT_EQ(out.members[0].status, Status::ok) << out.members[0].reason;
}

TEST(RunEffects, LossOneAppliesUOfStepZeroThroughoutAndCostsIt) {
  Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  s.episode.steps = 500;
  s.episode.effects.command.loss_p = 1.0;
  EpisodeOutcome out;
  const auto u = traced_u(s.episode, &out);
  for (double v : u) ASSERT_EQ(v, u[0]);
  const auto ref = run_in_process(load_scenario(kScenarios + "paper_r10.yaml").episode);
  EXPECT_TRUE(same_bits(out.members[0].u0, ref.members[0].u0));  // c_0 always arrives
}

TEST(RunEffects, EveryEffectOnGivesTheSameBitsTwiceAndDiffersFromThePaperRun) {
  const Scenario s = load_scenario(kScenarios + "studies_effects.yaml");
  const auto a = run_in_process(s.episode);
  const auto b = run_in_process(s.episode);
  const auto ref = run_in_process(load_scenario(kScenarios + "paper_r10.yaml").episode);
  EXPECT_TRUE(same_bits(a.members[0].J, b.members[0].J));
  EXPECT_NE(a.members[0].J, ref.members[0].J);
  std::printf("studies_effects J = %.17g (paper_r10 J = %.17g)\n", a.members[0].J,
              ref.members[0].J);
}

TEST(RunEffects, TheContinuousModeRefusesTheSampledEffects) {
  const Scenario s = load_scenario(kScenarios + "studies_effects.yaml");
  EXPECT_THROW(run_continuous(s.episode, s.continuous), InputError);
}

using fjr::testing::error_of;

TEST(EffectKeys, ParsedIntoTheSpecAndWrittenToTheResolvedFileThatReadsBack) {
  const Scenario s = load_scenario(kScenarios + "studies_effects.yaml");
  const EffectsSpec& e = s.episode.effects;
  EXPECT_EQ(e.command.delay_steps, 2);
  EXPECT_EQ(e.command.jitter_max_steps, 2);
  EXPECT_EQ(e.command.jitter_p, 0.1);
  EXPECT_EQ(e.command.loss_p, 0.05);
  EXPECT_EQ(e.actuator.saturation, 4.0);
  EXPECT_EQ(e.actuator.rate_limit, 2000.0);
  EXPECT_EQ(e.actuator.deadzone, 0.01);
  EXPECT_EQ(e.sensor.delay_steps, 1);
  const std::string text = resolved_yaml(s);
  EXPECT_NE(text.find("delay: {steps: 2}"), std::string::npos) << text;
  EXPECT_NE(text.find("actuator: {saturation: 4"), std::string::npos);
  EXPECT_EQ(parse_scenario(text, "resolved.yaml").episode.effects, e);
}

TEST(EffectKeys, BadValuesAreRefusedWithFileLineColumnAndTheKey) {
  EXPECT_EQ(error_of("disturbances:\n  command_loss: {p: 1.5}\n"),
            "s.yaml:2:21: key 'disturbances.command_loss.p': expected a probability from 0 to 1, "
            "got 1.5");
  EXPECT_NE(error_of("disturbances:\n  delay: {stepz: 2}\n")
                .find("s.yaml:2:11: key 'disturbances.delay.stepz'"),
            std::string::npos)
      << error_of("disturbances:\n  delay: {stepz: 2}\n");
  EXPECT_NE(error_of("actuator: {saturation: -1}\n").find("s.yaml:1:24: key 'actuator.saturation'"),
            std::string::npos)
      << error_of("actuator: {saturation: -1}\n");
  EXPECT_NE(error_of("sensor: {delay_steps: 1.5}\n").find("key 'sensor.delay_steps'"),
            std::string::npos);
  EXPECT_NE(error_of("hold: affine\nactuator: {deadzone: 0.1}\n").find("key 'actuator'"),
            std::string::npos);
}

TEST(EffectKeys, ARegridKeepsTheDelayTimeOrIsRefusedNamingTheKey) {
  EpisodeSpec e;
  e.h_ns = 1'000'000;
  e.effects.command.delay_steps = 4;
  e.effects.sensor.delay_steps = 2;
  const EpisodeSpec r = regridded(e, 2'000'000);
  EXPECT_EQ(r.effects.command.delay_steps, 2);
  EXPECT_EQ(r.effects.sensor.delay_steps, 1);
  e.effects.command.delay_steps = 3;
  EXPECT_NE(regrid_problem(e, 2'000'000).find("disturbances.delay.steps = 3 steps"),
            std::string::npos)
      << regrid_problem(e, 2'000'000);
}

}  // namespace
}  // namespace fjr
