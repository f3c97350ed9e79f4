// Reliability under faults (issue 5): packet loss, hostile and malformed messages, diverging
// members, /dev/shm leftovers of killed processes, killed nodes, and a soak of 500 episodes
// through one set of node processes. Each case is its own ctest test (gtest discovery)
// with its own DDS domain id (kDomainBase + n, 120..139) and a TIMEOUT; every wait is bounded;
// only processes this test started are ever killed, by pid.
#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "../support/dds_runs.hpp"
#include "fjr/config/scenario.hpp"
#include "fjr/controller/backstepping.hpp"
#include "fjr/core/version.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/shm_cleanup.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/plant/plant.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/runtime/runners.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace {

using namespace fjr;
namespace fs = std::filesystem;

constexpr int kDomainBase = 120;

using namespace fjr::testing;

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// /proc figures of a process.
long vm_rss_kb(pid_t p) {
  std::ifstream f("/proc/" + std::to_string(p) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}
int count_dir(const std::string& d) {
  int n = 0;
  if (DIR* dir = opendir(d.c_str())) {
    while (dirent* e = readdir(dir))
      if (e->d_name[0] != '.') ++n;
    closedir(dir);
  } else {
    return -1;
  }
  return n;
}
int threads_of(pid_t p) {
  return count_dir("/proc/" + std::to_string(p) + "/task");
}
int fds_of(pid_t p) {
  return count_dir("/proc/" + std::to_string(p) + "/fd");
}

std::vector<std::string> fastdds_files(const std::string& dir = "/dev/shm") {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (is_fastdds_shm_name(e.path().filename().string()))
      out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

// One lane whose three nodes are child processes of this test, driven through a LaneClient
// on a participant of the test process (so that the test knows the run nonce and can watch
// the nodes' /proc figures across episodes).
class ManualLane {
 public:
  ManualLane(const Scenario& s, std::uint32_t lane = 0) : s_(s), lane_(lane) {
    const DdsOptions dds = dds_options_of(s);
    std::vector<std::string> args = {"--lane", std::to_string(lane)};
    for (auto& f : node_flags(dds, false)) args.push_back(f);
    for (const char* n : {"plant", "reference", "controller"}) {
      Child c;
      c.node = n;
      c.lane = lane;
      c.pid = spawn_child(find_node(std::string("fjr-") + n), args, pgid_);
      if (pgid_ == 0) pgid_ = c.pid;
      children_.push_back(c);
    }
    p_ = std::make_unique<Participant>(dds, "fjr-test-client", true);
    client_ = std::make_unique<LaneClient>(*p_, lane);
    p_->enable();
  }
  ~ManualLane() {
    if (client_) client_->shutdown_lane();
    wait_all(children_, 3.0);
    if (p_) p_->close();  // entities first, then the listeners they use
    client_.reset();
    p_.reset();
    stop_children(children_, pgid_, 0.0);
  }
  EpisodeOutcome run(const EpisodeSpec& e, Trace* trace, ClientRunStats* st = nullptr) {
    ClientRunOptions o;
    o.timeouts.ready_s = 10.0;
    o.timeouts.step_s = 3.0;
    o.trace_members = all_members(e);
    o.trace_every = trace ? 1 : 0;
    o.check = fail_when_a_child_exits(children_);
    TraceSink sink;
    if (trace) sink = [trace](std::uint32_t m, const TraceRow& r) { (*trace)[m].push_back(r); };
    return client_->run(e, sink, o, st);
  }
  pid_t pid(const std::string& node) const {
    for (const auto& c : children_)
      if (c.node == node) return c.pid;
    return -1;
  }
  const std::vector<Child>& children() const { return children_; }
  std::uint64_t nonce() const { return client_->nonce(); }

 private:
  Scenario s_;
  std::uint32_t lane_;
  pid_t pgid_ = 0;
  std::vector<Child> children_;
  std::unique_ptr<Participant> p_;
  std::unique_ptr<LaneClient> client_;
};

// =========================================================================== 1. packet loss

struct LossCase {
  int percent;
  int domain;
};
class PacketLoss : public ::testing::TestWithParam<LossCase> {};

// The paper's R=10 episode over UDP only (no SHM, no data-sharing) through Fast DDS's test
// transport dropping the given percentage of DATA messages in every participant (nodes and
// launcher): J and the whole trace bit-identical to the lossless in-process run.
TEST_P(PacketLoss, R10BitIdenticalToInProcess) {
  const LossCase c = GetParam();
  Scenario s = paper(kDomainBase + c.domain);
  s.dds.transport = "udp";
  s.dds.data_sharing = false;
  s.dds.drop_data_percent = c.percent;
  s.dds.ready_timeout_s = 20.0;  // discovery data is dropped too
  const RunResult a = in_process(s.episode);
  const RunResult b = distributed(s);
  const double per_step_us =
      b.stats.steps_done > 0 ? b.stats.loop_wall_s * 1e6 / static_cast<double>(b.stats.steps_done)
                             : 0;
  std::printf(
      "LOSS %d %%: %s, J %.17g (in-process %.17g); steps %lld, loop %.3f s, step time %.1f us; "
      "ready %.3f s; controller resends %llu, stale %llu, duplicates %llu; wall %.2f s\n",
      c.percent, to_string(b.out.members[0].status), b.out.members[0].J, a.out.members[0].J,
      static_cast<long long>(b.stats.steps_done), b.stats.loop_wall_s, per_step_us, b.stats.ready_s,
      static_cast<unsigned long long>(b.stats.controller_resends),
      static_cast<unsigned long long>(b.stats.controller_stale),
      static_cast<unsigned long long>(b.stats.controller_duplicates), b.wall_s);
  ASSERT_EQ(b.out.members[0].status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  if (c.percent > 0) {
    EXPECT_GT(b.stats.controller_resends, 0u) << "nothing was lost?";
  }
}

INSTANTIATE_TEST_SUITE_P(Loss, PacketLoss,
                         ::testing::Values(LossCase{0, 0}, LossCase{10, 1}, LossCase{30, 2}),
                         [](const auto& i) { return "p" + std::to_string(i.param.percent); });

// The option is checked: out of range is an input error before any process starts.
TEST(PacketLossOption, OutOfRangeIsInputError) {
  Scenario s = paper(kDomainBase + 3);
  s.dds.drop_data_percent = 150;
  std::ostringstream progress;
  EXPECT_THROW(run_distributed(s, {}, {}, 0, progress), InputError);
  s.dds.drop_data_percent = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(run_distributed(s, {}, {}, 0, progress), InputError);
}

// The controller's resends in its EpisodeResult are that episode's (issue 22, item 9): the
// counter was the node's lifetime's, so every episode through the same nodes also reported the
// resends of the ones before. A long lossy episode, then a short one through the same three
// processes: the short one has fewer (it had as many as the long one, and more, before).
TEST(PacketLossCounters, ControllerResendsArePerEpisode) {
  Scenario s = paper(kDomainBase + 12);
  s.dds.transport = "udp";
  s.dds.data_sharing = false;
  s.dds.drop_data_percent = 10;
  ManualLane lane(s);
  EpisodeSpec longer = s.episode, shorter = s.episode;
  longer.steps = 3000;
  shorter.steps = 100;
  ClientRunStats a, b;
  const EpisodeOutcome ra = lane.run(longer, nullptr, &a);
  ASSERT_EQ(ra.members[0].status, Status::ok) << ra.members[0].reason;
  const EpisodeOutcome rb = lane.run(shorter, nullptr, &b);
  ASSERT_EQ(rb.members[0].status, Status::ok) << rb.members[0].reason;
  const std::uint64_t n_long = a.controller_counters.resends();
  const std::uint64_t n_short = b.controller_counters.resends();
  std::printf("controller resends: %llu in 3000 steps, then %llu in 100 steps\n",
              static_cast<unsigned long long>(n_long), static_cast<unsigned long long>(n_short));
  ASSERT_GT(n_long, 30u) << "10 % of DATA dropped over 3000 steps and hardly a resend?";
  EXPECT_LT(n_short, n_long) << "the second episode's count includes the first one's";
}

// =========================================================================== 2. hostile input

// The plant never integrates a non-finite input: the member is masked (rejected), its state
// stays what it was, the other members go on.
TEST(Hostile, PlantNeverIntegratesNonFiniteInput) {
  Scenario s = paper(kDomainBase + 4);
  s.episode.members.push_back(s.episode.members[0]);
  s.episode.members.push_back(s.episode.members[0]);
  PlantRole plant(s.episode);
  const PlantStateData x0 = plant.initial();
  CommandData c;
  c.step = 0;
  c.members.resize(3);
  for (auto& m : c.members) m.u = 0.5;
  c.members[0].u = std::numeric_limits<double>::quiet_NaN();
  c.members[1].K[2] = std::numeric_limits<double>::infinity();
  const PlantStateData x1 = plant.advance(c);
  EXPECT_EQ(x1.members[0].status, Status::rejected);
  EXPECT_EQ(x1.members[1].status, Status::rejected);
  EXPECT_EQ(x1.members[2].status, Status::ok);
  EXPECT_TRUE(same_bits(x1.members[0].x, x0.members[0].x));
  EXPECT_TRUE(same_bits(x1.members[1].x, x0.members[1].x));
  EXPECT_FALSE(same_bits(x1.members[2].x, x0.members[2].x));
  for (const auto& m : x1.members)
    for (double v : m.x) EXPECT_TRUE(std::isfinite(v));
}

// A forged ControlCommand during a real-time episode (issue 22, item 9): Node::on_forged calls
// on_abort(), so the plant's paced thread stops with the episode it drops. Without that call
// the thread went on publishing PlantState at h / rtf until T, for an episode that nobody runs
// any more. The ControlCommand is forged as fjr-forger --mode command does: the header of a
// PlantState of the plant, from a participant that is not the lane's controller.
TEST(Hostile, ForgedCommandStopsThePacedPlantThread) {
  Scenario s = paper(kDomainBase + 13);
  s.episode.pacing.mode = PacingMode::realtime;  // rtf 1: 7 s of PlantStates at 1 kHz
  // Missed commands are held and the watchdog waits 5 s: the paced thread does not end by
  // itself soon after the controller goes quiet (the default watchdog, 10 steps, would).
  s.episode.pacing.on_miss = OnMiss::hold;
  s.episode.pacing.watchdog_ns = 5'000'000'000;
  ManualLane lane(s);
  Participant foreign(dds_options_of(s), "fjr-test-forger", true);
  const std::string part = lane_partition(0);
  Writer<wire::ControlCommandPubSubType> cmd_w(foreign, topics::command, part, TopicClass::step);
  std::mutex mu;
  bool forged = false;
  std::atomic<bool> counting{false};
  std::atomic<long> late_states{0};
  std::atomic<std::int64_t> last_step{-1};
  Reader<wire::PlantStatePubSubType> watch(
      foreign, topics::state, part, TopicClass::step,
      [&](const wire::PlantState& st, const eprosima::fastdds::dds::SampleInfo&) {
        if (st.header().source_role() != wire::ROLE_PLANT ||
            st.header().run_nonce() != lane.nonce())
          return;
        last_step = st.header().step();
        if (counting) ++late_states;
        std::lock_guard<std::mutex> g(mu);
        if (forged || st.header().step() < 50) return;  // the paced thread is running
        forged = true;
        wire::ControlCommand c;
        auto h = st.header();
        h.source_role(wire::ROLE_CONTROLLER);
        c.header(h);
        c.members().resize(st.members().size());
        for (std::size_t m = 0; m < st.members().size(); ++m) {
          c.members()[m].status(wire::STATUS_OK);
          c.members()[m].u(1000.0);
          c.members()[m].x_ref(st.members()[m].y());
        }
        cmd_w.write(c);
      });
  foreign.enable();
  const auto t0 = Clock::now();
  const EpisodeOutcome out = lane.run(s.episode, nullptr);
  ASSERT_EQ(out.members.size(), 1u);
  ASSERT_EQ(out.members[0].status, Status::rejected) << out.members[0].reason;
  EXPECT_NE(out.members[0].reason.find("forged ControlCommand"), std::string::npos)
      << out.members[0].reason;
  EXPECT_LT(since(t0), 5.0) << "the forged command did not end the episode at once";
  // In-flight samples settle; then the lane is quiet (the nodes wait for the next spec).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  counting = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  counting = false;
  EXPECT_EQ(late_states.load(), 0) << "the paced plant thread went on after the forged command "
                                   << "(last PlantState step " << last_step.load() << ")";
  // The lane still serves: the next (lock-step) episode gives the in-process bits.
  Scenario ls = s;
  ls.episode.pacing.mode = PacingMode::lockstep;
  ls.episode.steps = 500;
  const RunResult ref = in_process(ls.episode);
  RunResult got;
  got.out = lane.run(ls.episode, nullptr);
  ASSERT_EQ(got.out.members[0].status, Status::ok) << got.out.members[0].reason;
  EXPECT_TRUE(same_bits(got.out.members[0].J, ref.out.members[0].J));
}

wire::CounterSet delta(const wire::CounterSet& a, const wire::CounterSet& b) {
  wire::CounterSet d;
  d.received(b.received() - a.received());
  d.accepted(b.accepted() - a.accepted());
  d.foreign(b.foreign() - a.foreign());
  d.stale(b.stale() - a.stale());
  d.duplicate(b.duplicate() - a.duplicate());
  d.nonfinite(b.nonfinite() - a.nonfinite());
  d.bad_version(b.bad_version() - a.bad_version());
  d.malformed(b.malformed() - a.malformed());
  d.resends(b.resends() - a.resends());
  return d;
}

std::string text(const wire::CounterSet& c) {
  std::ostringstream o;
  o << "received " << c.received() << ", accepted " << c.accepted() << ", foreign " << c.foreign()
    << ", stale " << c.stale() << ", duplicate " << c.duplicate() << ", nonfinite " << c.nonfinite()
    << ", bad_version " << c.bad_version() << ", malformed " << c.malformed() << ", resends "
    << c.resends();
  return o.str();
}

// A foreign participant in this process, on the lane's domain and partition (loopback only,
// like every participant), floods the step topics while a distributed episode runs: commands
// and states with another run nonce, another episode id, another lane, another protocol
// version, NaN / Inf payloads, stale and far-future steps, out of order. (A sample of this
// episode's own header from a foreign writer is forged and ends the episode: test_trust.cpp.) The
// episode's J and trace stay bit-identical to in-process, and the nodes count what they rejected.
TEST(Hostile, ForeignAndMalformedSamplesAreRejectedAndCounted) {
  Scenario s = paper(kDomainBase + 5);
  s.episode.steps = 3000;
  const RunResult ref = in_process(s.episode);
  ManualLane lane(s);

  const DdsOptions dopt = dds_options_of(s);
  Participant foreign(dopt, "fjr-test-hostile", true);
  const std::string part = lane_partition(0);
  Writer<wire::ControlCommandPubSubType> cmd_w(foreign, topics::command, part, TopicClass::step);
  Writer<wire::PlantStatePubSubType> state_w(foreign, topics::state, part, TopicClass::step);
  std::mutex mu;
  std::int64_t cur = -1;  // latest genuine PlantState step seen
  EpisodeKey key{};
  std::map<std::uint8_t, wire::CounterSet> status;  // latest node counters by role
  Reader<wire::PlantStatePubSubType> watch(
      foreign, topics::state, part, TopicClass::step,
      [&](const wire::PlantState& st, const eprosima::fastdds::dds::SampleInfo&) {
        if (st.header().source_role() != wire::ROLE_PLANT ||
            st.header().run_nonce() != lane.nonce())
          return;
        std::lock_guard<std::mutex> g(mu);
        key = key_of(st.header());
        cur = std::max(cur, st.header().step());
      });
  auto on_status = [&](const wire::LaneStatus& st, const eprosima::fastdds::dds::SampleInfo&) {
    if (st.header().lane() != 0) return;
    std::lock_guard<std::mutex> g(mu);
    status[st.header().source_role()] = st.counters();
  };
  Reader<wire::LaneStatusPubSubType> plant_status_r(foreign, topics::status_plant, kStatusPartition,
                                                    TopicClass::status, on_status);
  Reader<wire::LaneStatusPubSubType> controller_status_r(
      foreign, topics::status_controller, kStatusPartition, TopicClass::status, on_status);
  struct Close {  // the entities go before the listeners above
    Participant& p;
    ~Close() { p.close(); }
  } close_foreign{foreign};
  foreign.enable();

  // The nodes' counters before the flood.
  const auto t0 = Clock::now();
  auto have_status = [&] {
    std::lock_guard<std::mutex> g(mu);
    return status.count(wire::ROLE_PLANT) && status.count(wire::ROLE_CONTROLLER);
  };
  while (!have_status() && since(t0) < 10.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_TRUE(have_status()) << "no lane status from the nodes";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  wire::CounterSet plant0, ctl0;
  {
    std::lock_guard<std::mutex> g(mu);
    plant0 = status[wire::ROLE_PLANT];
    ctl0 = status[wire::ROLE_CONTROLLER];
  }

  // The flood, until the episode is over.
  std::atomic<bool> done{false};
  std::map<std::string, std::uint64_t> sent;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::thread flood([&] {
    CommandData cd;
    cd.members.resize(1);
    PlantStateData sd;
    sd.members.resize(1);
    wire::ControlCommand wc;
    wire::PlantState ws;
    std::uint64_t i = 0;
    const auto tf = Clock::now();
    while (!done && since(tf) < 60.0) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      std::int64_t k;
      EpisodeKey kk;
      {
        std::lock_guard<std::mutex> g(mu);
        k = cur;
        kk = key;
      }
      if (k < 0) continue;  // the episode has not started: we need its ids
      const EpisodeKey other_nonce{kk.lane, kk.nonce ^ 0x5a5a5a5a5a5a5a5aULL, kk.episode};
      const EpisodeKey other_episode{kk.lane, kk.nonce, kk.episode + 7};
      const EpisodeKey other_lane{kk.lane + 7, kk.nonce, kk.episode};
      const std::int64_t stale = k - 3;                    // done long ago (or negative)
      const std::int64_t future = s.episode.steps + 1000;  // out of order, beyond the end
      auto command = [&](const char* what, const EpisodeKey& kx, std::int64_t step, double u,
                         std::uint16_t version = kWireProtocolVersion) {
        cd.step = step;
        cd.members[0] = MemberCommand{};
        cd.members[0].u = u;
        cd.members[0].K = {u, 0, u, 0};
        to_wire(cd, wc);
        wc.header(make_header(wire::ROLE_CONTROLLER, kx, step));
        wc.header().version(version);
        cmd_w.write(wc);
        ++sent[std::string("command ") + what];
      };
      auto state = [&](const char* what, const EpisodeKey& kx, std::int64_t step, double x) {
        sd.step = step;
        sd.members[0] = MemberState{};
        sd.members[0].x = {x, x, 0, 0};
        sd.members[0].y = sd.members[0].x;
        to_wire(sd, s.episode.nodes, ws);
        ws.header(make_header(wire::ROLE_PLANT, kx, step));
        state_w.write(ws);
        ++sent[std::string("state ") + what];
      };
      switch (i++ % 10) {
        case 0:
          command("other nonce", other_nonce, k, nan);
          break;
        case 1:
          command("other episode", other_episode, k, inf);
          break;
        case 2:
          command("other lane", other_lane, k, 1e300);
          break;
        case 3:
          command("stale", other_nonce, stale, nan);
          break;
        case 4:
          command("future", other_episode, future, -inf);
          break;
        case 5:
          command("bad version", kk, k, 0.0, 99);
          break;
        case 6:
          state("other nonce", other_nonce, k, nan);
          break;
        case 7:
          state("other episode", other_episode, k + 1, inf);
          break;
        case 8:
          state("stale", other_nonce, stale, nan);
          break;
        case 9:
          state("future", other_episode, future, -inf);
          break;
      }
    }
  });
  Trace trace;
  ClientRunStats st;
  RunResult got;
  got.out = lane.run(s.episode, &trace, &st);
  got.trace = trace;
  done = true;
  flood.join();
  // Wait for the nodes' next status (every 250 ms) to carry the final counts.
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  wire::CounterSet plant1, ctl1;
  {
    std::lock_guard<std::mutex> g(mu);
    plant1 = status[wire::ROLE_PLANT];
    ctl1 = status[wire::ROLE_CONTROLLER];
  }
  const wire::CounterSet dp = delta(plant0, plant1), dc = delta(ctl0, ctl1);
  std::uint64_t total = 0;
  for (const auto& [what, n] : sent) {
    std::printf("HOSTILE sent %-22s %llu\n", what.c_str(), static_cast<unsigned long long>(n));
    total += n;
  }
  std::printf("HOSTILE plant counters during the episode: %s\n", text(dp).c_str());
  std::printf("HOSTILE controller counters during the episode: %s\n", text(dc).c_str());
  std::printf("HOSTILE controller episode counters (ClientRunStats): %s\n",
              text(st.controller_counters).c_str());
  std::printf("HOSTILE J %.17g (in-process %.17g), %s\n", got.out.members[0].J,
              ref.out.members[0].J, to_string(got.out.members[0].status));

  ASSERT_GT(total, 100u) << "the flood did not run during the episode";
  ASSERT_EQ(got.out.members[0].status, Status::ok) << got.out.members[0].reason;
  expect_identical(ref, got);
  // Counted, never applied (best effort over loopback: allow some to be missed or to arrive
  // after the episode, where they are still rejected).
  auto n = [&](const char* w) { return sent[w]; };
  EXPECT_GE(dp.foreign(), (n("command other nonce") + n("command other episode") +
                           n("command other lane") + n("command stale") + n("command future")) /
                              2);
  EXPECT_GE(dp.bad_version(), n("command bad version") / 2);
  EXPECT_GE(dc.foreign(), (n("state other nonce") + n("state other episode") + n("state stale") +
                           n("state future")) /
                              2);
  // The plant applied exactly the genuine commands: one per step.
  EXPECT_EQ(dp.accepted(), static_cast<std::uint64_t>(s.episode.steps) + 1 /*spec*/);
}

// A member whose gains make eq. (8) unstable ends with status diverged and no J, in-process
// and distributed; the other member of the episode is unaffected (bit-identical).
TEST(Diverged, UnstableMemberEndsDivergedWithoutJ) {
  Scenario s = paper(kDomainBase + 6);
  const double nu3 = Nu::of(s.episode.model).nu3;
  MemberSpec bad = s.episode.members[0];
  // A = -diag(lambda) + a skew-symmetric part: with every lambda_i < 0, A + A^T > 0 and the
  // error energy grows (rate >= 2 min |lambda_i|).
  bad.gains = Gains{-5.0, -5.0, -5.0, -5.0};
  ASSERT_FALSE(is_hurwitz(nu3, bad.gains)) << "the chosen gains are stable";
  s.episode.members.push_back(bad);
  const RunResult a = in_process(s.episode);
  const RunResult b = distributed(s);
  for (const RunResult* r : {&a, &b}) {
    ASSERT_EQ(r->out.members.size(), 2u);
    EXPECT_EQ(r->out.members[0].status, Status::ok) << r->out.members[0].reason;
    EXPECT_EQ(r->out.members[1].status, Status::diverged) << r->out.members[1].reason;
    EXPECT_TRUE(std::isnan(r->out.members[1].J)) << r->out.members[1].J;
    EXPECT_GE(r->out.members[1].diverged_step, 0);
  }
  std::printf(
      "DIVERGED member 1: in-process step %lld (%s), distributed step %lld (%s); member 0 J "
      "%.17g\n",
      static_cast<long long>(a.out.members[1].diverged_step), a.out.members[1].reason.c_str(),
      static_cast<long long>(b.out.members[1].diverged_step), b.out.members[1].reason.c_str(),
      b.out.members[0].J);
  expect_member_identical(a, b, 0, 0);
  expect_member_identical(a, b, 1, 1, false);
}

// =========================================================================== 3. /dev/shm

// Runs this test binary again as `--gtest_filter=<inner>` inside a private mount namespace with
// its own tmpfs on /dev/shm (so that it sees only its own leftovers while other tests run).
// Returns -1 when the namespace cannot be made here.
int run_in_private_shm(const std::string& inner, double timeout_s) {
  auto probe = [] {
    const pid_t p = fork();
    if (p == 0) {
      int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) {
        dup2(devnull, 1);
        dup2(devnull, 2);
      }
      execlp("unshare", "unshare", "--mount", "--propagation", "private", "--", "/bin/sh", "-c",
             "mount -t tmpfs -o size=64m tmpfs /dev/shm", static_cast<char*>(nullptr));
      _exit(127);
    }
    int st = 0;
    waitpid(p, &st, 0);
    return WIFEXITED(st) && WEXITSTATUS(st) == 0;
  };
  if (!probe()) return -1;
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("FJR_IN_PRIVATE_SHM", "1", 1);
    execlp("unshare", "unshare", "--mount", "--propagation", "private", "--", "/bin/sh", "-c",
           "mount -t tmpfs -o size=256m tmpfs /dev/shm && exec \"$0\" --gtest_filter=\"$1\"",
           self.c_str(), inner.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = Clock::now();
  int st = 0;
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (since(t0) > timeout_s) {
      kill(pid, SIGKILL);  // the pid we started (its nodes die with it: PDEATHSIG)
      waitpid(pid, &st, 0);
      ADD_FAILURE() << inner << " did not finish in " << timeout_s << " s";
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

bool in_private_shm() {
  return std::getenv("FJR_IN_PRIVATE_SHM") != nullptr;
}

TEST(Shm, KilledPlantLeftoversAreRemovedByTheNextRun) {
  const int rc = run_in_private_shm("ShmInner.KilledPlantLeftoversAreRemovedByTheNextRun", 100.0);
  if (rc == -1) GTEST_SKIP() << "unshare --mount / mount tmpfs not permitted here";
  EXPECT_EQ(rc, 0) << "the inner test failed (its output is above)";
}

TEST(ShmInner, KilledPlantLeftoversAreRemovedByTheNextRun) {
  if (!in_private_shm())
    GTEST_SKIP() << "runs only inside Shm.KilledPlantLeftoversAreRemovedByTheNextRun";
  ASSERT_TRUE(fastdds_files().empty()) << "not a private /dev/shm: " << join(fastdds_files());
  Scenario s = paper(kDomainBase + 7);
  s.dds.transport = "shm+udp";
  s.episode.steps = 2'000'000;
  std::atomic<int> plant{0};
  std::vector<int> pids;
  LaunchOptions opt;
  opt.on_spawn = [&](const std::string& node, int pid) {
    pids.push_back(pid);
    if (node == "plant") plant = pid;
  };
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    if (plant > 0) kill(plant, SIGKILL);
  });
  std::ostringstream progress;
  const EpisodeOutcome out = run_distributed(s, {}, {}, 0, progress, opt);
  killer.join();
  ASSERT_EQ(out.members[0].status, Status::peer_lost) << out.members[0].reason;
  for (int p : pids) EXPECT_FALSE(process_exists(p)) << "pid " << p;

  // The killed plant's segments, locks and port files are left behind, held by nobody.
  const std::vector<std::string> left = stale_shm_files(0.0);
  std::printf("SHM after kill -9 of the plant: %zu files, %zu stale: %s\n", fastdds_files().size(),
              left.size(), join(left).c_str());
  ASSERT_FALSE(left.empty()) << "kill -9 left nothing in /dev/shm?";
  std::map<std::string, ino_t> left_ino;
  for (const auto& n : left) {
    struct stat st {};
    if (stat(("/dev/shm/" + n).c_str(), &st) == 0) left_ino[n] = st.st_ino;
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(kShmStaleAgeS + 0.5));

  // The next run cleans them up first and succeeds.
  Scenario next = s;
  next.episode.steps = 1000;
  const EpisodeOutcome ok = run_distributed(next, {}, {}, 0, progress);
  EXPECT_EQ(ok.members[0].status, Status::ok) << ok.members[0].reason;
  std::size_t still = 0;
  for (const auto& [n, ino] : left_ino) {
    struct stat st {};
    if (stat(("/dev/shm/" + n).c_str(), &st) == 0 && st.st_ino == ino) {
      ++still;
      ADD_FAILURE() << "leftover " << n << " is still there";
    }
  }
  std::printf("SHM after the next run: %zu of %zu leftovers remain; files now: %s\n", still,
              left_ino.size(), join(fastdds_files()).c_str());
  // And a clean exit leaves nothing that a live process does not hold.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(stale_shm_files(0.0).empty()) << join(stale_shm_files(0.0));
}

// A file that a live process has open, or only mapped, is never removed, however old.
TEST(Shm, HeldFilesAreKeptUnheldOldFilesRemoved) {
  const std::string dir =
      (fs::temp_directory_path() / ("fjr_shm_test_" + std::to_string(getpid()))).string();
  fs::create_directories(dir);
  struct Rm {
    std::string d;
    ~Rm() { fs::remove_all(d); }
  } rm{dir};
  auto make = [&](const std::string& n) {
    std::ofstream(dir + "/" + n) << "x";
    return dir + "/" + n;
  };
  make("fastrtps_dead");
  make("sem.fastrtps_dead");
  make("fast_datasharing_dead");
  const std::string held = make("fastrtps_held");
  make("unrelated_file");
  const int fd = ::open(held.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  EXPECT_TRUE(remove_stale_shm(60.0, dir).empty());  // all too young
  const auto removed = remove_stale_shm(0.0, dir);
  ::close(fd);
  std::set<std::string> r(removed.begin(), removed.end());
  EXPECT_EQ(r,
            (std::set<std::string>{"fastrtps_dead", "sem.fastrtps_dead", "fast_datasharing_dead"}));
  EXPECT_TRUE(fs::exists(held));
  EXPECT_TRUE(fs::exists(dir + "/unrelated_file"));
}

// =========================================================================== 4. crash

struct KillCase {
  const char* node;
  int domain;
};
class KillNode : public ::testing::TestWithParam<KillCase> {};

// kill -9 of one node at a random step of a long episode: the run reports that node by name
// within 6 s, no process is left behind, and freshly started nodes serve the next episode.
TEST_P(KillNode, ReportedByNameFastAndNothingLeft) {
  const KillCase c = GetParam();
  Scenario s = paper(kDomainBase + c.domain);
  s.episode.steps = 2'000'000;  // far longer than the test
  std::mt19937 rng(static_cast<unsigned>(Clock::now().time_since_epoch().count()));
  const int delay_ms = std::uniform_int_distribution<int>(1200, 3000)(rng);
  std::mutex mu;
  std::map<std::string, int> pid_of;
  LaunchOptions opt;
  opt.on_spawn = [&](const std::string& node, int pid) {
    std::lock_guard<std::mutex> g(mu);
    pid_of[node] = pid;
  };
  std::atomic<std::int64_t> killed_at{0};
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    int p = 0;
    {
      std::lock_guard<std::mutex> g(mu);
      p = pid_of.count(c.node) ? pid_of[c.node] : 0;
    }
    if (p > 0) {
      killed_at = Clock::now().time_since_epoch().count();
      kill(p, SIGKILL);
    }
  });
  LaunchStats st;
  std::ostringstream progress;
  const EpisodeOutcome out = run_distributed(s, {}, {}, 0, progress, opt, &st);
  const auto done = Clock::now().time_since_epoch().count();
  killer.join();
  ASSERT_GT(killed_at.load(), 0) << "the node was never started";
  const double fail_s = static_cast<double>(done - killed_at) * 1e-9;
  ASSERT_EQ(out.members.size(), 1u);
  std::printf("KILL %s after %d ms: failed %.3f s later: %s: %s\n", c.node, delay_ms, fail_s,
              to_string(out.members[0].status), out.members[0].reason.c_str());
  EXPECT_EQ(out.members[0].status, Status::peer_lost);
  EXPECT_NE(out.members[0].reason.find(c.node), std::string::npos) << out.members[0].reason;
  EXPECT_TRUE(std::isnan(out.members[0].J));
  EXPECT_LT(fail_s, 6.0);
  for (const auto& [n, p] : pid_of)
    EXPECT_FALSE(process_exists(p)) << n << " pid " << p << " still exists";
  EXPECT_TRUE(children_of(getpid()).empty());

  // Restarted nodes serve the next episode, with the right answer.
  Scenario next = paper(kDomainBase + c.domain);
  next.episode.steps = 1000;
  const RunResult a = in_process(next.episode);
  const RunResult b = distributed(next);
  ASSERT_EQ(b.out.members[0].status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  EXPECT_TRUE(children_of(getpid()).empty());
}

INSTANTIATE_TEST_SUITE_P(Crash, KillNode,
                         ::testing::Values(KillCase{"plant", 8}, KillCase{"controller", 9},
                                           KillCase{"reference", 10}),
                         [](const auto& i) { return std::string(i.param.node); });

// =========================================================================== 5. soak

struct ProcFig {
  long rss_kb = 0;
  int threads = 0, fds = 0;
};

// 500 consecutive short episodes through one set of node processes: identical J for identical
// specs (and equal to in-process), no growth of resident memory beyond a few percent after
// warm-up (episode 50 against 500), constant thread and descriptor counts.
TEST(Soak, FiveHundredEpisodesThroughOneSetOfNodes) {
  constexpr int kEpisodes = 500, kWarm = 50;
  Scenario s = paper(kDomainBase + 11);
  s.episode.steps = 200;
  EpisodeSpec A = s.episode, B = s.episode;
  B.members[0].gains = Gains{3.0, -650.0, 1400.0, 24.0};
  B.hold = Hold::affine;
  const RunResult ia = in_process(A), ib = in_process(B);
  ASSERT_FALSE(same_bits(ia.out.members[0].J, ib.out.members[0].J));
  ManualLane lane(s);
  const std::vector<std::string> nodes = {"plant", "reference", "controller"};
  std::map<std::string, ProcFig> at_warm, at_end;
  auto figures = [&](std::map<std::string, ProcFig>& m) {
    for (const auto& n : nodes) {
      const pid_t p = lane.pid(n);
      m[n] = ProcFig{vm_rss_kb(p), threads_of(p), fds_of(p)};
    }
  };
  const auto t0 = Clock::now();
  int bad = 0;
  for (int e = 1; e <= kEpisodes; ++e) {
    const bool use_a = e % 2 == 1;
    Trace trace;
    RunResult got;
    // The trace on every 10th episode (it exercises the trace topic), J every time.
    got.out = lane.run(use_a ? A : B, e % 10 == 0 ? &trace : nullptr);
    got.trace = trace;
    ASSERT_EQ(got.out.members.size(), 1u);
    const RunResult& want = use_a ? ia : ib;
    if (got.out.members[0].status != Status::ok ||
        !same_bits(got.out.members[0].J, want.out.members[0].J)) {
      if (bad++ < 5) {
        ADD_FAILURE() << "episode " << e << ": " << to_string(got.out.members[0].status) << " "
                      << got.out.members[0].reason << " J " << got.out.members[0].J << " vs "
                      << want.out.members[0].J;
      }
      if (bad > 20) FAIL() << "too many bad episodes";
    }
    if (e % 10 == 0) expect_member_identical(want, got, 0, 0);
    if (e == kWarm) figures(at_warm);
    if (e == kEpisodes) figures(at_end);
    if (e % 100 == 0)
      std::printf("SOAK episode %d after %.1f s: plant rss %ld kB\n", e, since(t0),
                  vm_rss_kb(lane.pid("plant")));
    ASSERT_LT(since(t0), 270.0) << "soak too slow: episode " << e;
  }
  EXPECT_EQ(bad, 0);
  std::printf("SOAK %d episodes of %lld steps in %.1f s (%.1f ms per episode)\n", kEpisodes,
              static_cast<long long>(s.episode.steps), since(t0), since(t0) * 1e3 / kEpisodes);
  for (const auto& n : nodes) {
    const ProcFig& w = at_warm[n];
    const ProcFig& f = at_end[n];
    std::printf(
        "SOAK %-10s episode %d: rss %ld kB, %d threads, %d fds; episode %d: rss %ld kB (%+.2f %%), "
        "%d "
        "threads, %d fds\n",
        n.c_str(), kWarm, w.rss_kb, w.threads, w.fds, kEpisodes, f.rss_kb,
        100.0 * static_cast<double>(f.rss_kb - w.rss_kb) / static_cast<double>(w.rss_kb), f.threads,
        f.fds);
    ASSERT_GT(w.rss_kb, 0);
    EXPECT_LT(static_cast<double>(f.rss_kb), 1.03 * static_cast<double>(w.rss_kb)) << n;
    EXPECT_EQ(f.threads, w.threads) << n;
    EXPECT_EQ(f.fds, w.fds) << n;
  }
}

}  // namespace
