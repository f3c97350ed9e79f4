// Memory safety under garbage traffic (issue 8, "Memory safety"): a foreign participant floods
// every topic of the lane (and the common status topic) with random samples while 500 short
// episodes run through one set of node processes. The client side is torn down and built again,
// in the launcher's order (the LaneClient before its participant), every 10 episodes: that is
// where a listener used to run into freed memory (heap corruption at thread exit in about one
// run of 17). Every episode must end ok with the in-process bits, and no process may crash.
// Built with -DFJR_SANITIZE=address,undefined this is the sanitizer check of CI (label
// `sanitize`). Own DDS domain: kDomain; every wait is bounded; only our own children are killed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <thread>

#include "../support/dds_runs.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace {

using namespace fjr;
using namespace fjr::testing;
using Clock = std::chrono::steady_clock;

constexpr int kDomain = 145;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Random values for the garbage: mostly ordinary numbers, sometimes NaN, ±inf or huge.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  std::uint64_t u64() { return rng_(); }
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(rng_() % n); }
  double number() {
    switch (below(8)) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return below(2) ? std::numeric_limits<double>::infinity()
                        : -std::numeric_limits<double>::infinity();
      case 2:
        return (below(2) ? 1 : -1) * 1e308;
      default:
        return std::uniform_real_distribution<double>(-10.0, 10.0)(rng_);
    }
  }
  template <std::size_t N>
  void fill(std::array<double, N>& a) {
    for (double& v : a) v = number();
  }
  // A header that never names this run (random nonce); lane 0 half of the time, so that the
  // lane's own readers see and reject it. `lane_any`: false keeps it off lane 0 (episode specs,
  // controls and lane status: claiming a free lane is issue 8's ownership, not this test's).
  wire::MsgHeader header(bool lane_any) {
    wire::MsgHeader h;
    h.version(below(2) ? kWireProtocolVersion : static_cast<std::uint16_t>(u64()));
    h.source_role(static_cast<std::uint8_t>(below(6)));
    h.lane(lane_any && below(2) ? 0u : 1000u + below(1000));
    h.run_nonce(u64());
    h.episode(below(4));
    h.step(static_cast<std::int64_t>(below(400)) - 5);
    h.source_time_ns(static_cast<std::int64_t>(u64() >> 1));
    return h;
  }

 private:
  std::mt19937_64 rng_;
};

// The flood: one sample of every type in turn, about 2000 samples per second.
class Garbage {
 public:
  Garbage(const Scenario& s) : p_(dds_options_of(s), "fjr-test-garbage", true) {
    const std::string part = lane_partition(0);
    spec_.emplace(p_, topics::spec, part, TopicClass::control);
    ctl_.emplace(p_, topics::control, part, TopicClass::control);
    // The shared topics are split per writer role (topics.hpp): one writer on each.
    for (std::size_t r = 0; r < 3; ++r)
      ack_[r].emplace(p_, topics::ack_of(topics::kNodeRoles[r]), part, TopicClass::control);
    state_.emplace(p_, topics::state, part, TopicClass::step);
    cmd_.emplace(p_, topics::command, part, TopicClass::step);
    ref_.emplace(p_, topics::reference, part, TopicClass::stream);
    result_[0].emplace(p_, topics::result_plant, part, TopicClass::control);
    result_[1].emplace(p_, topics::result_controller, part, TopicClass::control);
    trace_.emplace(p_, topics::trace, part, TopicClass::stream);
    for (std::size_t r = 0; r < 3; ++r)
      status_[r].emplace(p_, topics::status_of(topics::kNodeRoles[r]), kStatusPartition,
                         TopicClass::status);
    p_.enable();
    thread_ = std::thread([this] { loop(); });
  }
  ~Garbage() {
    stop_ = true;
    thread_.join();
    p_.close();
  }
  std::uint64_t sent() const { return sent_.load(); }

