#include <arpa/inet.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string_view>
// Distributed runs (three node processes over loopback DDS) against the in-process loop.
// Each test case runs on its own domain id (kDomainBase + n) so that ctest can run them in
// parallel; each is registered as its own ctest test with a TIMEOUT (tests/dds/CMakeLists.txt).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "../support/dds_runs.hpp"
#include "fjr/config/objective.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/controller/backstepping.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/lane_client.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/plant/plant.hpp"
#include "fjr/runtime/runners.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace {

using namespace fjr;

constexpr int kDomainBase = 150;

using namespace fjr::testing;

// --------------------------------------------------------------------------- bit identity

struct HoldCase {
  Hold hold;
  std::int64_t h_ns;
  int nodes;
  int domain;
};

class BitIdentical : public ::testing::TestWithParam<HoldCase> {};

TEST_P(BitIdentical, DistributedEqualsInProcess) {
  const HoldCase c = GetParam();
  Scenario s = paper(kDomainBase + c.domain);
  s.episode.hold = c.hold;
  const std::int64_t T_ns = s.episode.steps * s.episode.h_ns;
  s.episode.h_ns = c.h_ns;
  s.episode.steps = T_ns / c.h_ns;
  s.episode.nodes = c.nodes;
  const RunResult a = in_process(s);
  const RunResult b = distributed(s);
  std::printf(
      "hold %s h %.0f ms: J in-process %.17g, distributed %.17g (%s), %.3f s wall, %.1f us/step\n",
      c.hold == Hold::zoh ? "zoh" : "affine", c.h_ns * 1e-6, a.out.members[0].J, b.out.members[0].J,
      to_string(b.out.members[0].status), b.wall_s,
      b.stats.loop_wall_s * 1e6 / static_cast<double>(s.episode.steps + 1));
  expect_identical(a, b);
}

INSTANTIATE_TEST_SUITE_P(Holds, BitIdentical,
                         ::testing::Values(HoldCase{Hold::zoh, 1'000'000, 2, 0},
                                           HoldCase{Hold::affine, 1'000'000, 2, 1},
                                           HoldCase{Hold::zoh, 10'000'000, 6, 2},
                                           HoldCase{Hold::affine, 10'000'000, 6, 3}),
                         [](const auto& i) {
                           return std::string(i.param.hold == Hold::zoh ? "zoh" : "affine") + "_" +
                                  std::to_string(i.param.h_ns / 1'000'000) + "ms";
                         });

// --------------------------------------------------------------------------- noise

// Stationary standard deviation of e1 under the linear error dynamics (8) driven by the motor
// torque noise: e' = A e + b w with b = (0, 0, 0, nu5) (w enters x4' = f2 + nu5 (u + w), and
// e4 = x4 - phi3 with phi3 free of w). w is held over Delta with variance sigma^2, which for
// Delta much shorter than the error dynamics acts as white noise of intensity sigma^2 Delta:
// A P + P A^T + sigma^2 Delta b b^T = 0, std(e1) = sqrt(P_11).
double stationary_std_e1(const Scenario& s, double sigma, double delta) {
  const Nu nu = Nu::of(s.episode.model);
  const Eigen::Matrix4d A = error_matrix(nu.nu3, s.episode.members[0].gains);
  Eigen::Vector4d b(0, 0, 0, nu.nu5);
  const Eigen::Matrix4d Qn = sigma * sigma * delta * b * b.transpose();
  // vec(A P + P A^T) = (I (x) A + A (x) I) vec(P)
  Eigen::Matrix<double, 16, 16> K = Eigen::Matrix<double, 16, 16>::Zero();
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  for (int j = 0; j < 4; ++j) K.block<4, 4>(4 * j, 4 * j) += A;  // I (x) A
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) K.block<4, 4>(4 * i, 4 * j) += A(i, j) * I;  // A (x) I
  Eigen::Matrix<double, 16, 1> q;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) q(4 * j + i) = -Qn(i, j);
  const Eigen::Matrix<double, 16, 1> p = K.fullPivLu().solve(q);
  return std::sqrt(p(0));
}

