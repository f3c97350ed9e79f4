// DDS-Security (`fjr security init`, dds.security, --security): every case runs on its own DDS
// domain (kDomainBase + n, loopback only) and is its own ctest test with a TIMEOUT
// (security_tests.cmake); every wait here has its own deadline. Secured discovery takes 1-3 s
// per pair of participants, so the secured scenarios get a 30 s ready timeout.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/dds_runs.hpp"
#include "fjr.h"
#include "fjr/apps/security_init.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

extern char** environ;

namespace {

using namespace fjr;
using namespace fjr::testing;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using SampleInfo = eprosima::fastdds::dds::SampleInfo;

constexpr int kDomainBase = 200;
constexpr int kRestartDomain = 108;  // 200-209 are taken (CONTRIBUTING.md)

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

fs::path work_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("fjr-test-security-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
}

// A fresh security directory for every role.
fs::path make_security(const fs::path& dir) {
  SecurityInitOptions o;
  o.dir = dir.string();
  std::ostringstream log;
  security_init(o, log);
  return dir;
}

// Runs a program (argument vector, no shell) with stdout+stderr into one file; at most
// `seconds`, then SIGKILL and a test failure. Returns the exit code (-1 if killed).
struct Ran {
  int code = -1;
  std::string output;
};
Ran run_program(const std::string& exe, const std::vector<std::string>& args, const fs::path& log,
                double seconds) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<std::string> all = {exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  Ran r;
  if (rc != 0) {
    ADD_FAILURE() << "posix_spawn " << exe << ": " << std::strerror(rc);
    return r;
  }
  const auto t0 = Clock::now();
  int st = 0;
  bool done = false;
  while (!(done = waitpid(pid, &st, WNOHANG) == pid) && since(t0) < seconds)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!done) {
    ADD_FAILURE() << exe << " (pid " << pid << ") did not finish within " << seconds << " s";
    kill(pid, SIGKILL);
    waitpid(pid, &st, 0);
  } else if (WIFEXITED(st)) {
    r.code = WEXITSTATUS(st);
  }
  r.output = slurp(log);
  return r;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n + (!s.empty() && s.back() != '\n');
}

// The paper scenario on domain d, secured by dir (empty: unsecured), with room for the
// slower secured discovery.
Scenario secured(int d, const fs::path& dir, std::int64_t steps = 0) {
  Scenario s = paper(kDomainBase + d);
  if (steps > 0) s.episode.steps = steps;
  s.dds.security = dir.string();
  s.dds.ready_timeout_s = 30;
  return s;
}

// ------------------------------------------------------------------ fjr security init

TEST(Security, InitKeysAreOwnerOnlyKeptOnRerunReplacedWithForce) {
  const fs::path w = work_dir("init");
  const fs::path dir = w / "sec";
  Ran a = run_program(FJR_BINARY, {"security", "init", dir.string()}, w / "init1.log", 30);
  ASSERT_EQ(a.code, 0) << a.output;
  std::vector<fs::path> keys = {dir / "private/identity_ca.key",
                                dir / "private/permissions_ca.key"};
  for (const auto& r : security_roles()) keys.push_back(dir / r / "key.pem");
  std::vector<std::string> before;
  for (const auto& k : keys) {
    struct stat sb {};
    ASSERT_EQ(::stat(k.c_str(), &sb), 0) << k;
    EXPECT_EQ(sb.st_mode & 0777, 0600u) << k;
    before.push_back(slurp(k));
  }
  for (const auto& r : security_roles()) EXPECT_NO_THROW(check_security_files(dir.string(), r));

  Ran b = run_program(FJR_BINARY, {"security", "init", dir.string()}, w / "init2.log", 30);
  ASSERT_EQ(b.code, 0) << b.output;
  for (std::size_t i = 0; i < keys.size(); ++i)
    EXPECT_EQ(slurp(keys[i]), before[i]) << keys[i] << " was overwritten without --force";
  for (const auto& r : security_roles()) EXPECT_NO_THROW(check_security_files(dir.string(), r));

  Ran c =
      run_program(FJR_BINARY, {"security", "init", dir.string(), "--force"}, w / "init3.log", 30);
  ASSERT_EQ(c.code, 0) << c.output;
  for (std::size_t i = 0; i < keys.size(); ++i)
    EXPECT_NE(slurp(keys[i]), before[i]) << keys[i] << " was not replaced with --force";
  for (const auto& r : security_roles()) EXPECT_NO_THROW(check_security_files(dir.string(), r));

  Ran bad = run_program(FJR_BINARY, {"security", "init", (w / "x").string(), "--roles", "pilot"},
                        w / "bad.log", 30);
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(count_lines(bad.output), 1) << bad.output;
  EXPECT_NE(bad.output.find("--roles"), std::string::npos) << bad.output;
  fs::remove_all(w);
}

