#pragma once
// Shared helpers of the DDS integration tests: run a scenario in-process or distributed and
// keep the outcome with the whole trace, compare doubles bit for bit.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr::testing {

using Trace = std::map<std::uint32_t, std::vector<TraceRow>>;

// A ClientRunOptions::check that ends the episode (peer_lost, naming the node) as soon as one
// of `children` (the lane's nodes, started by the test) has exited.
inline std::function<std::string(Status&)> fail_when_a_child_exits(std::vector<Child>& children) {
  return [&children](Status& s) -> std::string {
    poll_children(children);
    for (const auto& c : children)
      if (c.exited) {
        s = Status::peer_lost;
        return describe_exit(c) + " during the episode";
      }
    return "";
  };
}

// The node programs fjr-<role> of lane 0 with `args`, children of the test in one process group
// (pgid: 0 makes the first child's the group; it is set to that group).
inline std::vector<Child> start_lane_nodes(const std::vector<std::string>& roles,
                                           const std::vector<std::string>& args, pid_t& pgid) {
  std::vector<Child> cs;
  for (const auto& role : roles) {
    Child c;
    c.node = role;
    c.lane = 0;
    c.pid = spawn_child(find_node("fjr-" + role), args, pgid);
    if (pgid == 0) pgid = c.pid;
    cs.push_back(c);
  }
  return cs;
}

// scenarios/paper_r10.yaml on its own DDS domain.
inline Scenario paper(int domain) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  s.dds.domain_id = domain;
  return s;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
inline bool same_bits(const Vec4& a, const Vec4& b) {
  return std::memcmp(a.data(), b.data(), sizeof a) == 0;
}

struct RunResult {
  EpisodeOutcome out;
  Trace trace;
  LaunchStats stats;
  double wall_s = 0;
};

inline std::vector<std::uint32_t> all_members(const EpisodeSpec& e) {
  std::vector<std::uint32_t> m;
  for (std::uint32_t i = 0; i < e.members.size(); ++i) m.push_back(i);
  return m;
}

inline RunResult in_process(const EpisodeSpec& e) {
  RunResult r;
  r.out = run_in_process(
      e, [&](std::uint32_t m, const TraceRow& row) { r.trace[m].push_back(row); }, all_members(e),
      1);
  return r;
}
inline RunResult in_process(const Scenario& s) {
  return in_process(s.episode);
}

inline RunResult distributed(const Scenario& s, LaunchOptions opt = {}) {
  RunResult r;
  std::ostringstream progress;
  const auto t0 = std::chrono::steady_clock::now();
  r.out = run_distributed(
      s, [&](std::uint32_t m, const TraceRow& row) { r.trace[m].push_back(row); },
      all_members(s.episode), 1, progress, opt, &r.stats);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// Status, J, every metric and the trace of member ma of a and mb of b, bit for bit.
inline void expect_member_identical(const RunResult& a, const RunResult& b, std::uint32_t ma,
                                    std::uint32_t mb, bool with_trace = true) {
  ASSERT_LT(ma, a.out.members.size());
  ASSERT_LT(mb, b.out.members.size());
  const auto& x = a.out.members[ma];
  const auto& y = b.out.members[mb];
  EXPECT_EQ(x.status, y.status) << "member " << ma << ": " << x.reason << " | " << y.reason;
  EXPECT_TRUE(same_bits(x.J, y.J)) << x.J << " vs " << y.J;
  EXPECT_TRUE(same_bits(x.J_e, y.J_e));
  EXPECT_TRUE(same_bits(x.int_du2, y.int_du2));
  EXPECT_TRUE(same_bits(x.u0, y.u0));
  EXPECT_TRUE(same_bits(x.tube_s, y.tube_s));
  EXPECT_TRUE(same_bits(x.max_e_after, y.max_e_after));
  EXPECT_EQ(x.diverged_step, y.diverged_step);
  if (!with_trace) return;
  ASSERT_TRUE(a.trace.count(ma) && b.trace.count(mb));
  const auto& ta = a.trace.at(ma);
  const auto& tb = b.trace.at(mb);
  ASSERT_EQ(ta.size(), tb.size());
  ASSERT_GT(ta.size(), 0u);
  std::size_t bad = 0;
  for (std::size_t k = 0; k < ta.size(); ++k) {
    const TraceRow& p = ta[k];
    const TraceRow& q = tb[k];
    const bool same = p.step == q.step && same_bits(p.t, q.t) && same_bits(p.x, q.x) &&
                      same_bits(p.xd, q.xd) && same_bits(p.e, q.e) && same_bits(p.u, q.u) &&
                      same_bits(p.uss, q.uss);
    if (!same && bad++ < 3) ADD_FAILURE() << "trace row " << k << " differs";
  }
  EXPECT_EQ(bad, 0u);
}

inline void expect_identical(const RunResult& a, const RunResult& b) {
  ASSERT_EQ(a.out.members.size(), b.out.members.size());
  for (std::uint32_t m = 0; m < a.out.members.size(); ++m) expect_member_identical(a, b, m, m);
}

inline bool process_exists(pid_t p) {
  return kill(p, 0) == 0 || errno != ESRCH;
}

inline std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> out;
  std::ifstream f("/proc/" + std::to_string(parent) + "/task/" + std::to_string(parent) +
                  "/children");
  pid_t p;
  while (f >> p) out.push_back(p);
  return out;
}

}  // namespace fjr::testing