TEST(Distributed, MotorNoiseBitIdenticalAndBounded) {
  Scenario s = paper(kDomainBase + 4);
  s.episode.disturbances.motor.sigma = 0.1;
  s.episode.disturbances.motor.hold_ns = 1'000'000;
  s.episode.members[0].seed = 7;
  const RunResult a = in_process(s);
  const RunResult b = distributed(s);
  expect_identical(a, b);

  // The noise changed the bits (the seed is used), and the error stays bounded after the
  // transient: max |e1| for t >= settle is below the noise-free value plus 6 stationary
  // standard deviations of the linear error dynamics (8) (derivation at stationary_std_e1).
  Scenario quiet = s;
  quiet.episode.disturbances.motor.sigma = 0.0;
  const RunResult q = in_process(quiet);
  EXPECT_FALSE(same_bits(q.out.members[0].J, b.out.members[0].J));
  const double sd = stationary_std_e1(s, 0.1, 1e-3);
  const double bound = q.out.members[0].max_e_after[0] + 6.0 * sd;
  std::printf(
      "motor noise 0.1: J %.17g (noise-free %.17g); max|e1| after settle %.3g, bound %.3g "
      "(noise-free %.3g + 6 x %.3g)\n",
      b.out.members[0].J, q.out.members[0].J, b.out.members[0].max_e_after[0], bound,
      q.out.members[0].max_e_after[0], sd);
  EXPECT_EQ(b.out.members[0].status, Status::ok);
  EXPECT_LT(b.out.members[0].max_e_after[0], bound);
  // and the noise is visible at all (not more than 6 sd, but not nothing)
  EXPECT_GT(b.out.members[0].max_e_after[0], q.out.members[0].max_e_after[0]);
}

// --------------------------------------------------------------------------- ensembles

Scenario ensemble9(int domain) {
  Scenario s = paper(domain);
  s.episode.steps = 3000;
  s.episode.disturbances.motor.sigma = 0.05;
  s.episode.members.clear();
  const Gains g0 = Gains{3.28, -703.66, 1416.4, 25.2};
  for (int m = 0; m < 9; ++m) {
    MemberSpec ms;
    ms.gains = g0;
    ms.gains[m % 4] *= 1.0 + 0.01 * (m - 4);
    ms.seed = 100 + static_cast<std::uint64_t>(m);
    if (m == 8) {
      PlantParams p = s.episode.plant;
      p.Mgl *= 1.1;  // a member with its own plant truth
      ms.plant = p;
    }
    s.episode.members.push_back(ms);
  }
  return s;
}

TEST(Distributed, EnsembleOf9EqualsNineSingleRuns) {
  const Scenario s = ensemble9(kDomainBase + 5);
  const RunResult ens = distributed(s);
  ASSERT_EQ(ens.out.members.size(), 9u);
  for (std::uint32_t m = 0; m < 9; ++m) {
    Scenario one = s;
    one.episode.members = {s.episode.members[m]};
    const RunResult single = distributed(one);
    ASSERT_EQ(single.out.members.size(), 1u);
    expect_member_identical(ens, single, m, 0);
  }
}

// --------------------------------------------------------------------------- lanes

TEST(Distributed, TwoLanesOnOneDomainConcurrently) {
  Scenario s0 = paper(kDomainBase + 6);
  Scenario s1 = s0;
  s1.episode.hold = Hold::affine;
  s1.episode.members[0].gains = Gains{3.0, -650.0, 1400.0, 24.0};
  RunResult d0, d1;
  std::thread t0([&] { d0 = distributed(s0, LaunchOptions{0, "", false, {}, {}}); });
  std::thread t1([&] { d1 = distributed(s1, LaunchOptions{1, "", false, {}, {}}); });
  t0.join();
  t1.join();
  const RunResult a0 = in_process(s0);
  const RunResult a1 = in_process(s1);
  EXPECT_FALSE(same_bits(a0.out.members[0].J, a1.out.members[0].J));
  expect_identical(a0, d0);
  expect_identical(a1, d1);
}

