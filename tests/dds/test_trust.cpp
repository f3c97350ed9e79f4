// The lane's trust boundary through the real node binaries (docs/wire.md, "Who a lane obeys"):
// a foreign participant that copies headers off the wire cannot stop a run nor change its
// result; two nodes of one role on a free lane are refused, both named; two runs on one domain
// and lane do not see each other; a lane is the processes the launcher started (issue 21):
// foreign claim answers, status and acks are ignored and counted, and the claim and the spec
// are re-sent about 10 times a second however often answers come. Each test on its own DDS
// domain.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "dds_runs.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjrPubSubTypes.h"

using namespace fjr;
using namespace fjr::testing;

namespace {

constexpr int kDomainBase = 210;

// fjr-forger as a child (more flags in `extra`); it names its GUID prefix and then says it is
// ready (its participant is enabled).
struct Forger {
  pid_t pid = -1;
  std::string prefix;
  Forger(int domain, const std::string& mode, double seconds,
         const std::vector<std::string>& extra = {}) {
    int fd[2];
    if (pipe(fd) != 0) return;
    std::vector<std::string> args = {
        find_node("fjr-forger"), "--domain", std::to_string(domain), "--mode", mode, "--seconds",
        std::to_string(seconds)};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid = fork();
    if (pid == 0) {
      dup2(fd[1], 1);
      close(fd[0]);
      close(fd[1]);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fd[1]);
    // Its lines up to "fjr-forger: ready" (a forger that fails closes the pipe: EOF).
    std::string line;
    char c;
    while (read(fd[0], &c, 1) == 1) {
      if (c != '\n') {
        line += c;
        continue;
      }
      const std::string tag = "GUID prefix ";
      if (auto i = line.find(tag); i != std::string::npos) prefix = line.substr(i + tag.size());
      if (line == "fjr-forger: ready") break;
      line.clear();
    }
    close(fd[0]);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let it be discovered
  }
  ~Forger() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
    }
  }
};

}  // namespace

TEST(Trust, ForeignShutdownDoesNotStopTheRun) {
  Scenario s = paper(kDomainBase + 0);
  Forger f(s.dds.domain_id, "shutdown", 60);
  ASSERT_EQ(f.prefix.size(), 24u);
  expect_identical(in_process(s), distributed(s));
}

// A forger copying headers onto `topic` ("command" | "state") during the run: every member ends
// `rejected`, the reason names the forged type (`what`) and the forger's GUID prefix.
void expect_forgery_rejected(int domain, const char* topic, const std::string& what) {
  Scenario s = paper(domain);
  Forger f(s.dds.domain_id, topic, 60);
  ASSERT_EQ(f.prefix.size(), 24u);
  const RunResult d = distributed(s);
  ASSERT_FALSE(d.out.members.empty());
  for (const auto& m : d.out.members) {
    EXPECT_EQ(m.status, Status::rejected) << m.reason;
    EXPECT_NE(m.reason.find("forged " + what), std::string::npos) << m.reason;
    EXPECT_NE(m.reason.find(f.prefix), std::string::npos) << m.reason;
  }
}

TEST(Trust, ForgedControlCommandEndsTheEpisodeRejectedNamingTheWriter) {
  expect_forgery_rejected(kDomainBase + 1, "command", "ControlCommand");
}

TEST(Trust, ForgedPlantStateEndsTheEpisodeRejectedNamingTheWriter) {
  expect_forgery_rejected(kDomainBase + 2, "state", "PlantState");
}