// Each role's grant lists exactly the topics its participant creates.
TEST(Security, PermissionsGrantEachRoleExactlyItsTopics) {
  const fs::path w = work_dir("grants");
  const fs::path dir = make_security(w / "sec");
  auto section = [&](const std::string& role, const std::string& tag) {
    const std::string x = slurp(dir / role / "permissions.xml");
    const auto a = x.find("<" + tag + ">");
    const auto b = x.find("</" + tag + ">");
    return a == std::string::npos ? std::string() : x.substr(a, b - a);
  };
  auto has = [](const std::string& sec, const char* topic) {
    return sec.find(std::string("<topic>") + topic + "</topic>") != std::string::npos;
  };
  EXPECT_TRUE(has(section("plant", "publish"), topics::state));
  EXPECT_TRUE(has(section("plant", "publish"), topics::result_plant));  // its real-time result
  EXPECT_TRUE(has(section("plant", "subscribe"), topics::command));
  EXPECT_FALSE(has(section("plant", "publish"), topics::command));
  EXPECT_FALSE(has(section("plant", "subscribe"), topics::state));
  EXPECT_TRUE(has(section("controller", "publish"), topics::command));
  EXPECT_FALSE(has(section("controller", "publish"), topics::state));
  for (const char* r : {"plant", "reference", "controller"}) {
    EXPECT_FALSE(has(section(r, "publish"), topics::control)) << r;
    EXPECT_FALSE(has(section(r, "publish"), topics::spec)) << r;
    EXPECT_TRUE(has(section(r, "subscribe"), topics::control)) << r;
  }
  for (const char* r : {"launcher", "optimizer"}) {
    EXPECT_TRUE(has(section(r, "publish"), topics::control)) << r;
    EXPECT_TRUE(has(section(r, "publish"), topics::spec)) << r;
    EXPECT_FALSE(has(section(r, "publish"), topics::command)) << r;
  }
  EXPECT_FALSE(has(section("reference", "publish"), topics::command));
  // The shared topics are split per writer role: each node publishes its own and no other
  // role's, so that one role's certificate cannot pose as another role.
  const std::map<std::string, std::uint8_t> nodes = {{"plant", wire::ROLE_PLANT},
                                                     {"reference", wire::ROLE_REFERENCE},
                                                     {"controller", wire::ROLE_CONTROLLER}};
  for (const auto& [name, role] : nodes)
    for (std::uint8_t other :
         {wire::ROLE_PLANT, wire::ROLE_REFERENCE, wire::ROLE_CONTROLLER, wire::ROLE_OBSERVER}) {
      const bool own = other == role;
      EXPECT_EQ(has(section(name, "publish"), topics::ack_of(other)), own) << name;
      if (const char* st = topics::status_of(other)) {
        EXPECT_EQ(has(section(name, "publish"), st), own) << name;
      }
      if (const char* res = topics::result_of(other)) {
        EXPECT_EQ(has(section(name, "publish"), res), own) << name;
      }
    }
  EXPECT_TRUE(has(section("controller", "publish"), topics::result_controller));
  EXPECT_FALSE(has(section("plant", "publish"), topics::result_controller));
  EXPECT_FALSE(has(section("reference", "publish"), topics::result_controller));
  for (const char* r : {"launcher", "optimizer"})
    for (const char* t : {topics::ack_plant, topics::ack_reference, topics::ack_controller,
                          topics::result_plant, topics::result_controller, topics::status_plant,
                          topics::status_reference, topics::status_controller})
      EXPECT_TRUE(has(section(r, "subscribe"), t)) << r << " " << t;
  // Every grant is signed and names its certificate's subject (check_security_files).
  for (const auto& r : security_roles()) EXPECT_NO_THROW(check_security_files(dir.string(), r));
  fs::remove_all(w);
}

