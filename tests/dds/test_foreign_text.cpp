// Foreign text never breaks the record (issue 21, item 3): while `fjr run` runs the paper
// scenario over DDS, a foreign participant on its domain announces lane 0's plant on every status
// partition with a host and a version of foreign text (every 20 ms) and answers every claim it
// sees with Ack(BUSY) whose detail is foreign text. The bytes ff fe made `fjr run` exit 3 with
// "[json.exception.type_error.316] invalid UTF-8 byte" and no summary. Now summary.json is
// written, is valid UTF-8 without a control character, and the run either ends ok with the
// in-process J bit for bit (the foreign samples were ignored, or the claim was settled before
// the forger's answer came) or ends rejected ("lane 0 is busy") with the foreign text replaced.
// Two kinds of text: bytes that are not UTF-8 (a reader may drop such a sample before it gets
// here) and valid UTF-8 carrying a newline, a terminal escape and a right-to-left override,
// which no decoding check drops.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/core/text.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/runtime/runners.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

extern char** environ;

namespace fs = std::filesystem;
using namespace fjr;

namespace {

constexpr int kDomain = 221;

// The foreign participant: status announcements and busy answers with `text`.
class Forger {
 public:
  Forger(const std::string& text, bool answer_claims)
      : text_(text),
        answer_claims_(answer_claims),
        p_(options(), "fjr-foreign-text", true),
        status_w_(p_, topics::status_plant, "fjr.status*", TopicClass::status),
        ack_w_(p_, topics::ack_plant, "fjr.lane.*", TopicClass::control),
        ctl_r_(p_, topics::control, "fjr.lane.*", TopicClass::control,
               [this](const wire::Control& c, const eprosima::fastdds::dds::SampleInfo&) {
                 if (!answer_claims_ || c.kind() != wire::CONTROL_CLAIM) return;
                 wire::Ack a;
                 auto h = c.header();
                 h.source_role(wire::ROLE_PLANT);
                 a.header(h);
                 a.kind(wire::ACK_BUSY);
                 a.detail(text_);
                 ack_w_.write(a);
                 ++busy_sent;
               }) {
    p_.enable();
    announcer_ = std::thread([this] {
      while (!stop_) {
        wire::LaneStatus s;
        s.header(make_header(wire::ROLE_PLANT, EpisodeKey{0, 0, 0}, -1));
        s.state(wire::LANE_IDLE);
        s.pid(1);
        s.host(text_);
        s.version(text_);
        status_w_.write(s);
        ++statuses_sent;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
  }
  ~Forger() {
    stop_ = true;
    announcer_.join();
  }
  std::atomic<int> busy_sent{0}, statuses_sent{0};

 private:
  static DdsOptions options() {
    DdsOptions o;
    o.domain_id = kDomain;
    return o;
  }
  std::string text_;
  bool answer_claims_ = true;
  Participant p_;
  Writer<wire::LaneStatusPubSubType> status_w_;
  Writer<wire::AckPubSubType> ack_w_;
  Reader<wire::ControlPubSubType> ctl_r_;
  std::atomic<bool> stop_{false};
  std::thread announcer_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

// `fjr run SCENARIO --no-plot --out DIR --domain D`; its exit code, or -1 after 120 s (then it
// is killed: its nodes follow by PR_SET_PDEATHSIG).
int run_fjr(const fs::path& out, std::string& err) {
  const std::string scn = std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml";
  std::vector<std::string> args = {FJR_BINARY, "run",        scn,        "--no-plot",
                                   "--out",    out.string(), "--domain", std::to_string(kDomain)};
  const std::string err_path = (out.parent_path() / (out.filename().string() + ".err")).string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, FJR_BINARY, &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    ADD_FAILURE() << "posix_spawn " << FJR_BINARY << ": " << std::strerror(rc);
    return -1;
  }
  int st = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      ADD_FAILURE() << "fjr run did not finish within 120 s";
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  err = slurp(err_path);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Every string value of j is safe text (valid UTF-8, no control character); names the first
// that is not.
std::string unsafe_string(const nlohmann::json& j, const std::string& at = "") {
  if (j.is_string()) {
    const auto p = text_problem(j.get<std::string>());
    return p ? at + ": " + *p : "";
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (auto r = unsafe_string(it.value(), at + "." + it.key()); !r.empty()) return r;
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      if (auto r = unsafe_string(j[i], at + "[" + std::to_string(i) + "]"); !r.empty()) return r;
  }
  return "";
}

struct Case {
  const char* name;
  std::string text;
  bool answer_claims;  // false: status announcements only, the run must end ok
};

class ForeignText : public ::testing::TestWithParam<Case> {};

TEST_P(ForeignText, NeverBreaksOrFakesTheSummary) {
  const fs::path dir =
      fs::temp_directory_path() / ("fjr_foreign_text_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  const double J_in_process = run_in_process(s.episode).members.at(0).J;
  int busy = 0, statuses = 0;
  std::string err;
  int rc = 0;
  const fs::path out = dir / "run";
  {
    Forger forger(GetParam().text, GetParam().answer_claims);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    rc = run_fjr(out, err);
    busy = forger.busy_sent;
    statuses = forger.statuses_sent;
  }
  std::printf("exit %d; the forger sent %d statuses and %d busy answers\n", rc, statuses, busy);
  EXPECT_GT(statuses, 10);
  ASSERT_TRUE(fs::exists(out / "summary.json")) << "exit " << rc << ": " << err;
  const std::string text = slurp(out / "summary.json");
  nlohmann::json j;
  ASSERT_NO_THROW(j = nlohmann::json::parse(text)) << text;  // throws on bytes that are not UTF-8
  EXPECT_EQ(unsafe_string(j), "");
  const std::string status = j["status"];
  const auto& m = j["members"][0];
  if (!GetParam().answer_claims) {
    EXPECT_EQ(status, "ok") << text;
  }
  if (status == "ok") {
    std::printf("hosts in the summary: %s\n", j["transport"]["lanes"][0]["hosts"].dump().c_str());
    EXPECT_EQ(rc, 0);
    EXPECT_EQ(m["J"].get<double>(), J_in_process);  // bit for bit: nothing foreign was applied
  } else {
    // The forged answer reached the claim: the run is refused ("busy", or two plants), the
    // foreign text replaced.
    EXPECT_EQ(status, "rejected") << text;
    EXPECT_EQ(rc, 2);
    const std::string reason = m["reason"];
    EXPECT_TRUE(reason.find("lane 0 is busy") != std::string::npos ||
                reason.find("2 plant nodes answer on lane 0") != std::string::npos)
        << reason;
    EXPECT_NE(reason.find("\xEF\xBF\xBD"), std::string::npos) << reason;  // U+FFFD
    std::printf("reason: %s\n", reason.c_str());
  }
  // The log (fjr's stderr, its nodes' too): no raw foreign byte, no escape sequence.
  EXPECT_EQ(err.find('\xff'), std::string::npos) << err;
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << err;
  EXPECT_EQ(err.find("\xE2\x80\xAE"), std::string::npos) << err;
  std::error_code ec;
  fs::remove_all(dir, ec);
}

INSTANTIATE_TEST_SUITE_P(Dds, ForeignText,
                         ::testing::Values(Case{"NotUtf8", "\xff\xfe", true},
                                           Case{"ControlCharacters",
                                                "evil\n\x1b[31mred\xE2\x80\xAE"
                                                "txt",
                                                true},
                                           Case{"NotUtf8StatusOnly", "\xff\xfe", false}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.name);
                         });

}  // namespace
