// The lane's trust boundary through the real node binaries (lane.hpp, "Ownership and pinned
// peers"): a foreign participant that copies headers off the wire cannot stop a run nor change
// its result; two nodes of one role on a free lane are refused, both named; two runs on one
// domain and lane do not see each other. Each test on its own DDS domain.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "dds_runs.hpp"
#include "fjr/cosim/children.hpp"
#include "fjr/cosim/lane.hpp"
#include "fjr/cosim/launcher.hpp"

using namespace fjr;
using namespace fjr::testing;

namespace {

constexpr int kDomainBase = 210;

// fjr-forger as a child; its first line names its GUID prefix.
struct Forger {
  pid_t pid = -1;
  std::string prefix;
  Forger(int domain, const std::string& mode, double seconds) {
    int fd[2];
    if (pipe(fd) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fd[1], 1);
      close(fd[0]);
      close(fd[1]);
      const std::string exe = find_node("fjr-forger");
      const std::string d = std::to_string(domain), s = std::to_string(seconds);
      execl(exe.c_str(), exe.c_str(), "--domain", d.c_str(), "--mode", mode.c_str(), "--seconds",
            s.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fd[1]);
    std::string line;
    char c;
    while (read(fd[0], &c, 1) == 1 && c != '\n') line += c;
    close(fd[0]);
    const std::string tag = "GUID prefix ";
    if (auto i = line.find(tag); i != std::string::npos) prefix = line.substr(i + tag.size());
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
    ClaimResult r = client.claim(Timeouts{});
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