TEST(Trust, SecondPlantOnAFreeLaneIsRefusedNamingBoth) {
  const int domain = kDomainBase + 3;
  const std::vector<std::string> args = {"--lane", "0", "--domain", std::to_string(domain)};
  pid_t pgid = 0;
  std::vector<Child> cs =
      start_lane_nodes({"plant", "plant", "reference", "controller"}, args, pgid);
  std::string error;
  Status st = Status::ok;
  {
    DdsOptions dds;
    dds.domain_id = domain;
    Participant p(dds, "test-client", true);
    LaneClient client(p, 0);
    p.enable();
    // All four nodes start together, but under load the second plant can answer well after
    // the other three: a settle window of 5 s (default 0.25 s) lets it be seen, so the test
    // proves the refusal rather than the start-up race.
    Timeouts t;
    t.claim_settle_s = 5.0;
    ClaimResult r = client.claim(t);
    st = r.status;
    error = r.error;
  }
  stop_children(cs, pgid, 0.0);
  EXPECT_EQ(st, Status::rejected) << error;
  EXPECT_NE(error.find("2 plant nodes"), std::string::npos) << error;
  EXPECT_NE(error.find("pid " + std::to_string(cs[0].pid)), std::string::npos) << error;
  EXPECT_NE(error.find("pid " + std::to_string(cs[1].pid)), std::string::npos) << error;
}

