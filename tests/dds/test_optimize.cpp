// `fjr optimize` over DDS (lanes of node processes + the fjr-optimizer node, started by the
// launcher) against `fjr optimize --in-process`: the same answer, bit for bit, also when a lane
// dies mid-run or the run is interrupted and resumed. Each case runs the real R = 10 (or
// R = 0.1) optimisation on its own DDS domain id (kDomainBase + n, loopback-only: the nodes'
// default participant); each is its own ctest test with a TIMEOUT (gtest discovery), and
// every wait here has its own deadline. Signals go only to pids this test started (the
// launcher) or to the launcher's own children (read from its output, checked via /proc).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kDomainBase = 180;
constexpr double kR10Optimum = 5.222066886061166;  // tests/data/paper_values.json
constexpr double kR01Optimum = 0.7569812640632146;
// What the R = 10 optimisation ends at, in-process and over DDS (docs/benchmarks.md, "The
// optimisation"): the continuous J of its best gains.
constexpr double kR10Found = 5.222066875170208;

std::string scenario(const std::string& name) {
  return std::string(FJR_SOURCE_ROOT) + "/scenarios/" + name;
}

fs::path work_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("fjr-test-optimize-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A child process (the fjr launcher) with stdout and stderr in files.
struct Proc {
  pid_t pid = -1;
  std::string out, err;
  int status = -1;
  bool done = false;
};

Proc start(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag) {
  Proc p;
  p.out = (dir / (tag + ".out")).string();
  p.err = (dir / (tag + ".err")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> all = {FJR_BINARY};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&p.pid, FJR_BINARY, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) ADD_FAILURE() << "posix_spawn " << FJR_BINARY << ": " << std::strerror(rc);
  return p;
}

// fjr-forger (tests/dds/fjr_forger.cpp, next to the fjr binary) as a child, its output in a
// file; returns once it printed "fjr-forger: ready" (its participant is enabled), at most 20 s.
Proc start_forger(const std::vector<std::string>& args, const fs::path& dir,
                  const std::string& tag);

bool poll(Proc& p) {
  if (p.done || p.pid <= 0) return p.done;
  int st = 0;
  if (waitpid(p.pid, &st, WNOHANG) == p.pid) {
    p.done = true;
    p.status = st;
  }
  return p.done;
}

// Waits at most `seconds`; on the deadline the launcher gets SIGTERM then SIGKILL (its
// children follow: PR_SET_PDEATHSIG) and the test fails. Returns the exit code, -1 if none.
int finish(Proc& p, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!poll(p) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!p.done) {
    ADD_FAILURE() << "fjr (pid " << p.pid << ") did not finish within " << seconds << " s";
    kill(p.pid, SIGTERM);
    const auto until2 = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!poll(p) && std::chrono::steady_clock::now() < until2)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!p.done) {
      kill(p.pid, SIGKILL);
      waitpid(p.pid, &p.status, 0);
      p.done = true;
    }
    return -1;
  }
  return WIFEXITED(p.status) ? WEXITSTATUS(p.status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Proc start_forger(const std::vector<std::string>& args, const fs::path& dir,
                  const std::string& tag) {
  const std::string exe = (fs::path(FJR_BINARY).parent_path() / "fjr-forger").string();
  Proc p;
  p.out = (dir / (tag + ".out")).string();
  p.err = (dir / (tag + ".err")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&p.pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    ADD_FAILURE() << "posix_spawn " << exe << ": " << std::strerror(rc);
    return p;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (slurp(p.out).find("fjr-forger: ready") == std::string::npos &&
         std::chrono::steady_clock::now() < until && !poll(p))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_NE(slurp(p.out).find("fjr-forger: ready"), std::string::npos) << slurp(p.err);
  return p;
}

int history_rows(const fs::path& dir) {
  std::ifstream f(dir / "history.csv");
  int n = 0;
  std::string line;
  while (std::getline(f, line)) ++n;
  return n > 0 ? n - 1 : 0;
}

// Waits until `pred` holds or `seconds` pass (false) or the process ended (false).
template <class F>
bool wait_for(Proc& p, double seconds, F pred) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) return true;
    if (poll(p)) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

pid_t parent_of(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto r = s.rfind(')');
  if (r == std::string::npos) return -1;
  std::istringstream is(s.substr(r + 2));
  char state = 0;
  pid_t ppid = -1;
  is >> state >> ppid;
  return ppid;
}

std::vector<pid_t> children_of(pid_t parent) {
  std::vector<pid_t> v;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string n = e.path().filename().string();
    if (n.empty() || !std::all_of(n.begin(), n.end(), ::isdigit)) continue;
    const pid_t pid = std::stoi(n);
    if (parent_of(pid) == parent) v.push_back(pid);
  }
  return v;
}