 private:
  void loop() {
    Noise n(0x9e3779b97f4a7c15ULL);
    const auto t0 = Clock::now();
    while (!stop_ && since(t0) < 900.0) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      switch (n.below(9)) {
        case 0: {
          wire::EpisodeSpec w;
          w.header(n.header(false));
          w.h_ns(static_cast<std::int64_t>(n.u64()));
          w.steps(static_cast<std::int64_t>(n.u64()));
          w.nodes(n.below(100));
          w.members().resize(n.below(65));
          spec_->write(w);
          break;
        }
        case 1: {
          wire::Control w;
          w.header(n.header(false));
          w.kind(static_cast<std::uint8_t>(n.below(256)));
          w.reason(std::string(n.below(200), 'x'));
          ctl_->write(w);
          break;
        }
        case 2: {
          wire::Ack w;
          w.header(n.header(true));
          w.kind(static_cast<std::uint8_t>(n.below(8)));
          w.code(static_cast<std::int64_t>(n.u64()));
          ack_[(w.header().source_role() + 2) % 3]->write(w);  // plant 1 -> [0] ...
          break;
        }
        case 3: {
          wire::PlantState w;
          w.header(n.header(true));
          w.members().resize(n.below(65));
          for (auto& m : w.members()) {
            m.status(static_cast<std::uint8_t>(n.below(256)));
            n.fill(m.x());
            n.fill(m.y());
            m.nodes().resize(n.below(33));
            for (double& v : m.nodes()) v = n.number();
          }
          state_->write(w);
          break;
        }
        case 4: {
          wire::ControlCommand w;
          w.header(n.header(true));
          w.members().resize(n.below(65));
          for (auto& m : w.members()) {
            m.u(n.number());
            n.fill(m.K());
            m.g(n.number());
            n.fill(m.x_ref());
          }
          cmd_->write(w);
          break;
        }
        case 5: {
          wire::ReferenceSample w;
          w.header(n.header(true));
          w.steps().resize(n.below(33));
          for (auto& st : w.steps()) {
            st.step(static_cast<std::int64_t>(n.below(400)) - 5);
            n.fill(st.at_step());
            st.nodes().resize(n.below(49));
            for (double& v : st.nodes()) v = n.number();
          }
          ref_->write(w);
          break;
        }
        case 6: {
          wire::EpisodeResult w;
          w.header(n.header(true));
          w.members().resize(n.below(65));
          for (auto& m : w.members()) m.J(n.number());
          w.trace_chunks(n.below(100000));
          result_[w.header().source_role() == wire::ROLE_CONTROLLER ? 1 : 0]->write(w);
          break;
        }
        case 7: {
          wire::TraceChunk w;
          w.header(n.header(true));
          w.member(n.below(70));
          w.chunk_index(n.below(1000));
          w.rows().resize(n.below(257));
          trace_->write(w);
          break;
        }
        case 8: {
          wire::LaneStatus w;
          w.header(n.header(false));
          w.state(static_cast<std::uint8_t>(n.below(256)));
          w.pid(static_cast<std::int32_t>(n.u64()));
          w.host(std::string(n.below(64), 'h'));
          status_[(w.header().source_role() + 2) % 3]->write(w);
          break;
        }
      }
      ++sent_;
    }
  }

  Participant p_;
  std::optional<Writer<wire::EpisodeSpecPubSubType>> spec_;
  std::optional<Writer<wire::ControlPubSubType>> ctl_;
  std::optional<Writer<wire::AckPubSubType>> ack_[3];
  std::optional<Writer<wire::PlantStatePubSubType>> state_;
  std::optional<Writer<wire::ControlCommandPubSubType>> cmd_;
  std::optional<Writer<wire::ReferenceSamplePubSubType>> ref_;
  std::optional<Writer<wire::EpisodeResultPubSubType>> result_[2];
  std::optional<Writer<wire::TraceChunkPubSubType>> trace_;
  std::optional<Writer<wire::LaneStatusPubSubType>> status_[3];
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> sent_{0};
  std::thread thread_;
};