// ------------------------------------------------------------------ secured runs

TEST(Security, SecuredDistributedRunIsBitIdenticalToInProcess) {
  const fs::path w = work_dir("bits");
  const Scenario s = secured(0, make_security(w / "sec"));
  const RunResult a = in_process(s);
  const RunResult b = distributed(s);
  ASSERT_EQ(b.out.members.at(0).status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  std::cout << "secured run: ready " << b.stats.ready_s << " s, loop " << b.stats.loop_wall_s
            << " s for " << b.stats.steps_done << " steps\n";
  fs::remove_all(w);
}

// A stalled handshake (docs/security.md), provoked: the first controller is stopped (SIGSTOP) as
// soon as it is started, so the claim times out. The secured lane starts again and ends like the
// in-process run; the unsecured lane fails with the timeout after one start.
TEST(Security, SecuredLaneWhoseClaimTimesOutStartsAgainAndMatchesInProcess) {
  const fs::path w = work_dir("restart");
  Scenario s = paper(kRestartDomain);
  s.episode.steps = 3000;
  s.dds.security = make_security(w / "sec").string();
  s.dds.ready_timeout_s = 8;
  const RunResult a = in_process(s);
  int controllers = 0;
  LaunchOptions o;
  o.on_spawn = [&](const std::string& node, int pid) {
    if (node == "controller" && controllers++ == 0) kill(pid, SIGSTOP);
  };
  const RunResult b = distributed(s, o);
  ASSERT_EQ(b.out.members.at(0).status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  EXPECT_EQ(controllers, 2);
  EXPECT_EQ(b.stats.starts, 2);
  EXPECT_EQ(b.stats.transport.value("starts", 0), 2);

  Scenario u = s;
  u.dds.security.clear();
  u.dds.ready_timeout_s = 3;
  controllers = 0;
  const RunResult c = distributed(u, o);
  EXPECT_EQ(c.out.members.at(0).status, Status::timeout) << c.out.members[0].reason;
  EXPECT_EQ(controllers, 1);
  EXPECT_EQ(c.stats.starts, 1);
  fs::remove_all(w);
}

// A participant without a certificate on the lane's domain, with a reader on every topic of
// lane 0 and of the status partition (counting matches and samples from other participants)
// and, as a forger, writers of commands and controls.
struct Outsider {
  Outsider(int domain, const std::string& name, bool forger) : p(opts(domain), name, true) {
    // Every partition of lane 0, the runs' scoped ones included (fnmatch patterns).
    const std::string part = lane_partition(0) + "*";
    auto count = [this](const auto&, const SampleInfo& i) { foreign_sample(i); };
    state_r = std::make_unique<Reader<wire::PlantStatePubSubType>>(
        p, topics::state, part, TopicClass::step,
        [this](const wire::PlantState& st, const SampleInfo& i) {
          if (!foreign_sample(i) || !forge) return;
          // The forgery of issue 8: a command with the plant's own header.
          wire::ControlCommand c;
          c.header(st.header());
          c.header().source_role(wire::ROLE_CONTROLLER);
          c.members().resize(st.members().size());
          for (auto& m : c.members()) m.u(1e3);
          std::lock_guard<std::mutex> g(mu);
          copied.push_back(c);
        });
    spec_r = std::make_unique<Reader<wire::EpisodeSpecPubSubType>>(p, topics::spec, part,
                                                                   TopicClass::control, count);
    ack_r = std::make_unique<Reader<wire::AckPubSubType>>(p, topics::ack_controller, part,
                                                          TopicClass::control, count);
    result_r = std::make_unique<Reader<wire::EpisodeResultPubSubType>>(
        p, topics::result_controller, part, TopicClass::control, count);
    ref_r = std::make_unique<Reader<wire::ReferenceSamplePubSubType>>(p, topics::reference, part,
                                                                      TopicClass::stream, count);
    trace_r = std::make_unique<Reader<wire::TraceChunkPubSubType>>(p, topics::trace, part,
                                                                   TopicClass::stream, count);
    status_r = std::make_unique<Reader<wire::LaneStatusPubSubType>>(
        p, topics::status_plant, status_partition() + "*", TopicClass::status, count);
    if (forger) {
      forge = true;
      cmd_w = std::make_unique<Writer<wire::ControlCommandPubSubType>>(p, topics::command, part,
                                                                       TopicClass::step);
      ctl_w = std::make_unique<Writer<wire::ControlPubSubType>>(p, topics::control, part,
                                                                TopicClass::control);
    } else {
      cmd_r = std::make_unique<Reader<wire::ControlCommandPubSubType>>(p, topics::command, part,
                                                                       TopicClass::step, count);
      ctl_r = std::make_unique<Reader<wire::ControlPubSubType>>(p, topics::control, part,
                                                                TopicClass::control, count);
    }
    p.enable();
  }
  ~Outsider() { p.close(); }
  static DdsOptions opts(int domain) {
    DdsOptions o;
    o.domain_id = domain;
    return o;
  }
  bool foreign_sample(const SampleInfo& i) {
    if (i.sample_identity.writer_guid().guidPrefix == p.get()->guid().guidPrefix) return false;
    ++received;
    return true;
  }
  // Matches with other participants' endpoints (the forger's writers have no reader here).
  int matched() const {
    int n = state_r->matched() + spec_r->matched() + ack_r->matched() + result_r->matched() +
            ref_r->matched() + trace_r->matched() + status_r->matched();
    if (cmd_r) n += cmd_r->matched() + ctl_r->matched();
    if (cmd_w) n += cmd_w->matched() + ctl_w->matched();
    return n;
  }
  // Blind forgeries (any nonce, steps 0..n) and SHUTDOWN, plus every header-copied command.
  void flood(std::int64_t k) {
    wire::ControlCommand c;
    c.header().version(kWireProtocolVersion);
    c.header().source_role(wire::ROLE_CONTROLLER);
    c.header().lane(0);
    c.header().run_nonce(0x5eed0000 + static_cast<std::uint64_t>(k));
    c.header().episode(1);
    c.header().step(k);
    c.members().resize(1);
    c.members()[0].u(-1e3);
    cmd_w->write(c);
    wire::Control x;
    x.header(c.header());
    x.header().source_role(wire::ROLE_CLIENT);
    x.kind(wire::CONTROL_SHUTDOWN);
    ctl_w->write(x);
    written += 2;
    std::vector<wire::ControlCommand> cs;
    {
      std::lock_guard<std::mutex> g(mu);
      cs.swap(copied);
    }
    for (auto& cc : cs) {
      cmd_w->write(cc);
      ++written;
      ++copied_sent;
    }
  }

  Participant p;
  std::atomic<long> received{0};
  long written = 0, copied_sent = 0;
  bool forge = false;
  std::mutex mu;
  std::vector<wire::ControlCommand> copied;
  std::unique_ptr<Reader<wire::PlantStatePubSubType>> state_r;
  std::unique_ptr<Reader<wire::EpisodeSpecPubSubType>> spec_r;
  std::unique_ptr<Reader<wire::AckPubSubType>> ack_r;
  std::unique_ptr<Reader<wire::EpisodeResultPubSubType>> result_r;
  std::unique_ptr<Reader<wire::ReferenceSamplePubSubType>> ref_r;
  std::unique_ptr<Reader<wire::TraceChunkPubSubType>> trace_r;
  std::unique_ptr<Reader<wire::LaneStatusPubSubType>> status_r;
  std::unique_ptr<Reader<wire::ControlCommandPubSubType>> cmd_r;
  std::unique_ptr<Reader<wire::ControlPubSubType>> ctl_r;
  std::unique_ptr<Writer<wire::ControlCommandPubSubType>> cmd_w;
  std::unique_ptr<Writer<wire::ControlPubSubType>> ctl_w;
};

// Runs s distributed on another thread while `during` is called every 2 ms.
template <class F>
RunResult run_with(const Scenario& s, F during) {
  RunResult r;
  std::atomic<bool> done{false};
  std::thread t([&] {
    r = distributed(s);
    done = true;
  });
  std::int64_t k = 0;
  while (!done) {
    during(k++);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  t.join();
  return r;
}

TEST(Security, ParticipantWithoutCertificateDiscoversNothingAndResultIsUnchanged) {
  const fs::path w = work_dir("outsider");
  const Scenario s = secured(1, make_security(w / "sec"), 3000);
  const RunResult a = in_process(s);
  Outsider out(s.dds.domain_id, "fjr-test-outsider", false);
  int max_matched = 0;
  const RunResult b =
      run_with(s, [&](std::int64_t) { max_matched = std::max(max_matched, out.matched()); });
  ASSERT_EQ(b.out.members.at(0).status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  EXPECT_EQ(max_matched, 0) << "the outsider matched an endpoint of the secured lane";
  EXPECT_EQ(out.received.load(), 0) << "the outsider received samples of the secured lane";

  // The same outsider against the same lane unsecured sees it (so the counts above can fail).
  Scenario u = s;
  u.dds.security.clear();
  const RunResult c =
      run_with(u, [&](std::int64_t) { max_matched = std::max(max_matched, out.matched()); });
  EXPECT_GT(max_matched, 0);
  EXPECT_GT(out.received.load(), 0);
  fs::remove_all(w);
}

TEST(Security, ForgerWithoutCertificateCannotChangeJ) {
  const fs::path w = work_dir("forger");
  const Scenario s = secured(2, make_security(w / "sec"), 3000);
  const RunResult a = in_process(s);
  Outsider forger(s.dds.domain_id, "fjr-test-forger", true);
  const RunResult b = run_with(s, [&](std::int64_t k) { forger.flood(k % 3000); });
  ASSERT_EQ(b.out.members.at(0).status, Status::ok) << b.out.members[0].reason;
  expect_identical(a, b);
  EXPECT_GT(forger.written, 100);
  EXPECT_EQ(forger.copied_sent, 0) << "the forger read the plant's headers off a secured lane";
  EXPECT_EQ(forger.received.load(), 0);
  EXPECT_EQ(forger.matched(), 0);
  std::cout << "forger wrote " << forger.written << " samples, J " << b.out.members[0].J << "\n";
  fs::remove_all(w);
}

TEST(Security, ReferenceCertificateCannotCreateAControlCommandWriter) {
  const fs::path w = work_dir("acl");
  const fs::path dir = make_security(w / "sec");
  DdsOptions o;
  o.domain_id = kDomainBase + 3;
  o.security = dir.string();
  o.security_role = "reference";
  Participant p(o, "fjr-test-rogue-reference");
  const std::string part = lane_partition(0);
  // What the reference is granted works ...
  EXPECT_NO_THROW(
      (Writer<wire::ReferenceSamplePubSubType>(p, topics::reference, part, TopicClass::stream)));
  // ... the command the plant obeys is refused by access control, and so is any control.
  EXPECT_THROW((Writer<wire::ControlCommandPubSubType>(p, topics::command, part, TopicClass::step)),
               DdsError);
  EXPECT_THROW((Writer<wire::ControlPubSubType>(p, topics::control, part, TopicClass::control)),
               DdsError);
  EXPECT_THROW((Writer<wire::PlantStatePubSubType>(p, topics::state, part, TopicClass::step)),
               DdsError);
  p.close();
  // The plant may read commands but never write them.
  o.security_role = "plant";
  Participant q(o, "fjr-test-rogue-plant");
  EXPECT_NO_THROW((Reader<wire::ControlCommandPubSubType>(
      q, topics::command, part, TopicClass::step,
      [](const wire::ControlCommand&, const SampleInfo&) {})));
  EXPECT_THROW((Writer<wire::ControlCommandPubSubType>(q, topics::command, part, TopicClass::step)),
               DdsError);
  q.close();
  fs::remove_all(w);
}

// A participant with the plant's certificate can write the plant's own topics only: no ack,
// status or result of the reference or the controller (so it cannot pose as a controller nor
// announce a lane of its own), no control, no spec (issue 21).
TEST(Security, PlantCertificateCannotPoseAsAControllerOrALane) {
  const fs::path w = work_dir("plant-poses");
  const fs::path dir = make_security(w / "sec");
  DdsOptions o;
  o.domain_id = kDomainBase + 9;
  o.security = dir.string();
  o.security_role = "plant";
  Participant p(o, "fjr-test-rogue-plant");
  const std::string part = lane_partition(0), status = status_partition();
  EXPECT_NO_THROW((Writer<wire::AckPubSubType>(p, topics::ack_plant, part, TopicClass::control)));
  EXPECT_NO_THROW(
      (Writer<wire::LaneStatusPubSubType>(p, topics::status_plant, status, TopicClass::status)));
  EXPECT_NO_THROW(
      (Writer<wire::EpisodeResultPubSubType>(p, topics::result_plant, part, TopicClass::control)));
  for (const char* t : {topics::ack_reference, topics::ack_controller, topics::ack_observer})
    EXPECT_THROW((Writer<wire::AckPubSubType>(p, t, part, TopicClass::control)), DdsError) << t;
  for (const char* t : {topics::status_reference, topics::status_controller})
    EXPECT_THROW((Writer<wire::LaneStatusPubSubType>(p, t, status, TopicClass::status)), DdsError)
        << t;
  EXPECT_THROW((Writer<wire::EpisodeResultPubSubType>(p, topics::result_controller, part,
                                                      TopicClass::control)),
               DdsError);
  EXPECT_THROW((Writer<wire::TraceChunkPubSubType>(p, topics::trace, part, TopicClass::stream)),
               DdsError);
  EXPECT_THROW((Writer<wire::ControlPubSubType>(p, topics::control, part, TopicClass::control)),
               DdsError);
  EXPECT_THROW((Writer<wire::EpisodeSpecPubSubType>(p, topics::spec, part, TopicClass::control)),
               DdsError);
  p.close();
  fs::remove_all(w);
}

// ------------------------------------------------------------------ bad files: exit 2

// fjr-plant with DIR and `fjr run` of a scenario secured by DIR both stop with exit 2 and one
// line naming `file` and containing `what`.
void expect_refused(const fs::path& w, const fs::path& dir, int domain, const fs::path& file,
                    const std::string& what) {
  Ran n = run_program(
      FJR_PLANT, {"--security", dir.string(), "--domain", std::to_string(kDomainBase + domain)},
      w / "plant.log", 20);
  EXPECT_EQ(n.code, 2) << n.output;
  EXPECT_EQ(count_lines(n.output), 1) << n.output;
  EXPECT_NE(n.output.find(file.string()), std::string::npos) << n.output;
  EXPECT_NE(n.output.find(what), std::string::npos) << n.output;

  const fs::path scn = w / "secured.yaml";
  spit(scn, slurp(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml") +
                "\ndds:\n  domain: " + std::to_string(kDomainBase + domain) +
                "\n  security: " + dir.string() + "\n");
  Ran r = run_program(FJR_BINARY, {"run", scn.string(), "--no-plot", "--out", (w / "out").string()},
                      w / "run.log", 30);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_EQ(count_lines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
  std::cout << "refused: " << n.output;
}

TEST(Security, TamperedPermissionsFileExits2NamingIt) {
  const fs::path w = work_dir("tampered");
  const fs::path dir = make_security(w / "sec");
  const fs::path f = dir / "plant" / "permissions.p7s";
  std::string t = slurp(f);
  // One byte of the signed text: the plant would also publish control commands.
  const auto pos = t.find("<topic>fjr/plant_state</topic>");
  ASSERT_NE(pos, std::string::npos);
  t[pos + std::strlen("<topic>fjr/plant_")] = 'X';
  spit(f, t);
  expect_refused(w, dir, 4, f, "does not verify against the permissions CA");
  fs::remove_all(w);
}

TEST(Security, ExpiredCertificateExits2NamingIt) {
  const fs::path w = work_dir("expired");
  const fs::path dir = make_security(w / "sec");
  const fs::path cert = dir / "plant" / "cert.pem";
  // The right CA and subject, valid from two days ago until yesterday.
  issue_certificate((dir / "identity_ca.pem").string(), (dir / "private/identity_ca.key").string(),
                    "fjr plant", cert.string(), (dir / "plant" / "key.pem").string(), -2 * 86400,
                    -86400);
  expect_refused(w, dir, 5, cert, "certificate expired on");
  fs::remove_all(w);
}

TEST(Security, CertificateFromAnotherCaExits2NamingIt) {
  const fs::path w = work_dir("otherca");
  const fs::path dir = make_security(w / "sec");
  const fs::path other = make_security(w / "other");
  for (const char* f : {"cert.pem", "key.pem"})
    fs::copy_file(other / "plant" / f, dir / "plant" / f, fs::copy_options::overwrite_existing);
  expect_refused(w, dir, 6, dir / "plant" / "cert.pem", "not issued by the identity CA");
  fs::remove_all(w);
}

TEST(Security, MissingKeyExits2NamingIt) {
  const fs::path w = work_dir("missing");
  const fs::path dir = make_security(w / "sec");
  fs::remove(dir / "plant" / "key.pem");
  expect_refused(w, dir, 7, dir / "plant" / "key.pem", "missing");
  fs::remove_all(w);
}

// ------------------------------------------------------------------ fjr optimize

nlohmann::json optimizer_of(const fs::path& out) {
  std::ifstream f(out / "summary.json");
  if (!f) {
    ADD_FAILURE() << "no " << (out / "summary.json");
    return {};
  }
  return nlohmann::json::parse(f)["optimizer"];
}

// fjr-forger (next to fjr) in the background, its output in a file (stderr in FILE.err);
// stopped by its pid.
struct Background {
  pid_t pid = -1;
  fs::path log;
  Background(const std::vector<std::string>& args, const fs::path& out) : log(out) {
    const std::string exe = (fs::path(FJR_BINARY).parent_path() / "fjr-forger").string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // Fast DDS logs on stderr from threads of its own: a file of its own, so that it never
    // splits the forger's lines.
    const std::string err = log.string() + ".err";
    posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> all = {exe};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) ADD_FAILURE() << "posix_spawn " << exe << ": " << std::strerror(rc);
    const auto t0 = Clock::now();
    while (slurp(log).find("fjr-forger: ready") == std::string::npos && since(t0) < 30)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ~Background() {
    if (pid <= 0) return;
    kill(pid, SIGTERM);
    const auto t0 = Clock::now();
    int st = 0;
    while (waitpid(pid, &st, WNOHANG) != pid) {
      if (since(t0) > 10) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
};

// A secured `fjr optimize` with two fake lanes on the plant's certificate (one announcing lane 7,
// one lane 0 with another pid; each answers claims, specs and starts as every role its grant
// allows, which is the plant only): the optimiser ignores them and ends at the in-process optimum
// bit for bit.
TEST(Security, SecuredOptimizationIgnoresFakeLanesOnThePlantCertificate) {
  const fs::path w = work_dir("optimize");
  const fs::path dir = make_security(w / "sec");
  const fs::path scn = w / "secured.yaml";
  spit(scn, slurp(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r0.1.yaml") +
                "\ndds:\n  domain: " + std::to_string(kDomainBase + 8) +
                "\n  ready_timeout: 30\n  security: " + dir.string() + "\n");
  Ran ip = run_program(
      FJR_BINARY,
      {"optimize", scn.string(), "--in-process", "--no-plot", "--out", (w / "in-process").string()},
      w / "in-process.log", 120);
  ASSERT_EQ(ip.code, 0) << ip.output;
  const std::string domain = std::to_string(kDomainBase + 8);
  Background f7({"--domain", domain, "--security", dir.string(), "--role", "plant", "--mode",
                 "fake-lane", "--lane", "7", "--seconds", "500"},
                w / "forger7.log");
  Background f0({"--domain", domain, "--security", dir.string(), "--role", "plant", "--mode",
                 "fake-lane", "--lane", "0", "--pid", "1", "--seconds", "500"},
                w / "forger0.log");
  for (const Background* f : {&f7, &f0}) {
    const std::string out = slurp(f->log);
    ASSERT_NE(out.find("fjr-forger: ready"), std::string::npos) << out;
    // Its grant: the plant's own topics, nothing of another role.
    EXPECT_NE(out.find("fjr-forger: writes fjr/ack/plant"), std::string::npos) << out;
    EXPECT_NE(out.find("fjr-forger: writes fjr/lane_status/plant"), std::string::npos) << out;
    for (const char* t : {"fjr/ack/controller", "fjr/ack/reference", "fjr/lane_status/controller",
                          "fjr/lane_status/reference", "fjr/episode_result/controller"})
      EXPECT_NE(out.find(std::string("fjr-forger: refused ") + t), std::string::npos) << out;
  }
  // Fast DDS 2.9 can leave one pair's handshake stalled for good (docs/security.md, "A stalled
  // handshake"), and `fjr optimize` does not start a lane again: a stalled pair of the lane ends
  // the run with exit 3 ("reference of lane 0 never announced", or "no Ack(ready) from the
  // reference, controller" in every one of its three tries: seen once), and a stalled pair of the
  // optimiser and the lane-7 fake leaves that fake unheard (lane_status_other_lanes 0; seen in
  // 2 of 5 runs here). Such a run is made once more; any other failure, and a second one, fail.
  Ran d;
  nlohmann::json b;
  for (int attempt = 0; attempt < 2; ++attempt) {
    d = run_program(FJR_BINARY,
                    {"optimize", scn.string(), "--no-plot", "--out", (w / "dds").string()},
                    w / "dds.log", 420);
    if (d.code == 3 && (d.output.find("never announced") != std::string::npos ||
                        d.output.find("no Ack(ready)") != std::string::npos))
      continue;
    if (d.code != 0) break;
    b = optimizer_of(w / "dds");
    if (b.contains("ignored") && b["ignored"].value("lane_status_other_lanes", 0) > 0) break;
    std::cout << "attempt " << attempt + 1 << ": the lane-7 fake was not heard (a stalled "
              << "handshake)\n";
  }
  ASSERT_EQ(d.code, 0) << d.output;
  const auto a = optimizer_of(w / "in-process");
  // The fakes were heard (secured: they authenticated) and ignored.
  ASSERT_TRUE(b.contains("ignored")) << b.dump(1);
  EXPECT_GT(b["ignored"]["lane_status_other_lanes"].get<int>(), 0) << b["ignored"].dump();
  EXPECT_GT(b["ignored"]["lane_status_foreign"].get<int>(), 0) << b["ignored"].dump();
  EXPECT_NE(b["best_J"].get<double>(), 0.123456789);
  EXPECT_TRUE(same_bits(a["best_J"].get<double>(), b["best_J"].get<double>()))
      << a["best_J"] << " vs " << b["best_J"];
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_TRUE(same_bits(a["best_gains"][i].get<double>(), b["best_gains"][i].get<double>()));
  EXPECT_EQ(a["evaluations"], b["evaluations"]);
  EXPECT_EQ(slurp(w / "in-process" / "history.csv"), slurp(w / "dds" / "history.csv"));
  std::cout << "in-process " << a["wall_s"] << " s, secured lane " << b["wall_s"] << " s, "
            << b["episodes"] << " episodes, best_J " << b["best_J"] << ", ignored "
            << b["ignored"].dump() << "\n";
  fs::remove_all(w);
}

}  // namespace