// --------------------------------------------------------------------------- transports

TEST(Distributed, UdpOnlyWithoutDataSharingSameBits) {
  Scenario s = paper(kDomainBase + 7);
  s.dds.transport = "udp";
  s.dds.data_sharing = false;
  expect_identical(in_process(s), distributed(s));
}

TEST(Distributed, ShmOnlySameBits) {
  Scenario s = paper(kDomainBase + 8);
  s.dds.transport = "shm";
  expect_identical(in_process(s), distributed(s));
}

TEST(Distributed, BadProfileIsInputError) {
  Scenario s = paper(kDomainBase + 9);
  s.dds.profile = "/nonexistent/fjr_profile.xml";
  std::ostringstream progress;
  EXPECT_THROW(run_distributed(s, {}, {}, 0, progress), InputError);
  s.dds.profile.clear();
  s.dds.transport = "carrier-pigeon";
  EXPECT_THROW(run_distributed(s, {}, {}, 0, progress), InputError);
}

// --------------------------------------------------------------------------- failures

TEST(Distributed, KillingThePlantFailsFastNamingIt) {
  Scenario s = paper(kDomainBase + 10);
  s.episode.steps = 2'000'000;  // far longer than the test
  std::atomic<int> plant_pid{0};
  std::vector<int> pids;
  LaunchOptions opt;
  opt.on_spawn = [&](const std::string& node, int pid) {
    pids.push_back(pid);
    if (node == "plant") plant_pid = pid;
  };
  std::atomic<std::int64_t> killed_at_ns{0};
  std::thread killer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    if (plant_pid > 0) {
      killed_at_ns = std::chrono::steady_clock::now().time_since_epoch().count();
      kill(plant_pid, SIGKILL);
    }
  });
  std::ostringstream progress;
  const EpisodeOutcome out = run_distributed(s, {}, {}, 0, progress, opt);
  const auto done_ns = std::chrono::steady_clock::now().time_since_epoch().count();
  killer.join();
  ASSERT_GT(killed_at_ns.load(), 0);
  const double fail_s = static_cast<double>(done_ns - killed_at_ns) * 1e-9;
  ASSERT_EQ(out.members.size(), 1u);
  std::printf("killed the plant: failed %.3f s later: %s: %s\n", fail_s,
              to_string(out.members[0].status), out.members[0].reason.c_str());
  EXPECT_EQ(out.members[0].status, Status::peer_lost);
  EXPECT_NE(out.members[0].reason.find("plant"), std::string::npos) << out.members[0].reason;
  EXPECT_LT(fail_s, 5.0);
  // No process left behind.
  for (int p : pids) EXPECT_FALSE(process_exists(p)) << "pid " << p << " still exists";
  EXPECT_TRUE(children_of(getpid()).empty());
}

// --------------------------------------------------------------------------- network safety

int sh(const std::string& cmd) {
  const int r = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(r) ? WEXITSTATUS(r) : -1;
}

std::uint64_t counter(const std::string& ifc, const char* what) {
  std::ifstream f("/sys/class/net/" + ifc + "/statistics/" + what);
  std::uint64_t v = 0;
  f >> v;
  return v;
}

