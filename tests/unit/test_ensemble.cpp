// Ensembles and seeds: a member's bits depend only on its own spec, never on who shares its
// episode; the same seed gives the same noise bits and another seed other bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "fjr/runtime/runners.hpp"

using namespace fjr;

namespace {
EpisodeSpec noisy_spec(Hold hold) {
  EpisodeSpec s;
  s.hold = hold;
  s.steps = 3000;
  s.disturbances.motor = {0.1, 1'000'000};
  s.disturbances.link = {0.02, 2'000'000};
  s.disturbances.sensor_sigma = {1e-4, 1e-3, 1e-4, 1e-3};
  return s;
}
std::vector<MemberSpec> nine_members() {
  std::vector<MemberSpec> m;
  const Gains g0{3.28, -703.66, 1416.4, 25.2};
  for (int i = 0; i < 9; ++i) {
    MemberSpec ms;
    ms.gains = g0;
    ms.gains[static_cast<std::size_t>(i % 4)] *= 1.0 + 1e-3 * (i - 4);
    ms.seed = 100 + static_cast<std::uint64_t>(i % 3);
    if (i == 5) {  // one member with its own plant truth
      PlantParams p;
      p.k = 29.0;
      ms.plant = p;
    }
    m.push_back(ms);
  }
  return m;
}
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
}  // namespace

TEST(Ensemble, NineMembersGiveTheSameBitsAsNineSingleRuns) {
  for (Hold hold : {Hold::zoh, Hold::affine}) {
    EpisodeSpec ens = noisy_spec(hold);
    ens.members = nine_members();
    std::vector<std::vector<TraceRow>> rows_ens(9);
    const auto out =
        run_in_process(ens, [&](std::uint32_t m, const TraceRow& r) { rows_ens[m].push_back(r); },
                       {0, 1, 2, 3, 4, 5, 6, 7, 8});
    for (std::size_t m = 0; m < 9; ++m) {
      EpisodeSpec one = ens;
      one.members = {ens.members[m]};
      std::vector<TraceRow> rows;
      const auto single =
          run_in_process(one, [&](std::uint32_t, const TraceRow& r) { rows.push_back(r); });
      ASSERT_EQ(single.members[0].status, Status::ok);
      EXPECT_TRUE(same_bits(single.members[0].J, out.members[m].J)) << "member " << m;
      EXPECT_TRUE(same_bits(single.members[0].int_du2, out.members[m].int_du2));
      ASSERT_EQ(rows.size(), rows_ens[m].size());
      for (std::size_t k = 0; k < rows.size(); ++k)
        ASSERT_EQ(std::memcmp(&rows[k], &rows_ens[m][k], sizeof(TraceRow)), 0) << m << " " << k;
    }
  }
}

TEST(Ensemble, DivergedMemberIsMaskedAndOthersGoOn) {
  EpisodeSpec s;
  s.steps = 2000;
  MemberSpec unstable;
  unstable.gains = {3.28, 703.66, -1416.4, -25.2};  // eq. (8) not Hurwitz
  s.members = {MemberSpec{}, unstable, MemberSpec{}};
  const auto out = run_in_process(s);
  EXPECT_EQ(out.members[0].status, Status::ok);
  EXPECT_EQ(out.members[1].status, Status::diverged);
  EXPECT_TRUE(std::isnan(out.members[1].J));
  EXPECT_GT(out.members[1].diverged_step, 0);
  EXPECT_EQ(out.members[2].status, Status::ok);
  EXPECT_TRUE(same_bits(out.members[0].J, out.members[2].J));
}

TEST(Seeds, SameSeedSameBitsOtherSeedOtherBits) {
  EpisodeSpec s = noisy_spec(Hold::zoh);
  s.members[0].seed = 7;
  const double a = run_in_process(s).members[0].J;
  const double b = run_in_process(s).members[0].J;
  s.members[0].seed = 8;
  const double c = run_in_process(s).members[0].J;
  EXPECT_TRUE(same_bits(a, b));
  EXPECT_FALSE(same_bits(a, c));
  EXPECT_NE(a, c);
}

// The continuous mode sees the same torque draws: with noise its J moves away from the
// noiseless J, and stays close to the sampled affine-hold J with the same seed.
TEST(Seeds, ContinuousModeSeesTheSameTorqueDraws) {
  EpisodeSpec s;
  s.disturbances.motor = {0.1, 1'000'000};
  s.members[0].seed = 3;
  s.hold = Hold::affine;
  const double Jc = run_continuous(s).members[0].J;
  const double Ja = run_in_process(s).members[0].J;
  s.members[0].seed = 4;
  const double Jc4 = run_continuous(s).members[0].J;
  EXPECT_LT(std::abs(Jc - Ja) / Jc, 1e-4);
  EXPECT_GT(std::abs(Jc - Jc4) / Jc, 10 * std::abs(Jc - Ja) / Jc);
}
