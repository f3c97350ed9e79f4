// The modelled effects and `fjr sweep` over DDS (docs/studies.md): every effect on, the
// distributed run equals the in-process one bit for bit, and a sweep over two lanes gives each
// point the J of a single run of it. Domains 110-111 (CONTRIBUTING.md).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "../support/dds_runs.hpp"
#include "fjr/config/sweep.hpp"
#include "fjr/launch/sweep_launcher.hpp"

namespace fjr::testing {
namespace {

constexpr int kDomainBase = 110;

Scenario effects_scenario(int domain) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/studies_effects.yaml");
  s.dds.domain_id = domain;
  return s;
}

TEST(Studies, EveryEffectOnDistributedEqualsInProcessBitForBit) {
  const Scenario s = effects_scenario(kDomainBase);
  const RunResult a = in_process(s);
  const RunResult b = distributed(s);
  std::printf("every effect on: J in-process %.17g, distributed %.17g (%s), %.2f s wall\n",
              a.out.members[0].J, b.out.members[0].J, to_string(b.out.members[0].status), b.wall_s);
  expect_identical(a, b);
}

TEST(Studies, SweepOverTwoLanesGivesEachPointTheBitsOfASingleRun) {
  const Scenario base = effects_scenario(kDomainBase + 1);
  const std::vector<SweepAxis> axes{{"disturbances.delay.steps", {"0", "1", "3"}},
                                    {"disturbances.command_loss.p", {"0", "0.2"}}};
  std::ifstream in(std::string(FJR_SOURCE_ROOT) + "/scenarios/studies_effects.yaml");
  std::ostringstream text;
  text << in.rdbuf();
  std::vector<EpisodeSpec> eps;
  for (const auto& pt : sweep_points(axes))
    eps.push_back(sweep_scenario(text.str(), base.path, axes, pt, Use::run).episode);
  ASSERT_EQ(eps.size(), 6u);
  std::vector<EpisodeOutcome> outs(eps.size());
  std::ostringstream log;
  const auto t0 = std::chrono::steady_clock::now();
  run_sweep_distributed(base, eps, 2, log,
                        [&](std::size_t i, const EpisodeOutcome& o) { outs.at(i) = o; });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t i = 0; i < eps.size(); ++i) {
    const EpisodeOutcome one = run_in_process(eps[i]);
    ASSERT_EQ(outs[i].members.size(), 1u) << log.str();
    EXPECT_EQ(outs[i].members[0].status, one.members[0].status) << outs[i].members[0].reason;
    EXPECT_TRUE(same_bits(outs[i].members[0].J, one.members[0].J))
        << "point " << i << ": " << outs[i].members[0].J << " vs " << one.members[0].J;
    std::printf("point %zu: J %.17g (single in-process run %.17g)\n", i, outs[i].members[0].J,
                one.members[0].J);
  }
  std::printf("6 points on 2 lanes: %.2f s wall\n", wall);
}

}  // namespace
}  // namespace fjr::testing