TEST(Garbage, FiveHundredEpisodesUnderGarbageOnEveryTopicWithoutACrash) {
  constexpr int kEpisodes = 500, kReconnectEvery = 10;
  Scenario s = paper(kDomain);
  s.episode.steps = 20;
  const RunResult want = in_process(s.episode);
  const DdsOptions dds = dds_options_of(s);

  // The lane's nodes, children of this test (killed by pid at the end if still there).
  std::vector<std::string> args = {"--lane", "0"};
  for (auto& f : node_flags(dds, false)) args.push_back(f);
  pid_t pgid = 0;
  std::vector<Child> children = start_lane_nodes({"plant", "reference", "controller"}, args, pgid);
  Garbage garbage(s);

  ClientRunOptions o;
  o.trace_members = {0};
  o.trace_every = 1;
  o.check = fail_when_a_child_exits(children);

  const auto t0 = Clock::now();
  int bad = 0, clients = 0;
  std::unique_ptr<Participant> p;
  std::unique_ptr<LaneClient> client;
  for (int e = 1; e <= kEpisodes && bad <= 5; ++e) {
    if (!client) {
      p = std::make_unique<Participant>(dds, "fjr-test-garbage-client", true);
      client = std::make_unique<LaneClient>(*p, 0);
      p->enable();
      ++clients;
    }
    Trace trace;
    RunResult got;
    got.out = client->run(
        s.episode, [&](std::uint32_t m, const TraceRow& r) { trace[m].push_back(r); }, o);
    got.trace = trace;
    if (got.out.members.size() != 1 || got.out.members[0].status != Status::ok ||
        !same_bits(got.out.members[0].J, want.out.members[0].J)) {
      ++bad;
      ADD_FAILURE() << "episode " << e << ": "
                    << (got.out.members.empty()
                            ? std::string("no member")
                            : std::string(to_string(got.out.members[0].status)) + " " +
                                  got.out.members[0].reason);
    } else if (e % 50 == 0) {
      expect_identical(want, got);
    }
    if (e % kReconnectEvery == 0) {
      // The launcher's order: the client (and its readers' listeners) first, then the
      // participant, with the garbage still arriving.
      client.reset();
      p.reset();
    }
    if (e % 100 == 0)
      std::printf("GARBAGE episode %d after %.1f s, %llu garbage samples sent\n", e, since(t0),
                  static_cast<unsigned long long>(garbage.sent()));
    ASSERT_LT(since(t0), 540.0) << "too slow: episode " << e;
  }
  client.reset();
  p.reset();
  poll_children(children);
  for (const auto& c : children) EXPECT_FALSE(c.exited) << describe_exit(c);
  EXPECT_EQ(bad, 0);
  EXPECT_GT(garbage.sent(), 1000u) << "the flood did not run";
  std::printf("GARBAGE %d episodes, %d client participants, %llu garbage samples in %.1f s\n",
              kEpisodes, clients, static_cast<unsigned long long>(garbage.sent()), since(t0));
  // Ask the nodes to stop (a fresh client: the last one is gone), then stop what is left.
  {
    Participant q(dds, "fjr-test-garbage-stop", true);
    LaneClient stopper(q, 0);
    q.enable();
    // Only the owner is obeyed: claim the free nodes, then stop them.
    EXPECT_TRUE(stopper.claim().ok());
    stopper.shutdown_lane();
    wait_all(children, 3.0);
    q.close();
  }
  stop_children(children, pgid, 0.0);
  // A crash (or a sanitizer report, exit code 1) of a node; SIGTERM/SIGKILL are ours (a node
  // that SIGTERM stops exits cleanly with 128 + SIGTERM).
  for (const auto& c : children) {
    const bool crashed =
        WIFSIGNALED(c.status) && WTERMSIG(c.status) != SIGTERM && WTERMSIG(c.status) != SIGKILL;
    const bool failed =
        WIFEXITED(c.status) && WEXITSTATUS(c.status) != 0 && WEXITSTATUS(c.status) != 128 + SIGTERM;
    EXPECT_FALSE(crashed || failed) << describe_exit(c);
  }
}

}  // namespace