// "fjr: lane L on domain D (...): started plant P, reference R, controller C"
std::optional<pid_t> lane_node_pid(const std::string& err_file, int lane, const std::string& role) {
  const std::string text = slurp(err_file);
  const std::regex re("fjr: lane " + std::to_string(lane) + " on domain [0-9]+ .*started.*" + role +
                      " ([0-9]+)");
  std::smatch m;
  if (std::regex_search(text, m, re)) return static_cast<pid_t>(std::stol(m[1].str()));
  return std::nullopt;
}

json summary(const fs::path& dir) {
  std::ifstream f(dir / "summary.json");
  if (!f) {
    ADD_FAILURE() << "no " << (dir / "summary.json");
    return json::object();
  }
  return json::parse(f);
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_gains(const json& a, const json& b) {
  ASSERT_TRUE(a.contains("best_gains") && b.contains("best_gains"));
  ASSERT_EQ(a["best_gains"].size(), 4u);
  ASSERT_EQ(b["best_gains"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_TRUE(same_bits(a["best_gains"][i].get<double>(), b["best_gains"][i].get<double>()))
        << "gain " << i << ": " << a["best_gains"][i] << " vs " << b["best_gains"][i];
  EXPECT_TRUE(same_bits(a["best_J"].get<double>(), b["best_J"].get<double>()));
}

std::string diagnostics(const Proc& p) {
  std::string e = slurp(p.err);
  // The progress bar rewrites one line with \r: keep the other lines.
  std::string out;
  std::istringstream is(e);
  std::string line;
  while (std::getline(is, line)) {
    const auto r = line.rfind('\r');
    out += (r == std::string::npos ? line : line.substr(r + 1)) + "\n";
  }
  return "--- stdout\n" + slurp(p.out) + "--- stderr\n" + out;
}

// The in-process optimisation: the baseline every distributed run must equal bit for bit.
json in_process(const std::string& scn, const fs::path& dir) {
  Proc p = start({"optimize", scenario(scn), "--in-process", "--no-plot", "--out",
                  (dir / "in-process").string()},
                 dir, "in-process");
  const int rc = finish(p, 120);
  EXPECT_EQ(rc, 0) << diagnostics(p);
  return summary(dir / "in-process")["optimizer"];
}

std::vector<std::string> distributed_args(const std::string& scn, int domain, int lanes,
                                          const fs::path& out) {
  return {"optimize",
          scenario(scn),
          "--no-plot",
          "--domain",
          std::to_string(kDomainBase + domain),
          "--lanes",
          std::to_string(lanes),
          "--out",
          out.string()};
}

TEST(Optimize, R10OneLaneEqualsInProcessAndFindsTheOptimum) {
  const fs::path dir = work_dir("r10-1lane");
  const json ip = in_process("paper_r10.yaml", dir);
  Proc p = start(distributed_args("paper_r10.yaml", 0, 1, dir / "dds"), dir, "dds");
  ASSERT_EQ(finish(p, 150), 0) << diagnostics(p);
  const json s = summary(dir / "dds");
  const json& o = s["optimizer"];
  EXPECT_EQ(o["mode"], "distributed");  // how the optimisation ran
  EXPECT_EQ(s["mode"], "continuous");   // the members: the best gains in continuous mode
  EXPECT_EQ(s["status"], "ok");
  const double Jc = o["best_J_continuous"].get<double>();
  EXPECT_LT(std::abs(Jc - kR10Optimum) / kR10Optimum, 1e-5) << "best_J_continuous " << Jc;
  expect_same_gains(o, ip);
  EXPECT_EQ(o["episodes"], ip["episodes"]);
  EXPECT_EQ(o["evaluations"], ip["evaluations"]);
  // Every evaluation, bit for bit (17 significant digits in the CSV).
  EXPECT_EQ(slurp((dir / "dds" / "history.csv").string()),
            slurp((dir / "in-process" / "history.csv").string()));
  std::cout << "in-process " << ip["wall_s"] << " s, distributed (1 lane) " << o["wall_s"] << " s, "
            << o["episodes"] << " episodes, best_J_continuous " << Jc << "\n";
  fs::remove_all(dir);
}

// Some evaluations in, signal `sig` to the `role` node of lane 1 (a child of our launcher): the
// launcher names the node, lane, pid and how it ended (`how`), the optimiser re-runs the lost
// episode on lane 0, and the answer is the in-process one.
void one_of_two_lanes_stops(int domain, const char* role, int sig, const std::string& how) {
  const fs::path dir = work_dir(std::string("r10-") + role + "-" + std::to_string(sig));
  const json ip = in_process("paper_r10.yaml", dir);
  Proc p = start(distributed_args("paper_r10.yaml", domain, 2, dir / "dds"), dir, "dds");
  ASSERT_TRUE(wait_for(p, 60, [&] { return history_rows(dir / "dds") >= 200; })) << diagnostics(p);
  const auto node = lane_node_pid(p.err, 1, role);
  ASSERT_TRUE(node.has_value()) << diagnostics(p);
  ASSERT_EQ(parent_of(*node), p.pid) << "pid " << *node << " is not our launcher's child";
  const int rows_at_kill = history_rows(dir / "dds");
  ASSERT_EQ(kill(*node, sig), 0);
  ASSERT_EQ(finish(p, 150), 0) << diagnostics(p);
  const json s = summary(dir / "dds");
  const json& o = s["optimizer"];
  EXPECT_EQ(s["status"], "ok");
  expect_same_gains(o, ip);
  EXPECT_EQ(o["lanes"], 1) << "lane 1 should be dead at the end";
  const std::string err = diagnostics(p);
  EXPECT_NE(
      err.find(std::string(role) + " node (lane 1, pid " + std::to_string(*node) + ") " + how),
      std::string::npos)
      << err;
  EXPECT_NE(err.find("lane 1 failed"), std::string::npos) << err;
  EXPECT_NE(err.find("re-running an episode on lane 0"), std::string::npos) << err;
  EXPECT_EQ(slurp((dir / "dds" / "history.csv").string()),
            slurp((dir / "in-process" / "history.csv").string()));
  std::cout << "signal " << sig << " to the " << role << " of lane 1 after " << rows_at_kill
            << " history rows; best J " << o["best_J"] << " (in-process " << ip["best_J"] << ")\n";
  fs::remove_all(dir);
}

TEST(Optimize, KillingOneOfTwoLanesGivesTheSameAnswer) {
  one_of_two_lanes_stops(1, "plant", SIGKILL, "was killed by signal 9");
}

// A lane node stopped by SIGTERM ends cleanly but with code 143, and the launcher names it.
TEST(Optimize, SigtermOfALaneNodeIsNamedAndGivesTheSameAnswer) {
  one_of_two_lanes_stops(7, "controller", SIGTERM,
                         "was stopped by signal 15 (SIGTERM) (it exited cleanly with code 143)");
}

TEST(Optimize, InterruptedAndResumedEndsWithTheSameGains) {
  const fs::path dir = work_dir("r10-resume");
  const json ip = in_process("paper_r10.yaml", dir);
  const fs::path out = dir / "dds";
  Proc p = start(distributed_args("paper_r10.yaml", 2, 1, out), dir, "dds");
  ASSERT_TRUE(wait_for(p, 60, [&] { return history_rows(out) >= 300; })) << diagnostics(p);
  const std::vector<pid_t> kids = children_of(p.pid);
  EXPECT_EQ(kids.size(), 4u) << "3 lane nodes and fjr-optimizer";
  ASSERT_EQ(kill(p.pid, SIGINT), 0);
  const int rc = finish(p, 30);
  EXPECT_EQ(rc, 130) << diagnostics(p);  // 128 + SIGINT: interrupted, not a lost node (3)
  for (pid_t k : kids) EXPECT_NE(kill(k, 0), 0) << "child " << k << " outlived the launcher";
  const json s1 = summary(out);
  EXPECT_EQ(s1["status"], "timeout");
  EXPECT_NE(s1["optimizer"].value("reason", std::string()).find("interrupted"), std::string::npos);
  const int rows1 = history_rows(out);
  EXPECT_LT(s1["optimizer"]["evaluations"].get<int>(), ip["evaluations"].get<int>())
      << "interrupted too late";

  Proc r = start({"optimize", scenario("paper_r10.yaml"), "--no-plot", "--domain",
                  std::to_string(kDomainBase + 2), "--lanes", "1", "--resume", out.string()},
                 dir, "resume");
  ASSERT_EQ(finish(r, 150), 0) << diagnostics(r);
  const json s2 = summary(out);
  EXPECT_EQ(s2["status"], "ok");
  expect_same_gains(s2["optimizer"], ip);
  EXPECT_EQ(s2["optimizer"]["evaluations"], ip["evaluations"]);
  EXPECT_GT(s2["optimizer"]["cached_evaluations"].get<int>(), 0);
  EXPECT_LT(s2["optimizer"]["episodes"].get<int>(), ip["episodes"].get<int>());
  std::cout << "interrupted after " << rows1 << " history rows; resumed with "
            << s2["optimizer"]["episodes"] << " episodes (uninterrupted: " << ip["episodes"]
            << ")\n";
  fs::remove_all(dir);
}

TEST(Optimize, R01TwoLanesEqualsInProcessAndFindsTheOptimum) {
  const fs::path dir = work_dir("r01");
  const json ip = in_process("paper_r0.1.yaml", dir);
  const double Jip = ip["best_J_continuous"].get<double>();
  EXPECT_LT(std::abs(Jip - kR01Optimum) / kR01Optimum, 1e-5)
      << "in-process best_J_continuous " << Jip;
  Proc p = start(distributed_args("paper_r0.1.yaml", 3, 2, dir / "dds"), dir, "dds");
  ASSERT_EQ(finish(p, 120), 0) << diagnostics(p);
  const json o = summary(dir / "dds")["optimizer"];
  const double Jc = o["best_J_continuous"].get<double>();
  EXPECT_LT(std::abs(Jc - kR01Optimum) / kR01Optimum, 1e-5) << "best_J_continuous " << Jc;
  expect_same_gains(o, ip);
  EXPECT_EQ(o["lanes"], 2);
  fs::remove_all(dir);
}

TEST(Optimize, RunsDuringAnOptimisationOnItsDomainChangeNeitherResult) {
  // Lanes are scoped per launcher (their own partitions, nodes owned by their launcher): two
  // `fjr run` on the domain and lane of a running `fjr optimize` finish with their solo bits,
  // and the optimisation with the in-process answer.
  const fs::path dir = work_dir("run-during");
  const json ip = in_process("paper_r10.yaml", dir);
  Proc solo = start({"run", scenario("paper_r10.yaml"), "--in-process", "--no-plot", "--out",
                     (dir / "run-ip").string()},
                    dir, "run-ip");
  ASSERT_EQ(finish(solo, 60), 0) << diagnostics(solo);
  const double Jsolo = summary(dir / "run-ip")["members"][0]["J"].get<double>();
  const fs::path out = dir / "dds";
  Proc p = start(distributed_args("paper_r10.yaml", 6, 1, out), dir, "dds");
  ASSERT_TRUE(wait_for(p, 60, [&] { return history_rows(out) >= 10; })) << diagnostics(p);
  for (int k = 0; k < 2; ++k) {
    const std::string tag = "run" + std::to_string(k);
    Proc r = start({"run", scenario("paper_r10.yaml"), "--no-plot", "--domain",
                    std::to_string(kDomainBase + 6), "--out", (dir / tag).string()},
                   dir, tag);
    ASSERT_EQ(finish(r, 60), 0) << diagnostics(r);
    const double J = summary(dir / tag)["members"][0]["J"].get<double>();
    EXPECT_TRUE(same_bits(J, Jsolo)) << tag << ": J " << J << " vs solo " << Jsolo;
  }
  EXPECT_FALSE(poll(p)) << "the optimisation ended while the runs went on: " << diagnostics(p);
  ASSERT_EQ(finish(p, 150), 0) << diagnostics(p);
  expect_same_gains(summary(out)["optimizer"], ip);
  fs::remove_all(dir);
}

// A lane is whoever `fjr optimize` started, nothing else (issue 21): a foreign participant
// announcing lane 7 as all three roles, and another announcing lane 0 with another pid, both
// answering claims, specs and starts with J = 0.123456789, are ignored and counted; the
// optimisation ends at the real optimum, bit for bit the in-process one.
TEST(Optimize, FakeLanesAreIgnoredAndTheRealOptimumIsFound) {
  const fs::path dir = work_dir("fake-lanes");
  const json ip = in_process("paper_r10.yaml", dir);
  const std::string domain = std::to_string(kDomainBase + 8);
  Proc f7 =
      start_forger({"--domain", domain, "--mode", "fake-lane", "--lane", "7", "--seconds", "120"},
                   dir, "forger7");
  Proc f0 = start_forger(
      {"--domain", domain, "--mode", "fake-lane", "--lane", "0", "--pid", "1", "--seconds", "120"},
      dir, "forger0");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // their status is out
  // The fake lane 0 answers the claim only once it has matched the optimiser's new participant,
  // which against the fakes' long-lived participants often waits for their next announcement
  // (about 3 s; docs/fast_dds.md): the claim window is 5 s here (the optimiser's test hook
  // FJR_TEST_CLAIM_SETTLE_S; 1 in 3 runs missed the 0.25 s default). A run that still misses it is
  // made once more; the fakes run on (120 s).
  setenv("FJR_TEST_CLAIM_SETTLE_S", "5", 1);
  int rc = -1;
  std::optional<Proc> p;
  for (int attempt = 0; attempt < 2; ++attempt) {
    p.emplace(start(distributed_args("paper_r10.yaml", 8, 1, dir / "dds"), dir, "dds"));
    rc = finish(*p, 150);
    if (rc != 0) break;
    const json s = summary(dir / "dds");
    if (s["optimizer"].contains("ignored") &&
        s["optimizer"]["ignored"].value("claim_answers", 0) > 0)
      break;
    std::cout << "attempt " << attempt + 1 << ": the fake lane 0 did not answer the claim\n";
  }
  unsetenv("FJR_TEST_CLAIM_SETTLE_S");
  for (Proc* f : {&f7, &f0}) {
    kill(f->pid, SIGTERM);
    finish(*f, 20);
  }
  ASSERT_EQ(rc, 0) << diagnostics(*p);
  const json s = summary(dir / "dds");
  const json& o = s["optimizer"];
  EXPECT_EQ(s["status"], "ok");
  expect_same_gains(o, ip);
  EXPECT_TRUE(same_bits(o["best_J_continuous"].get<double>(), kR10Found)) << o["best_J_continuous"];
  EXPECT_NE(o["best_J"].get<double>(), 0.123456789);
  EXPECT_EQ(slurp((dir / "dds" / "history.csv").string()),
            slurp((dir / "in-process" / "history.csv").string()));
  EXPECT_EQ(slurp((dir / "dds" / "history.csv").string()).find("0.123456789"), std::string::npos);
  // Counted: lane 7's status (a lane not asked for), lane 0's fake status (not the pid started)
  // and its answers to the claim.
  ASSERT_TRUE(o.contains("ignored")) << o.dump(1);
  const json& ig = o["ignored"];
  EXPECT_GT(ig["lane_status_other_lanes"].get<int>(), 0) << ig.dump();
  EXPECT_GT(ig["lane_status_foreign"].get<int>(), 0) << ig.dump();
  EXPECT_GT(ig["claim_answers"].get<int>(), 0) << ig.dump();
  const std::string err = diagnostics(*p);
  EXPECT_NE(err.find("lane(s) 0\n"), std::string::npos) << err;
  EXPECT_NE(err.find("ignoring the lane status of the plant of lane 7"), std::string::npos) << err;
  EXPECT_NE(err.find("sample(s) ignored from participants that are not the lanes' nodes"),
            std::string::npos)
      << err;
  std::cout << "fake lanes: best_J_continuous " << o["best_J_continuous"] << ", ignored "
            << ig.dump() << "\n";
  fs::remove_all(dir);
}

TEST(Optimize, NoLaneLeftIsAClearError) {
  // One lane whose plant is killed: no lane is left, the run stops with exit code 3 and says so.
  const fs::path dir = work_dir("nolane");
  const fs::path out = dir / "dds";
  Proc p = start(distributed_args("paper_r10.yaml", 4, 1, out), dir, "dds");
  ASSERT_TRUE(wait_for(p, 60, [&] { return history_rows(out) >= 20; })) << diagnostics(p);
  const auto plant = lane_node_pid(p.err, 0, "plant");
  ASSERT_TRUE(plant.has_value());
  ASSERT_EQ(parent_of(*plant), p.pid);
  ASSERT_EQ(kill(*plant, SIGKILL), 0);
  EXPECT_EQ(finish(p, 60), 3) << diagnostics(p);
  const json s = summary(out);
  EXPECT_EQ(s["status"], "peer_lost");
  EXPECT_NE(s["optimizer"].value("reason", std::string()).find("no live lane"), std::string::npos)
      << s.dump(1);
  const std::string err = diagnostics(p);
  EXPECT_NE(err.find("plant of lane 0"), std::string::npos) << err;
  fs::remove_all(dir);
}

TEST(Optimize, KillingTheOptimizerFailsNamingItAndLeavesNothing) {
  // kill -9 of fjr-optimizer mid-run: the launcher names it, exits 3, and stops every lane.
  const fs::path dir = work_dir("killopt");
  const fs::path out = dir / "dds";
  Proc p = start(distributed_args("paper_r10.yaml", 5, 1, out), dir, "dds");
  ASSERT_TRUE(wait_for(p, 60, [&] { return history_rows(out) >= 30; })) << diagnostics(p);
  const std::regex re("started fjr-optimizer ([0-9]+)");
  std::smatch m;
  const std::string text = slurp(p.err);
  ASSERT_TRUE(std::regex_search(text, m, re)) << diagnostics(p);
  const pid_t opt = static_cast<pid_t>(std::stol(m[1].str()));
  ASSERT_EQ(parent_of(opt), p.pid) << "pid " << opt << " is not our launcher's child";
  const auto plant = lane_node_pid(p.err, 0, "plant");
  ASSERT_TRUE(plant.has_value());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(kill(opt, SIGKILL), 0);
  EXPECT_EQ(finish(p, 30), 3) << diagnostics(p);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(took, 10.0) << "the launcher took " << took << " s to notice";
  const std::string err = diagnostics(p);
  EXPECT_NE(err.find("fjr-optimizer"), std::string::npos) << err;
  EXPECT_NE(kill(*plant, 0), 0) << "the lane's plant outlived the launcher";
  std::cout << "launcher ended " << took << " s after the optimiser was killed\n";
  fs::remove_all(dir);
}

}  // namespace
