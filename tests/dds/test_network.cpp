// The controller against a remote plant (issue 10): network settings as participant QoS and as
// XML, the Discovery Server, and lanes that span hosts made of network namespaces joined by a
// veth (tests/support/netns.hpp; 10.77.0.0/24, robot 10.77.0.1, workstation 10.77.0.2).
// Every cross-host case asserts bit-identity with --in-process: status, J and every metric in
// summary.json, and the whole trace.csv byte for byte (17 significant digits). The nodes use
// UDP only: both namespaces share this machine's /dev/shm, and SHM would bypass the veth.
// Each case has its own domain id (60..79) and its own namespaces, so ctest runs them in
// parallel; without permission for namespaces they are skipped with the reason printed.
#include <arpa/inet.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "../support/dds_runs.hpp"
#include "../support/netns.hpp"
#include "fjr/dds/network.hpp"

namespace fs = std::filesystem;
using namespace fjr;
using namespace fjr::testing;

namespace {

constexpr int kDomainBase = 60;

const std::string kFjr = std::string(FJR_BINARY_ROOT) + "/apps/fjr";
const std::string kPlant = std::string(FJR_BINARY_ROOT) + "/apps/fjr-plant";

std::string read_file(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A work directory per test, removed at the end.
struct WorkDir {
  fs::path dir;
  explicit WorkDir(const std::string& tag) {
    dir = fs::temp_directory_path() / ("fjr-net-" + tag);
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~WorkDir() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(dir, ec);
  }
  std::string operator/(const std::string& n) const { return (dir / n).string(); }
};

// scenarios/paper_r10.yaml with T seconds and a dds section.
std::string write_scenario(const WorkDir& w, const std::string& name, double T,
                           const std::string& dds_yaml) {
  std::string y = read_file(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  y = std::regex_replace(y, std::regex("\nT: 7.0\n"), "\nT: " + std::to_string(T) + "\n");
  y += "dds: " + dds_yaml + "\n";
  const std::string p = w / name;
  std::ofstream(p) << y;
  return p;
}

// Runs a command in this namespace; returns its exit code.
int run_here(const std::vector<std::string>& argv, const std::string& log) {
  std::string cmd;
  for (const auto& a : argv) cmd += "'" + a + "' ";
  return WEXITSTATUS(std::system((cmd + ">" + log + " 2>&1").c_str()));
}

// Status, J and every metric of every member, and the whole trace, equal.
void expect_same_run(const std::string& a_dir, const std::string& b_dir) {
  const auto a = nlohmann::json::parse(read_file(fs::path(a_dir) / "summary.json"));
  const auto b = nlohmann::json::parse(read_file(fs::path(b_dir) / "summary.json"));
  ASSERT_EQ(a["members"].size(), b["members"].size());
  for (std::size_t m = 0; m < a["members"].size(); ++m) {
    EXPECT_EQ(b["members"][m]["status"], "ok") << b["members"][m].dump();
    EXPECT_EQ(a["members"][m], b["members"][m]) << "member " << m;
  }
  const std::string ta = read_file(fs::path(a_dir) / "trace.csv");
  const std::string tb = read_file(fs::path(b_dir) / "trace.csv");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_TRUE(ta == tb) << "trace.csv differs (" << ta.size() << " vs " << tb.size() << " bytes)";
}

// The baseline: `fjr run --in-process`.
std::string in_process_run(const WorkDir& w, const std::string& scenario) {
  const std::string out = w / "inproc";
  EXPECT_EQ(run_here({kFjr, "run", scenario, "--in-process", "--no-plot", "--out", out},
                     w / "inproc.log"),
            0);
  return out;
}

#define NETNS_OR_SKIP(h)                                     \
  if (!(h).ok()) {                                           \
    std::printf("skipped: %s\n", (h).skip_reason().c_str()); \
    GTEST_SKIP() << (h).skip_reason();                       \
  }

// Every namespace has only loopback and the test's veth ends: nothing can reach another
// interface.
void expect_only_veth_and_loopback(const NetHosts& h, int robots) {
  std::vector<std::string> ws = h.interfaces(h.ws());
  std::vector<std::string> want = {"lo"};
  for (int i = 0; i < robots; ++i) want.push_back(h.ws_if(i));
  std::sort(ws.begin(), ws.end());
  std::sort(want.begin(), want.end());
  EXPECT_EQ(ws, want);
  for (int i = 0; i < robots; ++i) {
    std::vector<std::string> r = h.interfaces(h.robot(i));
    std::sort(r.begin(), r.end());
    std::vector<std::string> rw = {"lo", h.robot_if(i)};
    std::sort(rw.begin(), rw.end());
    EXPECT_EQ(r, rw);
  }
}

std::vector<std::string> plant_args(int domain, const std::vector<std::string>& extra,
                                    int lane = 0) {
  std::vector<std::string> a = {
      kPlant,        "--lane", std::to_string(lane), "--domain", std::to_string(domain),
      "--transport", "udp"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

std::vector<std::string> run_args(const std::string& scenario, const std::string& out,
                                  const std::vector<std::string>& extra) {
  std::vector<std::string> a = {kFjr,    "run",       scenario, "--external",
                                "plant", "--no-plot", "--out",  out};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The external plant is named with its host in the run's log and in summary.json.
void expect_remote_plant_reported(const std::string& out_dir, const std::string& log) {
  EXPECT_NE(log.find("using external plant of lane 0 (pid "), std::string::npos) << log;
  EXPECT_NE(log.find("on host robot"), std::string::npos) << log;
  const auto j = nlohmann::json::parse(read_file(fs::path(out_dir) / "summary.json"));
  const auto& lane = j["transport"]["lanes"][0];
  EXPECT_EQ(lane["nodes"][0]["role"], "plant");
  EXPECT_EQ(lane["nodes"][0]["host"], "robot");
  EXPECT_EQ(lane["nodes"][0]["external"], true);
  EXPECT_EQ(lane["nodes"][1]["host"], "workstation");
  EXPECT_TRUE(lane["step_time_us"].is_object()) << lane.dump();
  std::printf("transport: %s\n", lane.dump().c_str());
}

// ------------------------------------------------------------------ participant QoS and XML

DdsOptions with_network(NetworkOptions n, Transport t = Transport::udp) {
  DdsOptions o;
  o.domain_id = kDomainBase;
  o.transport = t;
  o.network = std::move(n);
  return o;
}

// The XML of `fjr profile` loads into the same participant QoS as the code builds.
void expect_xml_equals_code(const DdsOptions& o, const std::string& name) {
  fjr::dds::DomainParticipantQos code = loopback_participant_qos(o.transport, name, 0);
  apply_network(code, o);
  const std::string file =
      (fs::temp_directory_path() / ("fjr-profile-" + name + std::to_string(getpid()) + ".xml"))
          .string();
  std::ofstream(file) << profile_xml(o, name);
  auto* f = fjr::dds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(f->load_XML_profiles_file(file), eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      << read_file(file);
  fjr::dds::DomainParticipantQos xml;
  ASSERT_EQ(f->get_participant_qos_from_profile(name, xml),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  fs::remove(file);
  const auto& a = code.wire_protocol().builtin;
  const auto& b = xml.wire_protocol().builtin;
  EXPECT_EQ(a.discovery_config.discoveryProtocol, b.discovery_config.discoveryProtocol);
  EXPECT_TRUE(a.discovery_config.m_DiscoveryServers == b.discovery_config.m_DiscoveryServers);
  EXPECT_TRUE(a.discovery_config.leaseDuration == b.discovery_config.leaseDuration);
  EXPECT_TRUE(a.discovery_config.leaseDuration_announcementperiod ==
              b.discovery_config.leaseDuration_announcementperiod);
  EXPECT_TRUE(a.initialPeersList == b.initialPeersList);
  EXPECT_TRUE(a.metatrafficUnicastLocatorList == b.metatrafficUnicastLocatorList);
  EXPECT_TRUE(a.metatrafficMulticastLocatorList == b.metatrafficMulticastLocatorList);
  EXPECT_EQ(code.transport().use_builtin_transports, xml.transport().use_builtin_transports);
  ASSERT_EQ(code.transport().user_transports.size(), xml.transport().user_transports.size());
  for (std::size_t i = 0; i < code.transport().user_transports.size(); ++i) {
    auto ua = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
        code.transport().user_transports[i]);
    auto ub = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
        xml.transport().user_transports[i]);
    ASSERT_EQ(!ua, !ub) << "transport " << i;
    if (ua) {
      EXPECT_EQ(ua->interfaceWhiteList, ub->interfaceWhiteList);
      EXPECT_EQ(ua->maxInitialPeersRange, ub->maxInitialPeersRange);
    }
  }
}

TEST(NetworkQos, DefaultIsLoopbackOnly) {
  DdsOptions o;
  fjr::dds::DomainParticipantQos q = loopback_participant_qos(o.transport, "x", 0);
  apply_network(q, o);
  EXPECT_FALSE(q.transport().use_builtin_transports);
  int udp = 0;
  for (const auto& t : q.transport().user_transports)
    if (auto u = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
      ++udp;
      EXPECT_EQ(u->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
    }
  EXPECT_EQ(udp, 1);
  EXPECT_TRUE(q.wire_protocol().builtin.initialPeersList.empty());
}

TEST(NetworkQos, InterfacesPeersAndServerBecomeQos) {
  NetworkOptions n;
  n.interfaces = {"10.77.0.2"};
  n.peers = {"10.77.0.1"};
  n.multicast = false;
  n.max_participants_per_host = 5;
  const DdsOptions o = with_network(n);
  fjr::dds::DomainParticipantQos q = loopback_participant_qos(o.transport, "x", 0);
  apply_network(q, o);
  auto u = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      q.transport().user_transports.at(0));
  ASSERT_TRUE(u);
  EXPECT_EQ(u->interfaceWhiteList, (std::vector<std::string>{"127.0.0.1", "10.77.0.2"}));
  EXPECT_EQ(u->maxInitialPeersRange, 5u);
  const auto& b = q.wire_protocol().builtin;
  EXPECT_EQ(b.initialPeersList.size(), 2u);  // loopback and the peer, port 0 = the range
  EXPECT_TRUE(b.metatrafficMulticastLocatorList.empty());
  EXPECT_EQ(b.metatrafficUnicastLocatorList.size(), 1u);

  NetworkOptions s;
  s.interfaces = {"10.77.0.2"};
  s.discovery_server = "10.77.0.1:11811";
  DdsOptions so = with_network(s, Transport::shm_udp);
  fjr::dds::DomainParticipantQos qs = loopback_participant_qos(so.transport, "x", 0);
  apply_network(qs, so);
  const auto& d = qs.wire_protocol().builtin.discovery_config;
  EXPECT_EQ(d.discoveryProtocol, eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(d.m_DiscoveryServers.size(), 1u);
  EXPECT_EQ(d.m_DiscoveryServers.front().metatrafficUnicastLocatorList.begin()->port, 11811u);
}

TEST(NetworkQos, ImpossibleCombinationsAreErrors) {
  NetworkOptions n;
  n.interfaces = {"10.77.0.2"};
  EXPECT_NE(network_options_problem(with_network(n, Transport::shm)), "");
  DdsOptions p = with_network(n);
  p.profile = "/some/profile.xml";
  EXPECT_NE(network_options_problem(p), "");
  NetworkOptions far;
  far.peers = {"10.77.0.1"};  // unreachable from loopback
  EXPECT_NE(network_options_problem(with_network(far)), "");
  NetworkOptions bad;
  bad.discovery_server = "10.77.0.1";
  bad.interfaces = {"10.77.0.2"};
  EXPECT_NE(network_options_problem(with_network(bad)), "");
  EXPECT_EQ(network_options_problem(with_network(n)), "");
}

TEST(NetworkQos, ProfileXmlLoadsToTheSameQos) {
  NetworkOptions multicast;
  multicast.interfaces = {"10.77.0.2"};
  expect_xml_equals_code(with_network(multicast, Transport::shm_udp), "fjrmc");
  NetworkOptions unicast;
  unicast.interfaces = {"10.77.0.2"};
  unicast.peers = {"10.77.0.1", "10.77.0.5"};
  unicast.multicast = false;
  unicast.max_participants_per_host = 10;
  expect_xml_equals_code(with_network(unicast), "fjruc");
  NetworkOptions peers_mc;
  peers_mc.interfaces = {"10.77.0.2"};
  peers_mc.peers = {"10.77.0.1"};
  expect_xml_equals_code(with_network(peers_mc), "fjrpm");
  NetworkOptions server;
  server.interfaces = {"10.77.0.2"};
  server.discovery_server = "10.77.0.1:11811";
  expect_xml_equals_code(with_network(server), "fjrds");
  expect_xml_equals_code(DdsOptions{}, "fjrlo");
}

// ------------------------------------------------------------------ across hosts

TEST(Network, RemotePlantMulticastBitIdenticalAndServesAgain) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  const int D = kDomainBase + 1;
  WorkDir w(h.tag());
  const std::string scn =
      write_scenario(w, "s.yaml", 7.0, "{domain: " + std::to_string(D) + ", transport: udp}");
  const std::string base = in_process_run(w, scn);
  expect_only_veth_and_loopback(h, 1);
  NsProc& plant =
      h.start(h.robot(), "robot", plant_args(D, {"--interface", h.robot_ip()}), w / "plant.log");
  for (int episode = 0; episode < 2; ++episode) {
    const std::string out = w / ("run" + std::to_string(episode));
    NsProc& run = h.start(h.ws(), "workstation", run_args(scn, out, {"--interface", h.ws_ip()}),
                          out + ".log");
    ASSERT_TRUE(run.wait(60)) << run.output();
    EXPECT_EQ(run.exit_code(), 0) << run.output();
    expect_same_run(base, out);
    expect_remote_plant_reported(out, run.output());
    EXPECT_FALSE(plant.wait(0.3)) << "the external plant was stopped: " << plant.output();
  }
  EXPECT_NE(plant.output().find("udpv4 on 127.0.0.1, 10.77.0.1"), std::string::npos)
      << plant.output();
  plant.signal(SIGTERM);
  ASSERT_TRUE(plant.wait(5));
  EXPECT_EQ(plant.exit_code(), 128 + SIGTERM);  // stopped cleanly by a signal, not "success"
}

// The hand-written friction FMU (tests/fmi/friction_fmu, docs/fmi.md) as a remote plant: fjr-plant
// --plant-fmu on the robot's side of the veth, `fjr run --external plant` on the workstation's;
// the run is the in-process run of the same scenario with that FMU as the plant, bit for bit.
TEST(Network, RemoteFrictionFmuPlantAcrossTheVethIsTheInProcessFmuRun) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  const int D = kDomainBase + 9;
  WorkDir w(h.tag());
  const std::string fmu = std::string(FJR_FRICTION_FMU_DIR) + "/friction_plant.fmu";
  std::string y = read_file(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  y = std::regex_replace(y, std::regex("\nT: 7.0\n"), "\nT: 3.0\n");
  y = std::regex_replace(y, std::regex("\nplant: [^\n]*\n"), "\nplant: {fmu: " + fmu + "}\n");
  y += "dds: {domain: " + std::to_string(D) + ", transport: udp}\n";
  const std::string scn = w / "friction.yaml";
  std::ofstream(scn) << y;
  const std::string base = in_process_run(w, scn);
  NsProc& plant =
      h.start(h.robot(), "robot", plant_args(D, {"--interface", h.robot_ip(), "--plant-fmu", fmu}),
              w / "plant.log");
  const std::string out = w / "run";
  NsProc& run =
      h.start(h.ws(), "workstation", run_args(scn, out, {"--interface", h.ws_ip()}), out + ".log");
  ASSERT_TRUE(run.wait(60)) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output() << plant.output();
  expect_same_run(base, out);
  expect_remote_plant_reported(out, run.output());
  const auto J =
      nlohmann::json::parse(read_file(fs::path(out) / "summary.json"))["members"][0]["J"];
  std::printf("friction FMU across the veth: J %.17g (the in-process FMU run's bits)\n",
              J.get<double>());
  plant.signal(SIGTERM);
  ASSERT_TRUE(plant.wait(5));
}

// Opens an AF_PACKET socket on interface `dev` of namespace ns (setns in a thread of its own).
int packet_socket_in(const std::string& ns, const std::string& dev) {
  int fd = -1;
  std::thread t([&] {
    const int nsfd = ::open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
    if (nsfd < 0 || ::setns(nsfd, CLONE_NEWNET) != 0) return;
    fd = ::socket(AF_PACKET, SOCK_RAW | SOCK_NONBLOCK, htons(ETH_P_ALL));
    if (fd < 0) return;
    sockaddr_ll ll{};
    ll.sll_family = AF_PACKET;
    ll.sll_protocol = htons(ETH_P_ALL);
    ll.sll_ifindex = static_cast<int>(::if_nametoindex(dev.c_str()));
    if (::bind(fd, reinterpret_cast<sockaddr*>(&ll), sizeof ll) != 0) {
      ::close(fd);
      fd = -1;
    }
    ::close(nsfd);
  });
  t.join();
  return fd;
}

TEST(Network, UnicastPeersOnlyBitIdenticalWithoutAnyMulticastFrame) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  const int D = kDomainBase + 2;
  WorkDir w(h.tag());
  // The workstation side from scenario keys (dds.network), the plant from flags.
  const std::string scn =
      write_scenario(w, "s.yaml", 7.0,
                     "{domain: " + std::to_string(D) + ", transport: udp, network: {interfaces: [" +
                         h.ws_ip() + "], peers: [" + h.robot_ip() + "], multicast: false}}");
  const std::string base = in_process_run(w, scn);
  const int cap = packet_socket_in(h.ws(), h.ws_if());
  ASSERT_GE(cap, 0) << "cannot open a packet socket on the veth";
  std::atomic<bool> stop{false};
  std::atomic<int> udp{0}, multicast{0};
  std::thread sniffer([&] {
    unsigned char buf[65536];
    while (!stop.load()) {
      const ssize_t n = ::recv(cap, buf, sizeof buf, 0);
      if (n <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (n < 34 || buf[12] != 0x08 || buf[13] != 0x00) continue;  // IPv4 only (IPv6 is off)
      if ((buf[30] & 0xF0) == 0xE0 || (buf[0] & 1)) ++multicast;   // 224/4 or a group MAC
      if (buf[23] == 17) ++udp;
    }
  });
  NsProc& plant =
      h.start(h.robot(), "robot",
              plant_args(D, {"--interface", h.robot_ip(), "--peer", h.ws_ip(), "--no-multicast"}),
              w / "plant.log");
  const std::string out = w / "run";
  NsProc& run = h.start(h.ws(), "workstation", run_args(scn, out, {}), out + ".log");
  const bool done = run.wait(60);
  plant.signal(SIGTERM);  // an external plant outlives the run: stop it by its pid
  EXPECT_TRUE(plant.wait(5)) << plant.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  sniffer.join();
  ::close(cap);
  ASSERT_TRUE(done) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output();
  expect_same_run(base, out);
  expect_remote_plant_reported(out, run.output());
  std::printf("veth %s: %d UDP frames, %d multicast frames\n", h.ws_if().c_str(), udp.load(),
              multicast.load());
  EXPECT_GT(udp.load(), 1000) << "the capture did not see the lane's traffic";
  EXPECT_EQ(multicast.load(), 0);
  EXPECT_NE(run.output().find("unicast only"), std::string::npos) << run.output();
  expect_only_veth_and_loopback(h, 1);
}

TEST(Network, DiscoveryServerBitIdenticalAndStopsByItsPid) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  const int D = kDomainBase + 3;
  WorkDir w(h.tag());
  const std::string scn =
      write_scenario(w, "s.yaml", 7.0, "{domain: " + std::to_string(D) + ", transport: udp}");
  const std::string base = in_process_run(w, scn);
  const std::string server = h.robot_ip() + ":11811";
  NsProc& ds =
      h.start(h.robot(), "robot",
              {kFjr, "discovery-server", "--listen", server, "--domain", std::to_string(D)},
              w / "server.log");
  ASSERT_TRUE(wait_for_text(ds, "listening on " + server, 10)) << ds.output();
  NsProc& plant = h.start(
      h.robot(), "robot",
      plant_args(D, {"--interface", h.robot_ip(), "--discovery-server", server}), w / "plant.log");
  const std::string out = w / "run";
  NsProc& run = h.start(
      h.ws(), "workstation",
      run_args(scn, out, {"--interface", h.ws_ip(), "--discovery-server", server}), out + ".log");
  ASSERT_TRUE(run.wait(60)) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output();
  expect_same_run(base, out);
  expect_remote_plant_reported(out, run.output());
  EXPECT_NE(ds.output().find("client joined: fjr-plant-lane0"), std::string::npos) << ds.output();
  // The pid that was started is the one that serves: SIGTERM stops it, nothing is left.
  ds.signal(SIGTERM);
  ASSERT_TRUE(ds.wait(5)) << "the discovery server did not stop on SIGTERM";
  EXPECT_EQ(ds.exit_code(), 0) << ds.output();
  plant.signal(SIGTERM);
  EXPECT_TRUE(plant.wait(5));
}

void loss_case(int domain, int pct, double T) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  WorkDir w(h.tag());
  const std::string scn =
      write_scenario(w, "s.yaml", T,
                     "{domain: " + std::to_string(domain) +
                         ", transport: udp, ready_timeout: 30, step_timeout: 10}");
  const std::string base = in_process_run(w, scn);
  ASSERT_TRUE(h.add_loss(h.ws(), pct)) << "nft rules in the workstation namespace";
  ASSERT_TRUE(h.add_loss(h.robot(), pct)) << "nft rules in the robot namespace";
  std::printf("%s\n", sh_out("ip netns exec " + h.ws() + " nft list ruleset").c_str());
  NsProc& plant = h.start(h.robot(), "robot", plant_args(domain, {"--interface", h.robot_ip()}),
                          w / "plant.log");
  const std::string out = w / "run";
  NsProc& run =
      h.start(h.ws(), "workstation", run_args(scn, out, {"--interface", h.ws_ip()}), out + ".log");
  ASSERT_TRUE(run.wait(200)) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output();
  expect_same_run(base, out);
  expect_remote_plant_reported(out, run.output());
  // The loss really happened: nodes re-sent steps.
  const auto j = nlohmann::json::parse(read_file(fs::path(out) / "summary.json"));
  const auto& nodes = j["transport"]["lanes"][0]["nodes"];
  const std::uint64_t resends = nodes[0]["counters_since_start"]["resends"].get<std::uint64_t>() +
                                nodes[2]["counters_episode"]["resends"].get<std::uint64_t>();
  std::printf("%d %% loss: plant + controller resends %llu\n", pct,
              static_cast<unsigned long long>(resends));
  EXPECT_GT(resends, 0u);
  (void)plant;
}

TEST(Network, FivePercentLossBothWaysBitIdentical) {
  loss_case(kDomainBase + 4, 5, 7.0);
}
TEST(Network, ThirtyPercentLossBothWaysBitIdentical) {
  loss_case(kDomainBase + 5, 30, 1.0);
}

// A kill of the remote plant mid-episode: peer_lost naming role and host within 3 s; the plant
// restarted serves the next episode bit-identically.
void kill_case(int domain, int sig) {
  NetHosts h;
  NETNS_OR_SKIP(h);
  WorkDir w(h.tag());
  // A long episode (30 s simulated), so the kill surely lands mid-episode.
  const std::string scn =
      write_scenario(w, "s.yaml", 30.0, "{domain: " + std::to_string(domain) + ", transport: udp}");
  NsProc* plant = &h.start(h.robot(), "robot", plant_args(domain, {"--interface", h.robot_ip()}),
                           w / "plant.log");
  const std::string out = w / "run";
  NsProc& run =
      h.start(h.ws(), "workstation", run_args(scn, out, {"--interface", h.ws_ip()}), out + ".log");
  ASSERT_TRUE(wait_for_text(run, "/30000\n", 40)) << run.output();  // the first progress line
  const auto t_kill = std::chrono::steady_clock::now();
  plant->signal(sig);
  ASSERT_TRUE(wait_for_text(run, "peer_lost: ", 10)) << run.output();
  const double dt =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_kill).count();
  ASSERT_TRUE(run.wait(20));
  EXPECT_EQ(run.exit_code(), 3) << run.output();
  const std::string log = run.output();
  const auto at = log.find("peer_lost: ");
  const std::string line = log.substr(at, log.find('\n', at) - at);
  std::printf("signal %d: %.3f s to \"%s\"\n", sig, dt, line.c_str());
  EXPECT_LT(dt, 3.0);
  EXPECT_NE(line.find("plant of lane 0"), std::string::npos) << line;
  EXPECT_NE(line.find("host robot"), std::string::npos) << line;
  ASSERT_TRUE(plant->wait(5));

  // Restarted: the next episode is bit-identical to in-process.
  const std::string scn7 =
      write_scenario(w, "s7.yaml", 7.0, "{domain: " + std::to_string(domain) + ", transport: udp}");
  const std::string base = in_process_run(w, scn7);
  plant = &h.start(h.robot(), "robot", plant_args(domain, {"--interface", h.robot_ip()}),
                   w / "plant2.log");
  const std::string out2 = w / "run2";
  NsProc& run2 = h.start(h.ws(), "workstation", run_args(scn7, out2, {"--interface", h.ws_ip()}),
                         out2 + ".log");
  ASSERT_TRUE(run2.wait(60)) << run2.output();
  EXPECT_EQ(run2.exit_code(), 0) << run2.output();
  expect_same_run(base, out2);
}

TEST(Network, SigkillOfRemotePlantIsPeerLostNamingHostThenRestartBitIdentical) {
  kill_case(kDomainBase + 6, SIGKILL);
}
TEST(Network, SigtermOfRemotePlantIsPeerLostNamingHostThenRestartBitIdentical) {
  kill_case(kDomainBase + 7, SIGTERM);
}

// Two lanes whose plants are in two robot namespaces: the same optimum, bit for bit.
TEST(Network, OptimizeTwoLanesWithPlantsInTwoHostsSameOptimumAsInProcess) {
  NetHosts h(2);
  NETNS_OR_SKIP(h);
  const int D = kDomainBase + 8;
  WorkDir w(h.tag());
  const std::string scn =
      write_scenario(w, "s.yaml", 7.0, "{domain: " + std::to_string(D) + ", transport: udp}");
  const std::string base = w / "opt-inproc";
  ASSERT_EQ(run_here({kFjr, "optimize", scn, "--in-process", "--no-plot", "--max-evals", "12",
                      "--out", base},
                     w / "opt-inproc.log"),
            0)
      << read_file(w / "opt-inproc.log");
  for (int lane = 0; lane < 2; ++lane)
    h.start(h.robot(lane), "robot" + std::to_string(lane),
            plant_args(D, {"--interface", h.robot_ip(lane)}, lane),
            w / ("plant" + std::to_string(lane) + ".log"));
  const std::string out = w / "opt";
  NsProc& run =
      h.start(h.ws(), "workstation",
              {kFjr, "optimize", scn, "--lanes", "2", "--external", "plant", "--interface",
               h.ws_ip(0) + "," + h.ws_ip(1), "--no-plot", "--max-evals", "12", "--out", out},
              out + ".log");
  ASSERT_TRUE(run.wait(280)) << run.output();
  EXPECT_EQ(run.exit_code(), 0) << run.output();
  const auto a = nlohmann::json::parse(read_file(fs::path(base) / "summary.json"));
  const auto b = nlohmann::json::parse(read_file(fs::path(out) / "summary.json"));
  EXPECT_EQ(a["optimizer"]["best_gains"], b["optimizer"]["best_gains"]);
  EXPECT_EQ(a["optimizer"]["best_J"], b["optimizer"]["best_J"]);
  EXPECT_EQ(a["optimizer"]["evaluations"], b["optimizer"]["evaluations"]);
  EXPECT_EQ(a["members"], b["members"]);
  EXPECT_TRUE(read_file(fs::path(base) / "history.csv") ==
              read_file(fs::path(out) / "history.csv"));
  std::printf("best J %s, lanes %s\n", b["optimizer"]["best_J"].dump().c_str(),
              b["optimizer"]["lanes"].dump().c_str());
  expect_only_veth_and_loopback(h, 2);
}

}  // namespace
