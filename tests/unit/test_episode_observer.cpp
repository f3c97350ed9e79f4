// The episode observer: J = J_e + R int (u - u_ss)^2 (eq. 9), tube times, u(0), member
// statuses and trace rows, from the samples the runners feed it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fjr/controller/controller_role.hpp"
#include "fjr/core/hold.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/reference/reference.hpp"
#include "fjr/runtime/episode_observer.hpp"
#include "fjr/runtime/runners.hpp"

using namespace fjr;

namespace {

EpisodeSpec spec_of(std::size_t members, Hold hold = Hold::zoh) {
  EpisodeSpec s;
  s.steps = 10;
  s.hold = hold;
  s.members.assign(members, MemberSpec{});
  return s;
}

// PlantState(k) of B members, all at state x (nodes too), measured exactly.
PlantStateData state_at(std::int64_t k, std::size_t B, const Vec4& x) {
  PlantStateData s;
  s.step = k;
  s.members.resize(B);
  for (auto& m : s.members) {
    m.x = x;
    m.y = x;
    m.nodes.fill(x);
  }
  return s;
}

CommandData command(std::int64_t k, std::size_t B, double u) {
  CommandData c;
  c.step = k;
  c.members.resize(B);
  for (auto& m : c.members) m.u = u;
  return c;
}

Vec4 error_of(const EpisodeSpec& s, const Vec4& x, const RefPoint& d) {
  const auto L = law(Nu::of(s.model), s.members[0].gains, x, d);
  return {L.e1, L.e2, L.e3, L.e4};
}

}  // namespace

// |e1| goes from 3 r to 0 within one step: the tube time is the linear crossing, 2/3 of h.
TEST(EpisodeObserver, TubeTimeIsTheInterpolatedCrossingOfTheRadius) {
  const EpisodeSpec s = spec_of(1);
  EpisodeObserver o(s);
  const RefPoint d{};
  o.at_instant(0, 0, {}, d, {3 * s.tube_radius, 0.5 * s.tube_radius, 0, 0}, 0.0);
  o.at_instant(0, 1, {}, d, {0.0, 0.0, 0, 0}, 0.0);
  o.at_instant(0, 2, {}, d, {0.0, 0.0, 0, 0}, 0.0);
  const MemberResult r = o.results()[0];
  EXPECT_NEAR(r.tube_s[0], 2.0 / 3.0 * s.h(), 1e-15);
  EXPECT_EQ(r.tube_s[1], 0.0);  // never outside the tube
}

// max |e_i| counts only instants at or after the settle time.
TEST(EpisodeObserver, MaxErrorAfterSettleIgnoresEarlierInstants) {
  EpisodeSpec s = spec_of(1);
  s.settle_ns = 2 * s.h_ns;
  EpisodeObserver o(s);
  const RefPoint d{};
  o.at_instant(0, 1, {}, d, {5.0, 0, 0, 0}, 0.0);
  o.at_instant(0, 2, {}, d, {-0.25, 0, 0, 0}, 0.0);
  o.at_instant(0, 3, {}, d, {0.125, 0, 0, 0}, 0.0);
  EXPECT_EQ(o.results()[0].max_e_after[0], 0.25);
}

TEST(EpisodeObserver, U0IsTheInputAtStepZero) {
  EpisodeObserver o(spec_of(1));
  o.at_instant(0, 0, {}, {}, {}, 1.5);
  o.at_instant(0, 1, {}, {}, {}, 2.5);
  EXPECT_EQ(o.results()[0].u0, 1.5);
}

// The continuous runner's integrals: J = J_e + R int (u - u_ss)^2.
TEST(EpisodeObserver, ContinuousIntegralsGiveJ) {
  EpisodeSpec s = spec_of(1);
  s.R = 10.0;
  EpisodeObserver o(s);
  o.add_integrals(0, 2.0, 0.5);
  const MemberResult r = o.results()[0];
  EXPECT_EQ(r.J_e, 2.0);
  EXPECT_EQ(r.int_du2, 0.5);
  EXPECT_EQ(r.J, 7.0);
}

