// The paper reproduced: continuous mode against tests/data/paper_values.json, and the
// sampled-data loop converging to it.
#include <gtest/gtest.h>

#include <cstdio>

#include "../support/paper_values.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/runtime/runners.hpp"

using namespace fjr;

namespace {
Scenario paper(const std::string& file) {
  return load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/" + file);
}
double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}

// Tolerances about ten times what is achieved (R = 10: J 5.7e-10, J_e 2.4e-10, int_du2 6.8e-10
// relative, u0 exact, tube times 7.7e-7 s; R = 0.1 alike or better), against the independent
// reference values; then the values the paper prints, to their last printed digit.
void expect_matches_reference(const Scenario& s, const std::string& key) {
  const auto& ref = fjr::testing::paper_values()["at_paper_gains"][key];
  const auto out = run_continuous(s.episode, s.continuous);
  ASSERT_EQ(out.members.size(), 1u);
  const MemberResult& r = out.members[0];
  ASSERT_EQ(r.status, Status::ok);
  std::printf("%s: J %.3e, J_e %.3e, int_du2 %.3e relative to the reference\n", key.c_str(),
              rel(r.J, ref["J"].get<double>()), rel(r.J_e, ref["J_e"].get<double>()),
              rel(r.int_du2, ref["int_du2"].get<double>()));
  EXPECT_LT(rel(r.J, ref["J"].get<double>()), 6e-9) << r.J;
  EXPECT_LT(rel(r.J_e, ref["J_e"].get<double>()), 3e-9) << r.J_e;
  EXPECT_LT(rel(r.int_du2, ref["int_du2"].get<double>()), 7e-9) << r.int_du2;
  EXPECT_NEAR(r.u0, ref["u0"].get<double>(), 1e-12);
  const char* names[4] = {"e1", "e2", "e3", "e4"};
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(r.tube_s[i], ref["tube_s"][names[i]].get<double>(), 1e-5) << names[i];
  // The paper's own figures (two decimals): u(0) and ||u - u_ss||^2.
  const auto& printed = fjr::testing::paper_values()["paper_reported"][key];
  EXPECT_NEAR(r.u0, printed["u0"].get<double>(), 0.01);
  EXPECT_NEAR(r.int_du2, printed["int_du2"].get<double>(), 0.01);
}
}  // namespace

TEST(Paper, ContinuousReproducesR10) {
  expect_matches_reference(paper("paper_r10.yaml"), "R10");
}
TEST(Paper, ContinuousReproducesR01) {
  expect_matches_reference(paper("paper_r0.1.yaml"), "R0.1");
}

// The equation of motion printed before the state equation (nu2 = -Mgl/I) gives another
// int (u-u_ss)^2; e(t) and u(0) do not depend on the sign.
TEST(Paper, NegativeGravitySignChangesOnlyTheInputCost) {
  Scenario s = paper("paper_r10.yaml");
  s.episode.plant.gravity_sign = s.episode.model.gravity_sign = -1.0;
  const auto& ref = fjr::testing::paper_values()["at_paper_gains"]["R10_nu2_negative"];
  const auto r = run_continuous(s.episode, s.continuous).members[0];
  // Achieved: J 6.0e-10, int_du2 8.8e-10, J_e 1.3e-10 relative; asserted about ten times that.
  EXPECT_LT(rel(r.J, ref["J"].get<double>()), 6e-9);
  EXPECT_LT(rel(r.int_du2, ref["int_du2"].get<double>()), 9e-9);
  EXPECT_LT(rel(r.J_e, ref["J_e"].get<double>()), 2e-9);
}

namespace {
double sampled_J(Scenario s, std::int64_t h_ns, Hold hold, int nodes) {
  const std::int64_t T_ns = s.episode.steps * s.episode.h_ns;
  s.episode.h_ns = h_ns;
  s.episode.steps = T_ns / h_ns;
  s.episode.hold = hold;
  s.episode.nodes = nodes;
  const auto r = run_in_process(s.episode).members[0];
  return r.status == Status::ok ? r.J : std::nan("");
}
}  // namespace

// The affine hold: within 1e-5 of the continuous J at h = 1 ms and 2e-4 at 10 ms (its own
// dynamics error at 10 ms is about 9e-5).
TEST(Sampled, AffineHoldApproachesContinuousJ) {
  const Scenario s = paper("paper_r10.yaml");
  const double Jc = run_continuous(s.episode, s.continuous).members[0].J;
  const double J1 = sampled_J(s, 1'000'000, Hold::affine, 2);
  const double J10 = sampled_J(s, 10'000'000, Hold::affine, 6);
  std::printf("J continuous %.10f, affine 1 ms %.10f (%.2e), 10 ms %.10f (%.2e)\n", Jc, J1,
              rel(J1, Jc), J10, rel(J10, Jc));
  EXPECT_LT(rel(J1, Jc), 1e-5);
  EXPECT_LT(rel(J10, Jc), 2e-4);
}

// The zero-order hold converges to the continuous J as h shrinks: the error changes sign near
// h = 0.3 ms (a second-order term dominates at large h) and is first order below.
TEST(Sampled, ZeroOrderHoldConvergesAsStepShrinks) {
  const Scenario s = paper("paper_r10.yaml");
  const double Jc = run_continuous(s.episode, s.continuous).members[0].J;
  const double d2 = sampled_J(s, 2'000'000, Hold::zoh, 2) - Jc;
  const double d1 = sampled_J(s, 1'000'000, Hold::zoh, 2) - Jc;
  const double d01 = sampled_J(s, 100'000, Hold::zoh, 2) - Jc;
  const double d005 = sampled_J(s, 50'000, Hold::zoh, 2) - Jc;
  std::printf("J_zoh - J_c: 2 ms %+.3e, 1 ms %+.3e, 0.1 ms %+.3e, 0.05 ms %+.3e\n", d2, d1, d01,
              d005);
  EXPECT_LT(std::abs(d1), std::abs(d2));
  EXPECT_LT(std::abs(d01), std::abs(d1));
  EXPECT_LT(std::abs(d005), std::abs(d01));
  EXPECT_NEAR(d01 / d005, 2.0, 0.5);   // first order in h
  EXPECT_LT(std::abs(d1) / Jc, 5e-4);  // about 3e-4 relative at 1 ms (docs/architecture.md)
  // at 5 ms the zero-order hold loses stability at the paper's gains
  EXPECT_TRUE(std::isnan(sampled_J(s, 5'000'000, Hold::zoh, 2)));
}
