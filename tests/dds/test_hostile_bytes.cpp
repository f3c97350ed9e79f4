// Hostile bytes (issue 21): no sample from the wire can crash an fjr process or change a result.
// A stranger (fjr-raw-flood, tests/dds/fjr_raw_flood.cpp) answers every fjr reader it discovers
// with raw payloads under the reader's own topic, type name and partitions: a bad encapsulation
// (the 4 bytes 01 00 00 00 that used to abort fjr-controller), a boolean byte of 2 in an
// EpisodeSpec (which used to abort fjr-plant), bodies cut short, lengths of 0xffffffff, strings
// that are not UTF-8. Every run must end with the bits of a run without it, and the nodes'
// malformed counters must show the drops. Own DDS domains 165..168; every wait is bounded; only
// our own children are stopped, by pid.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "dds_runs.hpp"
#include "fjr/apps/security_init.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/wire/wire_check.hpp"
#include "wire_samples.hpp"

using namespace fjr;
using namespace fjr::testing;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr int kDomainBase = 165;

fs::path work_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("fjr-hostile-" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A program as our child, stdout and stderr into `log`; wait() bounds it by `seconds` (then
// SIGKILL and -1).
struct Program {
  pid_t pid = -1;
  fs::path log;
  Program(const std::string& exe, const std::vector<std::string>& args, fs::path log_file)
      : log(std::move(log_file)) {
    pid = fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv{const_cast<char*>(exe.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(exe.c_str(), argv.data());
      _exit(127);
    }
  }
  int wait(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int st = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (waitpid(pid, &st, WNOHANG) == pid) {
        pid = -1;
        return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pid = -1;
    ADD_FAILURE() << log << " still running after " << seconds << " s: killed";
    return -1;
  }
  ~Program() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// fjr-raw-flood on `domain` until stop(): its report (samples sent, writers, matched readers).
struct Flood {
  Program p;
  explicit Flood(int domain, const fs::path& dir, std::vector<std::string> extra = {})
      : p(find_node("fjr-raw-flood"), args(domain, std::move(extra)), dir / "flood.log") {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  static std::vector<std::string> args(int domain, std::vector<std::string> extra) {
    std::vector<std::string> a = {"--domain", std::to_string(domain), "--seconds", "300"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
  // Ends it (SIGTERM: it reports and exits) and returns its report.
  std::string stop() {
    if (p.pid > 0) kill(p.pid, SIGTERM);
    EXPECT_EQ(p.wait(30), 0);
    return slurp(p.log);
  }
  // Raw samples it sent, and the topics whose writer matched at least one reader.
  static std::uint64_t sent(const std::string& report) {
    std::smatch m;
    return std::regex_search(report, m, std::regex("sent ([0-9]+) raw samples")) ? std::stoull(m[1])
                                                                                 : 0;
  }
  static std::set<std::string> matched_topics(const std::string& report) {
    std::set<std::string> t;
    const std::regex re("(fjr/[a-z_/]+)\\[([0-9]+)\\]");
    for (std::sregex_iterator it(report.begin(), report.end(), re), end; it != end; ++it)
      if (std::stoi((*it)[2]) > 0) t.insert((*it)[1]);
    return t;
  }
};

// The malformed count of a node's last lane status (the lane's summary.json transport entry).
std::uint64_t node_malformed(const LaunchStats& st, const std::string& role) {
  for (const auto& n : st.transport.value("nodes", json::array()))
    if (n.value("role", "") == role)
      return n["counters_since_start"].value("malformed", std::uint64_t{0});
  return 0;
}

}  // namespace

// The decode path itself, without DDS: every hostile payload of every type is refused (by the
// guarded decoder or by the wire's rules), none throws, and every valid sample passes.
template <class PST>
void expect_dropped(const WireSample& w) {
  auto decode = [](const std::string& bytes, bool& ok) {
    GuardedType<PST> t;
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(p.data, bytes.data(), bytes.size());
    p.length = static_cast<std::uint32_t>(bytes.size());
    typename PST::type s;
    ok = t.deserialize(&p, &s) && wire::sample_defect(s) == nullptr;
  };
  bool ok = false;
  decode(w.valid, ok);
  EXPECT_TRUE(ok) << w.type_name << ": the valid sample was refused";
  for (std::size_t i = 0; i < w.hostile.size(); ++i) {
    EXPECT_NO_THROW(decode(w.hostile[i], ok)) << w.type_name << " payload " << i;
    EXPECT_FALSE(ok) << w.type_name << ": hostile payload " << i << " was accepted";
  }
}

TEST(HostileBytes, EveryHostilePayloadOfEveryTypeIsDroppedWithoutAThrow) {
  const auto all = wire_samples();
  ASSERT_EQ(all.size(), 9u);
  expect_dropped<wire::EpisodeSpecPubSubType>(all[0]);
  expect_dropped<wire::ControlPubSubType>(all[1]);
  expect_dropped<wire::AckPubSubType>(all[2]);
  expect_dropped<wire::PlantStatePubSubType>(all[3]);
  expect_dropped<wire::ControlCommandPubSubType>(all[4]);
  expect_dropped<wire::ReferenceSamplePubSubType>(all[5]);
  expect_dropped<wire::EpisodeResultPubSubType>(all[6]);
  expect_dropped<wire::TraceChunkPubSubType>(all[7]);
  expect_dropped<wire::LaneStatusPubSubType>(all[8]);
}

// The run of `fjr run` (this test process is the launcher, its nodes are the real programs)
// while the flood answers every reader of the launcher and of the three nodes.
TEST(HostileBytes, RawSamplesOnEveryTopicLeaveTheRunItsSoloBitsAndAreCounted) {
  const fs::path dir = work_dir("run");
  Scenario s = paper(kDomainBase + 0);
  const RunResult solo = in_process(s);
  Flood flood(s.dds.domain_id, dir);
  const RunResult d = distributed(s);
  const std::string report = flood.stop();
  expect_identical(solo, d);
  EXPECT_GT(Flood::sent(report), 1000u) << report;
  // Every topic of the lane (each of the nine types; acks, status and results per writer role)
  // had a reader that the flood reached.
  const auto matched = Flood::matched_topics(report);
  for (const std::string t :
       {"fjr/episode_spec", "fjr/control", "fjr/ack/", "fjr/plant_state", "fjr/control_command",
        "fjr/reference_sample", "fjr/episode_result/", "fjr/trace", "fjr/lane_status/"}) {
    bool reached = false;
    for (const auto& m : matched) reached = reached || m.rfind(t, 0) == 0;
    EXPECT_TRUE(reached) << t << " never matched:\n" << report;
  }
  for (const char* role : {"plant", "reference", "controller"})
    EXPECT_GT(node_malformed(d.stats, role), 0u) << role << ": " << d.stats.transport.dump();
}

// `fjr optimize` (the optimiser and its lane's nodes as processes) under the flood: the same
// optimum, bit for bit, as in one process.
TEST(HostileBytes, RawSamplesDuringAnOptimisationLeaveItsOptimumBits) {
  const fs::path dir = work_dir("optimize");
  const std::string fjr = find_node("fjr");
  const std::string scn = std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml";
  Program ip(fjr, {"optimize", scn, "--in-process", "--no-plot", "--out", (dir / "ip").string()},
             dir / "ip.log");
  ASSERT_EQ(ip.wait(300), 0) << slurp(dir / "ip.log");
  Flood flood(kDomainBase + 1, dir);
  Program o(fjr,
            {"optimize", scn, "--no-plot", "--domain", std::to_string(kDomainBase + 1), "--lanes",
             "1", "--out", (dir / "dds").string()},
            dir / "dds.log");
  const int rc = o.wait(400);
  const std::string report = flood.stop();
  ASSERT_EQ(rc, 0) << slurp(dir / "dds.log");
  const json a = json::parse(slurp(dir / "ip" / "summary.json"))["optimizer"];
  const json b = json::parse(slurp(dir / "dds" / "summary.json"))["optimizer"];
  EXPECT_TRUE(same_bits(a["best_J"].get<double>(), b["best_J"].get<double>()))
      << a["best_J"] << " vs " << b["best_J"];
  EXPECT_GT(Flood::sent(report), 1000u) << report;
  EXPECT_NE(slurp(dir / "dds.log").find("malformed"), std::string::npos)
      << "no process logged a drop";
}

// Under DDS-Security a stranger holding the plant's certificate may write what a plant writes
// (acks, status, states, results): its raw samples there are dropped and the run keeps its bits.
TEST(HostileBytes, RawSamplesWithThePlantCertificateLeaveASecuredRunItsSoloBits) {
  const fs::path dir = work_dir("secured");
  SecurityInitOptions so;
  so.dir = (dir / "sec").string();
  std::ostringstream log;
  security_init(so, log);
  Scenario s = paper(kDomainBase + 2);
  s.dds.security = so.dir;
  s.dds.ready_timeout_s = 30;
  const RunResult solo = in_process(s);
  Flood flood(s.dds.domain_id, dir, {"--security", so.dir, "--security-role", "plant"});
  // Fast DDS 2.9 can leave one pair's handshake stalled for good (docs/security.md, "A stalled
  // handshake"): a stalled flood-controller pair leaves the controller nothing to drop. Such a
  // run is made once more, with new nodes and so new handshakes.
  RunResult d;
  for (int attempt = 0; attempt < 2; ++attempt) {
    d = distributed(s);
    if (node_malformed(d.stats, "controller") > 0) break;
  }
  const std::string report = flood.stop();
  expect_identical(solo, d);
  const auto matched = Flood::matched_topics(report);
  EXPECT_FALSE(matched.empty()) << "the plant's certificate reached no reader:\n" << report;
  EXPECT_EQ(matched.count(topics::command), 0u) << "a plant certificate wrote commands";
  EXPECT_EQ(matched.count(topics::ack_controller), 0u) << "a plant certificate wrote as controller";
  EXPECT_GT(node_malformed(d.stats, "controller"), 0u) << d.stats.transport.dump();
}

// fjr-listen (the observer of docker/secure.yaml) subscribes to every writer it discovers: with
// a run to listen to and the flood answering its readers, it too drops what does not decode.
TEST(HostileBytes, RawSamplesDoNotStopTheListener) {
  const fs::path dir = work_dir("listen");
  Scenario s = paper(kDomainBase + 3);
  Flood flood(s.dds.domain_id, dir);
  Program l(find_node("fjr-listen"),
            {"--domain", std::to_string(s.dds.domain_id), "--seconds", "8"}, dir / "listen.log");
  const RunResult d = distributed(s);
  EXPECT_EQ(l.wait(60), 0) << slurp(dir / "listen.log");
  flood.stop();
  expect_identical(in_process(s), d);
  EXPECT_NE(slurp(dir / "listen.log").find("fjr-listen: dropped"), std::string::npos)
      << slurp(dir / "listen.log");
}