// The cost of [t_0, t_1] is the Gauss-Legendre sum at the plant's node states with the input
// of ControlCommand(0)'s hold and the reference nodes of step 0, not ControlCommand(1)'s.
TEST(EpisodeObserver, SampledStepIntegratesTheHoldOfThePreviousCommand) {
  for (Hold hold : {Hold::zoh, Hold::affine}) {
    const EpisodeSpec s = spec_of(1, hold);
    const auto traj = make_trajectory(s.reference);
    const TimeGrid grid(s.h_ns, s.nodes);
    ReferenceData ref0, ref1;
    ref0.at_step = traj->eval(grid.t(0));
    for (int j = 0; j < s.nodes; ++j) ref0.nodes[j] = traj->eval(grid.node_t(0, j));
    ref1.step = 1;
    ref1.at_step = traj->eval(grid.t(1));
    const Vec4 x0{0.01, -0.02, 0.3, 0.1};
    PlantStateData s0 = state_at(0, 1, x0), s1 = state_at(1, 1, x0);
    s1.members[0].nodes[0] = {0.02, 0.01, 0.2, -0.1};
    s1.members[0].nodes[1] = {0.03, 0.02, 0.1, -0.2};
    CommandData c0 = command(0, 1, 1.25), c1 = command(1, 1, 100.0);
    c0.members[0].K = {0.5, 0.25, -0.5, 2.0};
    c0.members[0].g = 3.0;
    c0.members[0].x_ref = x0;
    EpisodeObserver o(s);
    o.on_step(s0, ref0, c0, {error_of(s, x0, ref0.at_step)});
    o.on_step(s1, ref1, c1, {error_of(s, x0, ref1.at_step)});
    const MemberResult r = o.results()[0];

    const Nu nu = Nu::of(s.model);
    double J_e = 0.0, du2 = 0.0;
    for (int j = 0; j < s.nodes; ++j) {
      const Vec4& x = s1.members[0].nodes[j];
      const RefPoint& d = ref0.nodes[j];
      const Vec4 e = error_of(s, x, d);
      const double u = held_input(hold, c0.members[0], grid.t(0), grid.node_t(0, j), x);
      const double w = grid.rule().w[j] * grid.h();
      for (int i = 0; i < 4; ++i) J_e += w * s.Q[i] * e[i] * e[i];
      du2 += w * (u - u_ss(nu, d)) * (u - u_ss(nu, d));
    }
    EXPECT_NEAR(r.J_e, J_e, 1e-12 * J_e) << static_cast<int>(hold);
    EXPECT_NEAR(r.int_du2, du2, 1e-12 * du2) << static_cast<int>(hold);
    EXPECT_NEAR(r.J, J_e + s.R * du2, 1e-12 * r.J) << static_cast<int>(hold);
    EXPECT_EQ(r.u0, 1.25);
  }
}

// The measured error is taken for e(x_k) only when y_k = x_k; otherwise e is the law's at x_k.
TEST(EpisodeObserver, ErrorIsTakenAtTheTrueState) {
  const EpisodeSpec s = spec_of(1);
  ReferenceData ref;
  const Vec4 x{0.2, 0.0, 0.0, 0.0};
  std::vector<TraceRow> rows;
  EpisodeObserver o(s);
  o.set_trace([&](std::uint32_t, const TraceRow& r) { rows.push_back(r); }, {0});
  PlantStateData st = state_at(0, 1, x);
  st.members[0].y = {0.0, 0.0, 0.0, 0.0};  // sensor noise: y != x
  o.on_step(st, ref, command(0, 1, 0.0), {Vec4{9, 9, 9, 9}});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].e, error_of(s, x, ref.at_step));
  st = state_at(1, 1, x);  // y = x: the law's own e at y is used as is
  o.on_step(st, ref, command(1, 1, 0.0), {Vec4{7, 7, 7, 7}});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].e, (Vec4{7, 7, 7, 7}));
}