TEST(Trust, TwoRunsOnOneDomainAndLaneGiveTheirSoloBits) {
  Scenario s0 = paper(kDomainBase + 4);
  Scenario s1 = s0;
  s1.episode.hold = Hold::affine;
  s1.episode.members[0].gains = Gains{3.0, -650.0, 1400.0, 24.0};
  RunResult d0, d1;
  std::thread t0([&] { d0 = distributed(s0, LaunchOptions{}); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::thread t1([&] { d1 = distributed(s1, LaunchOptions{}); });
  t0.join();
  t1.join();
  expect_identical(in_process(s0), d0);
  expect_identical(in_process(s1), d1);
}

// A lane node exits with code 0 only when its owner shuts it down; a stop signal ends it
// cleanly with 128 + the signal, which the launchers name (never "exited with code 0").
TEST(Trust, OnlyTheOwnersShutdownExitsZeroAStopSignalExits128PlusIt) {
  const int domain = kDomainBase + 5;
  const std::vector<std::string> args = {"--lane", "0", "--domain", std::to_string(domain)};
  pid_t pgid = 0;
  std::vector<Child> cs = start_lane_nodes({"plant", "reference", "controller"}, args, pgid);
  {
    DdsOptions dds;
    dds.domain_id = domain;
    Participant p(dds, "test-client", true);
    LaneClient client(p, 0);
    p.enable();
    const ClaimResult r = client.claim(Timeouts{});
    EXPECT_TRUE(r.ok()) << r.error;
    kill(cs[0].pid, SIGTERM);  // the plant
    std::vector<Child> plant{cs[0]};
    wait_all(plant, 10.0);
    cs[0] = plant[0];
    client.shutdown_lane();  // the owner's Control(shutdown): the other two
    std::vector<Child> rest{cs[1], cs[2]};
    wait_all(rest, 10.0);
    cs[1] = rest[0];
    cs[2] = rest[1];
  }
  stop_children(cs, pgid, 0.0);
  ASSERT_TRUE(WIFEXITED(cs[0].status)) << describe_exit(cs[0]);
  EXPECT_EQ(WEXITSTATUS(cs[0].status), 128 + SIGTERM);
  EXPECT_NE(describe_exit(cs[0]).find("plant node (lane 0, pid " + std::to_string(cs[0].pid) +
                                      ") was stopped by signal 15 (SIGTERM)"),
            std::string::npos)
      << describe_exit(cs[0]);
  EXPECT_EQ(describe_exit_during_episode(cs[0], 0).find("exited with code 0"), std::string::npos);
  for (int i : {1, 2}) {
    ASSERT_TRUE(WIFEXITED(cs[i].status)) << describe_exit(cs[i]);
    EXPECT_EQ(WEXITSTATUS(cs[i].status), 0) << describe_exit(cs[i]);
  }
}

// A foreign participant that answers every claim of lane 0 as all three roles ("host=H;pid=P",
// its own pid) made every `fjr run` fail ("2 plant nodes answer ... refused"). The launcher
// claims the pids it started: the foreign answers are ignored and counted, the run gives its
// solo bits.
TEST(Trust, ForeignClaimAnswersDoNotFailTheRun) {
  Scenario s = paper(kDomainBase + 6);
  Forger f(s.dds.domain_id, "claim-answer", 60, {"--lane", "0"});
  ASSERT_EQ(f.prefix.size(), 24u);
  // The forger answers only the claims it sees: it must discover the launcher's new
  // participant within the claim's settle window, which under load it sometimes does not
  // (CI, session 6: 0 answers counted). Up to three runs, until one of them met the answers;
  // every run must give the solo bits.
  RunResult d;
  const RunResult ref = in_process(s);
  for (int run = 1; run <= 3; ++run) {
    d = distributed(s);
    ASSERT_FALSE(d.out.members.empty());
    EXPECT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
    expect_identical(ref, d);
    if (d.stats.transport.at("ignored").at("claim_answers").get<int>() > 0) break;
    std::cout << "run " << run << ": no forged answer reached the claim\n";
  }
  const nlohmann::json& ig = d.stats.transport.at("ignored");
  EXPECT_GT(ig.at("claim_answers").get<int>(), 0) << ig.dump();
  EXPECT_NE(ig.at("first_writer").get<std::string>().find(f.prefix), std::string::npos)
      << ig.dump();
  std::cout << "ignored: " << ig.dump() << "\n";
}

// Forged LaneStatus (host 'evil', pid 1, version 'evil'), Ack(busy) answers to the claim and
// progress acks 5 s apart on the controller's clock, all at once during a run: the run ends
// with its solo bits, the transport record of summary.json names the nodes the launcher
// started (their pids), has no foreign text and the true step time; the forgeries are counted.
TEST(Trust, ForgedStatusBusyAndProgressAcksLeaveTheRecordCleanAndJUnchanged) {
  Scenario s = paper(kDomainBase + 7);
  Forger st(s.dds.domain_id, "status", 60, {"--lane", "0"});
  Forger busy(s.dds.domain_id, "busy", 60, {"--lane", "0"});
  Forger prog(s.dds.domain_id, "progress", 60);
  for (const Forger* f : {&st, &busy, &prog}) ASSERT_EQ(f->prefix.size(), 24u);
  std::map<std::string, int> pids;
  LaunchOptions lo;
  lo.on_spawn = [&](const std::string& node, int pid) { pids[node] = pid; };
  // The busy forger answers only the claims it sees: the launcher's new participant must be
  // discovered within the claim's 0.25 s settle window, which under load it sometimes is not.
  // Up to three runs, until one of them met the busy answers.
  RunResult d;
  const RunResult ref = in_process(s);
  for (int run = 1; run <= 3; ++run) {
    d = distributed(s, lo);
    ASSERT_FALSE(d.out.members.empty());
    EXPECT_EQ(d.out.members[0].status, Status::ok) << d.out.members[0].reason;
    expect_identical(ref, d);
    if (d.stats.transport.at("ignored").at("claim_answers").get<int>() > 0) break;
    std::cout << "run " << run << ": no busy answer reached the claim\n";
  }
  const nlohmann::json& t = d.stats.transport;
  const std::string text = t.dump();
  EXPECT_EQ(text.find("evil"), std::string::npos) << text;
  ASSERT_EQ(t.at("nodes").size(), 3u) << text;
  for (const auto& n : t.at("nodes")) {
    const std::string role = n.at("role");
    ASSERT_TRUE(n.at("pid").is_number()) << text;
    EXPECT_EQ(n.at("pid").get<int>(), pids[role]) << role << ": " << text;
    EXPECT_EQ(n.at("host").get<std::string>(), host_name()) << text;
  }
  ASSERT_TRUE(t.at("step_time_us").is_object()) << text;
  EXPECT_LT(t.at("step_time_us").at("p99").get<double>(), 1e5) << text;  // a forged one: 5e6
  const nlohmann::json& ig = t.at("ignored");
  EXPECT_GT(ig.at("claim_answers").get<int>(), 0) << ig.dump();  // the busy answers
  EXPECT_GT(ig.at("acks").get<int>(), 0) << ig.dump();           // the progress acks
  EXPECT_GT(ig.at("watcher").get<int>(), 0) << ig.dump();        // status and progress
  std::cout << "step time " << t.at("step_time_us").dump() << ", ignored " << ig.dump() << "\n";
}

// While the client waits (the claim's settle window; a ready barrier that waits for an observer
// that never comes), every answer wakes it; the claim and the spec still go out at most about
// 10 times a second (ResendPacer), and the nodes' answers to them stay as few.
TEST(Trust, ClaimAndSpecAreSentAboutTenTimesASecondWhileWaiting) {
  const int domain = kDomainBase + 8;
  const std::vector<std::string> args = {"--lane", "0", "--domain", std::to_string(domain)};
  pid_t pgid = 0;
  std::vector<Child> cs = start_lane_nodes({"plant", "reference", "controller"}, args, pgid);
  std::atomic<long> claimed_acks{0}, ready_acks{0};
  ClientSent after_claim, after_run;
  double claim_s = 0, wait_s = 0;
  EpisodeOutcome out;
  {
    DdsOptions dds;
    dds.domain_id = domain;
    Participant p(dds, "test-client", true);
    LaneClient client(p, 0);
    // The nodes' answers, counted on the client's participant.
    std::vector<std::unique_ptr<Reader<wire::AckPubSubType>>> acks;
    for (std::uint8_t r : topics::kNodeRoles)
      acks.push_back(std::make_unique<Reader<wire::AckPubSubType>>(
          p, topics::ack_of(r), lane_partition(0), TopicClass::control,
          [&](const wire::Ack& a, const eprosima::fastdds::dds::SampleInfo&) {
            if (a.kind() == wire::ACK_CLAIMED) ++claimed_acks;
            if (a.kind() == wire::ACK_READY) ++ready_acks;
          }));
    p.enable();
    auto t0 = std::chrono::steady_clock::now();
    const ClaimResult r = client.claim(Timeouts{}, fail_when_a_child_exits(cs));
    claim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(r.ok()) << r.error;
    after_claim = client.sent();
    ClientRunOptions o;
    o.timeouts.ready_s = 2.0;
    o.observers = 1;  // nobody: the barrier waits its whole timeout
    o.trace_every = 0;
    o.check = fail_when_a_child_exits(cs);
    t0 = std::chrono::steady_clock::now();
    out = client.run(paper(domain).episode, {}, o);
    wait_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    after_run = client.sent();
    client.shutdown_lane();
    wait_all(cs, 5.0);
    for (auto& a : acks) a.reset();
    p.close();
  }
  stop_children(cs, pgid, 0.0);
  ASSERT_FALSE(out.members.empty());
  EXPECT_EQ(out.members[0].status, Status::timeout) << out.members[0].reason;
  EXPECT_NE(out.members[0].reason.find("observers"), std::string::npos) << out.members[0].reason;
  const std::uint64_t specs = after_run.specs - after_claim.specs;
  std::printf(
      "RATE claim: %llu claims, %ld Ack(claimed) in %.3f s; ready barrier: %llu specs, "
      "%ld Ack(ready) in %.3f s\n",
      static_cast<unsigned long long>(after_claim.claims), claimed_acks.load(), claim_s,
      static_cast<unsigned long long>(specs), ready_acks.load(), wait_s);
  // About 10 a second: at most one per 0.1 s and the first (a little slack for the clock).
  EXPECT_GE(after_claim.claims, 2u);
  EXPECT_LE(static_cast<double>(after_claim.claims), claim_s * 10 + 2);
  EXPECT_LE(claimed_acks.load(), 3 * static_cast<long>(after_claim.claims) + 3);
  EXPECT_GE(specs, 15u);  // it is re-sent all along
  EXPECT_LE(static_cast<double>(specs), wait_s * 10 + 2);
  EXPECT_LE(ready_acks.load(), 3 * static_cast<long>(specs) + 3);
  EXPECT_EQ(after_run.claims, after_claim.claims);  // claimed once
}