// A veth pair into a network namespace the test creates (10.213.<x>.1/30 on the host side).
// Anything DDS sends on a non-loopback interface shows up in the host side's counters.
TEST(Distributed, NoTrafficLeavesLoopback) {
  const std::string tag = std::to_string(getpid() % 100000);
  const std::string ns = "fjrns" + tag, a = "fjrva" + tag, b = "fjrvb" + tag;
  if (sh("ip netns add " + ns) != 0) GTEST_SKIP() << "ip netns not permitted here";
  struct Cleanup {
    std::string ns, a;
    ~Cleanup() {
      sh("ip link del " + a);
      sh("ip netns del " + ns);
    }
  } cleanup{ns, a};
  const std::string net = "10.213." + std::to_string(getpid() % 250) + ".";
  if (sh("ip link add " + a + " type veth peer name " + b) != 0 ||
      sh("ip link set " + b + " netns " + ns) != 0)
    GTEST_SKIP() << "cannot create a veth pair here";
  sh("sysctl -w net.ipv6.conf." + a + ".disable_ipv6=1");
  sh("ip netns exec " + ns + " sysctl -w net.ipv6.conf." + b + ".disable_ipv6=1");
  ASSERT_EQ(sh("ip addr add " + net + "1/30 dev " + a), 0);
  ASSERT_EQ(sh("ip link set " + a + " up"), 0);
  ASSERT_EQ(sh("ip netns exec " + ns + " ip addr add " + net + "2/30 dev " + b), 0);
  ASSERT_EQ(sh("ip netns exec " + ns + " ip link set " + b + " up"), 0);
  ASSERT_EQ(sh("ip netns exec " + ns + " ip link set lo up"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  // The counters do see traffic: a UDP datagram into the namespace moves them.
  const std::uint64_t p0 = counter(a, "tx_packets");
  {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    ASSERT_GE(fd, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(9);  // discard
    ASSERT_EQ(::inet_pton(AF_INET, (net + "2").c_str(), &to.sin_addr), 1);
    const char msg[] = "fjr";
    for (int i = 0; i < 3; ++i) {
      ::sendto(fd, msg, sizeof msg, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ::close(fd);
  }
  const std::uint64_t p1 = counter(a, "tx_packets");
  ASSERT_GT(p1, p0) << "the veth counters do not move: the check could not see traffic";

  // Capture every frame on the host side of the veth during the run (AF_PACKET), and count
  // the ones DDS could have sent: IPv4/IPv6 UDP, or any frame with the RTPS magic. The kernel's
  // own chatter (IGMP reports, ARP) is printed but not counted against DDS.
  const int cap = ::socket(AF_PACKET, SOCK_RAW | SOCK_NONBLOCK, htons(ETH_P_ALL));
  ASSERT_GE(cap, 0) << "cannot open a packet socket";
  sockaddr_ll ll{};
  ll.sll_family = AF_PACKET;
  ll.sll_protocol = htons(ETH_P_ALL);
  ll.sll_ifindex = static_cast<int>(::if_nametoindex(a.c_str()));
  ASSERT_EQ(::bind(cap, reinterpret_cast<sockaddr*>(&ll), sizeof ll), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  {  // drain what the setup left in the queue
    unsigned char buf[2048];
    while (::recv(cap, buf, sizeof buf, 0) > 0) {
    }
  }
  std::atomic<bool> stop{false};
  std::atomic<int> frames{0}, dds_like{0};
  std::thread sniffer([&] {
    unsigned char buf[65536];
    while (!stop.load()) {
      const ssize_t n = ::recv(cap, buf, sizeof buf, 0);
      if (n <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      ++frames;
      const std::string_view f(reinterpret_cast<const char*>(buf), static_cast<std::size_t>(n));
      const bool ipv4_udp = n > 23 && buf[12] == 0x08 && buf[13] == 0x00 && buf[23] == 17;
      const bool ipv6_udp = n > 20 && buf[12] == 0x86 && buf[13] == 0xdd && buf[20] == 17;
      if (ipv4_udp || ipv6_udp || f.find("RTPS") != std::string_view::npos) ++dds_like;
    }
  });
  {  // the capture itself sees a UDP datagram sent out of the veth
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(9);
    ::inet_pton(AF_INET, (net + "2").c_str(), &to.sin_addr);
    ::sendto(fd, "fjr", 3, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    ::close(fd);
    for (int i = 0; i < 100 && dds_like.load() == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(dds_like.load(), 1) << "the packet capture does not see a UDP datagram";
  const int seen_before = dds_like.load();
  const std::uint64_t tx0 = counter(a, "tx_packets"), rx0 = counter(a, "rx_packets");
  Scenario s = paper(kDomainBase + 11);
  s.episode.steps = 3000;
  const RunResult d = distributed(s);
  EXPECT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  stop = true;
  sniffer.join();
  ::close(cap);
  const std::uint64_t tx1 = counter(a, "tx_packets"), rx1 = counter(a, "rx_packets");
  std::printf(
      "veth %s during the distributed run: %llu sent, %llu received, %d frames captured, "
      "%d of them UDP or RTPS\n",
      a.c_str(), static_cast<unsigned long long>(tx1 - tx0),
      static_cast<unsigned long long>(rx1 - rx0), frames.load(), dds_like.load() - seen_before);
  EXPECT_EQ(dds_like.load() - seen_before, 0);
  EXPECT_LE(tx1 - tx0, 4u) << "more than the kernel's own IGMP/ARP chatter left by this interface";
}

// `uncertainty:` (issue 15): the plants drawn from the seed are the same in both modes, and
// every sampled plant's member is bit-identical over DDS and in one process (16 plants of
// scenarios/robust_r10.yaml, each with its own k and I, the controller on the nominal model).
TEST(Distributed, SampledPlantsAreTheSameBitsOverDdsAsInProcess) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/robust_r10.yaml");
  s.dds.domain_id = kDomainBase + 12;
  s.episode = sampled_episode(s, s.uncertainty.seed, s.uncertainty.samples);
  ASSERT_EQ(s.episode.members.size(), 16u);
  ASSERT_NE(s.episode.plant_of(0).k, s.episode.plant_of(1).k);  // the plants differ
  const RunResult ip = in_process(s);
  const RunResult d = distributed(s);
  ASSERT_EQ(d.out.members.size(), 16u);
  for (std::uint32_t m = 0; m < 16; ++m) {
    EXPECT_EQ(d.out.members[m].status, Status::ok) << m << ": " << d.out.members[m].reason;
    expect_member_identical(ip, d, m, m);
  }
}

// ------------------------------------------------------------------ the episode record

// A recorder that joins after the episode ended and asks for transient-local durability gets
// the episode record from the writers' history: the spec, the controller's result, every
// node's latest status and the whole trace (T = 20 s: 79 chunks, more than the default 64),
// bit for bit what the client received.
TEST(Distributed, ALateTransientLocalRecorderGetsTheWholeEpisodeRecord) {
  Scenario s = paper(kDomainBase + 13);
  s.episode.steps = 20000;
  const DdsOptions opts = dds_options_of(s);
  const std::int64_t chunks = trace_chunks_of(s.episode.steps, 1, 1);
  ASSERT_GT(chunks, kMinTraceHistoryChunks);
  std::vector<std::string> args = {"--lane", "0"};
  for (auto& f : node_flags(opts, false)) args.push_back(f);
  pid_t pgid = 0;
  std::vector<Child> cs = start_lane_nodes({"plant", "reference"}, args, pgid);
  args.push_back("--trace-history");
  args.push_back(std::to_string(chunks));
  cs.push_back(start_lane_nodes({"controller"}, args, pgid)[0]);

  Trace trace;
  EpisodeOutcome out;
  std::mutex mu;
  std::map<std::uint32_t, std::vector<TraceRow>> rec_chunks;  // chunk index -> rows
  std::vector<MemberResult> rec_result;
  std::set<std::uint8_t> rec_status_roles;
  int rec_specs = 0;
  std::uint64_t nonce = 0;
  {
    Participant p(opts, "test-client", true);
    LaneClient client(p, 0);
    p.enable();
    ClientRunOptions o;
    o.trace_members = {0};
    o.trace_every = 1;
    o.check = fail_when_a_child_exits(cs);
    out = client.run(
        s.episode, [&](std::uint32_t m, const TraceRow& r) { trace[m].push_back(r); }, o);
    nonce = client.nonce();
    ASSERT_EQ(out.members.size(), 1u);
    ASSERT_EQ(out.members[0].status, Status::ok) << out.members[0].reason;

    // The recorder: a participant created now, its readers transient-local.
    Participant q(opts, "test-recorder", true);
    const auto durable = [&](TopicClass c) {
      fjr::dds::DataReaderQos r = reader_qos(c, opts);
      r.durability().kind = fjr::dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      return r;
    };
    const std::string part = lane_partition(0);
    Reader<wire::TraceChunkPubSubType> trace_r(
        q, topics::trace, part, durable(TopicClass::stream),
        [&](const wire::TraceChunk& c, const fjr::dds::SampleInfo&) {
          std::lock_guard<std::mutex> g(mu);
          if (c.header().run_nonce() != nonce || c.member() != 0) return;
          auto& rows = rec_chunks[c.chunk_index()];
          rows.clear();
          for (const auto& r : c.rows()) rows.push_back(from_wire(r));
        });
    Reader<wire::EpisodeResultPubSubType> result_r(
        q, topics::result_controller, part, durable(TopicClass::control),
        [&](const wire::EpisodeResult& r, const fjr::dds::SampleInfo&) {
          std::lock_guard<std::mutex> g(mu);
          if (r.header().run_nonce() != nonce || r.header().source_role() != wire::ROLE_CONTROLLER)
            return;
          rec_result.clear();
          for (const auto& m : r.members()) rec_result.push_back(from_wire(m));
        });
    std::vector<std::unique_ptr<Reader<wire::LaneStatusPubSubType>>> status_r;
    for (std::uint8_t role : topics::kNodeRoles)
      status_r.push_back(std::make_unique<Reader<wire::LaneStatusPubSubType>>(
          q, topics::status_of(role), status_partition(), durable(TopicClass::status),
          [&](const wire::LaneStatus& st, const fjr::dds::SampleInfo&) {
            std::lock_guard<std::mutex> g(mu);
            rec_status_roles.insert(st.header().source_role());
          }));
    Reader<wire::EpisodeSpecPubSubType> spec_r(
        q, topics::spec, part, durable(TopicClass::control),
        [&](const wire::EpisodeSpec& w, const fjr::dds::SampleInfo&) {
          std::lock_guard<std::mutex> g(mu);
          if (w.header().run_nonce() == nonce) ++rec_specs;
        });
    q.enable();
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      {
        std::lock_guard<std::mutex> g(mu);
        if (static_cast<std::int64_t>(rec_chunks.size()) == chunks && !rec_result.empty() &&
            rec_status_roles.size() >= 3 && rec_specs > 0)
          break;
      }
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(10)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    client.shutdown_lane();
  }
  wait_all(cs, 3.0);
  stop_children(cs, pgid, 0.0);

  std::lock_guard<std::mutex> g(mu);
  EXPECT_EQ(static_cast<std::int64_t>(rec_chunks.size()), chunks);
  EXPECT_GE(rec_status_roles.count(wire::ROLE_PLANT), 1u);
  EXPECT_GE(rec_status_roles.count(wire::ROLE_REFERENCE), 1u);
  EXPECT_GE(rec_status_roles.count(wire::ROLE_CONTROLLER), 1u);
  EXPECT_GE(rec_specs, 1);
  ASSERT_EQ(rec_result.size(), 1u);
  EXPECT_TRUE(same_bits(rec_result[0].J, out.members[0].J));
  std::vector<TraceRow> rows;
  for (const auto& [index, part_rows] : rec_chunks)
    rows.insert(rows.end(), part_rows.begin(), part_rows.end());
  ASSERT_EQ(rows.size(), trace[0].size());
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(s.episode.steps + 1));
  for (std::size_t k = 0; k < rows.size(); ++k)
    ASSERT_EQ(std::memcmp(&rows[k], &trace[0][k], sizeof(TraceRow)), 0) << "row " << k;
}

// The step readers of the default profile (shm+udp) announce one shared-memory locator of
// their own, so a step sample travels once; every other reader, and every other transport
// choice, keeps the participant's locators.
TEST(DdsQos, OnlyTheStepReadersOfTheDefaultProfileAnnounceASharedMemoryLocatorOfTheirOwn) {
  DdsOptions o;
  const auto first = reader_qos(TopicClass::step, o).endpoint().unicast_locator_list;
  const auto second = reader_qos(TopicClass::step, o).endpoint().unicast_locator_list;
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(first.begin()->kind, LOCATOR_KIND_SHM);
  EXPECT_GE(first.begin()->port, 1u << 20);  // above every participant's own port
  EXPECT_NE(first.begin()->port, second.begin()->port);
  for (TopicClass c : {TopicClass::stream, TopicClass::control, TopicClass::status})
    EXPECT_TRUE(reader_qos(c, o).endpoint().unicast_locator_list.empty());
  DdsOptions udp = o, shm = o, remote = o, secured = o, profile = o, lossy = o;
  udp.transport = Transport::udp;
  shm.transport = Transport::shm;
  remote.network.interfaces.push_back("10.77.0.1");
  secured.security = "/some/dir";
  profile.profile = "some.xml";
  lossy.drop_data_percent = 5;
  for (const DdsOptions& x : {udp, shm, remote, secured, profile, lossy})
    EXPECT_TRUE(reader_qos(TopicClass::step, x).endpoint().unicast_locator_list.empty());
}

// What that means on the wire: a participant that has only UDP (as an observer of another
// vendor has) still reads a default participant's PlantState, while its own PlantState no
// longer reaches a default step reader, which only fjr's own nodes on this host write to.
TEST(Distributed, AUdpOnlyParticipantReadsTheDefaultStepWritersButCannotWriteToTheirReaders) {
  DdsOptions def;
  def.domain_id = kDomainBase + 14;
  DdsOptions udp = def;
  udp.transport = Transport::udp;
  Participant a(def, "test-default", true), b(udp, "test-udp-only", true);
  const std::string part = "fjr.test.step";
  std::atomic<int> a_got{0}, b_got{0};
  Writer<wire::PlantStatePubSubType> a_w(a, topics::state, part, TopicClass::step);
  Reader<wire::PlantStatePubSubType> a_r(
      a, topics::state, part, TopicClass::step,
      [&](const wire::PlantState& s, const fjr::dds::SampleInfo&) {
        if (s.header().source_role() == wire::ROLE_OBSERVER) ++a_got;
      });
  Writer<wire::PlantStatePubSubType> b_w(b, topics::state, part, TopicClass::step);
  Reader<wire::PlantStatePubSubType> b_r(
      b, topics::state, part, TopicClass::step,
      [&](const wire::PlantState& s, const fjr::dds::SampleInfo&) {
        if (s.header().source_role() == wire::ROLE_PLANT) ++b_got;
      });
  a.enable();
  b.enable();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((a_w.matched() < 2 || b_w.matched() < 2) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(a_w.matched(), 2);  // matched: discovery goes over UDP as before
  ASSERT_EQ(b_w.matched(), 2);
  wire::PlantState from_a, from_b;
  from_a.header().source_role(wire::ROLE_PLANT);
  from_b.header().source_role(wire::ROLE_OBSERVER);
  // Best effort: send for a while, long after the first sample could have arrived.
  for (int i = 0; i < 100; ++i) {
    a_w.write(from_a);
    b_w.write(from_b);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GT(b_got.load(), 50);  // the default writer sends to the UDP-only reader's UDP locator
  EXPECT_EQ(a_got.load(), 0);   // the UDP-only writer has no way to the SHM-only reader
}

}  // namespace