// A member whose plant reports a failure ends at that step (no cost, u(0) kept); the other
// member's result is what it would be alone.
TEST(EpisodeObserver, AFailedMemberEndsThereAndTheOthersGoOn) {
  const EpisodeSpec two = spec_of(2), one = spec_of(1);
  EpisodeObserver o2(two), o1(one);
  ReferenceData ref;
  for (std::int64_t k = 0; k <= 3; ++k) {
    const Vec4 x{0.01 * static_cast<double>(k + 1), 0.0, 0.0, 0.0};
    ref.step = k;
    PlantStateData st = state_at(k, 2, x);
    if (k == 2) st.members[1].status = Status::diverged;
    const Vec4 e = error_of(two, x, ref.at_step);
    o2.on_step(st, ref, command(k, 2, 0.5 + static_cast<double>(k)), {e, e});
    o1.on_step(state_at(k, 1, x), ref, command(k, 1, 0.5 + static_cast<double>(k)), {e});
  }
  const auto r = o2.results();
  EXPECT_EQ(r[1].status, Status::diverged);
  EXPECT_EQ(r[1].reason, "plant state diverged");
  EXPECT_EQ(r[1].diverged_step, 2);
  EXPECT_TRUE(std::isnan(r[1].J));
  EXPECT_EQ(r[1].u0, 0.5);
  const MemberResult alone = o1.results()[0];
  EXPECT_EQ(r[0].status, Status::ok);
  EXPECT_EQ(r[0].diverged_step, -1);
  EXPECT_EQ(r[0].J, alone.J);
  EXPECT_EQ(r[0].tube_s, alone.tube_s);
}

// A command the law marked failed ends its member at that step.
TEST(EpisodeObserver, AFailedCommandEndsItsMember) {
  const EpisodeSpec s = spec_of(1);
  EpisodeObserver o(s);
  ReferenceData ref;
  CommandData c = command(0, 1, NAN);
  c.members[0].status = Status::diverged;
  o.on_step(state_at(0, 1, {}), ref, c, {Vec4{}});
  const MemberResult r = o.results()[0];
  EXPECT_EQ(r.status, Status::diverged);
  EXPECT_EQ(r.reason, "control law not finite");
  EXPECT_EQ(r.diverged_step, 0);
}

// Trace rows: only the chosen members, only every n-th step, with u_ss of the member's model.
TEST(EpisodeObserver, TraceHasTheChosenMembersEveryNthStep) {
  const EpisodeSpec s = spec_of(3);
  EpisodeObserver o(s);
  std::vector<std::pair<std::uint32_t, TraceRow>> rows;
  o.set_trace([&](std::uint32_t m, const TraceRow& r) { rows.emplace_back(m, r); }, {2}, 3);
  const RefPoint d{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (std::int64_t k = 0; k <= 9; ++k)
    for (std::size_t m = 0; m < 3; ++m)
      o.at_instant(m, k, {1, 2, 3, 4}, d, {}, static_cast<double>(k));
  ASSERT_EQ(rows.size(), 4u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].first, 2u);
    EXPECT_EQ(rows[i].second.step, static_cast<std::int64_t>(3 * i));
    EXPECT_EQ(rows[i].second.u, static_cast<double>(3 * i));
    EXPECT_EQ(rows[i].second.xd, 0.1);
    EXPECT_EQ(rows[i].second.uss, u_ss(Nu::of(s.model), d));
  }
}

// The in-process runner is the three roles' loop with the observer fed after each command:
// the same calls by hand give the same bits (the controller node makes the same calls).
TEST(EpisodeObserver, InProcessRunIsTheObservedLoopOfTheRoles) {
  EpisodeSpec s;
  s.steps = 500;
  s.hold = Hold::affine;
  s.disturbances.sensor_sigma = {1e-3, 1e-2, 1e-3, 1e-2};
  s.members.assign(2, MemberSpec{});
  s.members[1].seed = 5;
  const EpisodeOutcome run = run_in_process(s);

  ReferenceRole reference(s);
  PlantRole plant(s);
  ControllerRole controller(s);
  EpisodeObserver o(s);
  const PlantStateData* state = &plant.initial();
  for (std::int64_t k = 0;; ++k) {
    const ReferenceData ref = reference.sample(k);
    const CommandData& cmd = controller.on_state(*state, ref);
    o.on_step(*state, ref, cmd, controller.errors());
    if (controller.done()) break;
    state = &plant.advance(cmd);
  }
  const auto by_hand = o.results();
  ASSERT_EQ(run.members.size(), 2u);
  for (std::size_t m = 0; m < 2; ++m) {
    EXPECT_EQ(run.members[m].status, Status::ok);
    EXPECT_EQ(run.members[m].J, by_hand[m].J) << m;
    EXPECT_EQ(run.members[m].u0, by_hand[m].u0) << m;
    EXPECT_EQ(run.members[m].tube_s, by_hand[m].tube_s) << m;
  }
  EXPECT_NE(run.members[0].J, run.members[1].J);  // the sensor noise differs by seed
}
