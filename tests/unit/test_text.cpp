// Safe text (core/fjr/core/text.hpp): what a peer or a user put into a string reaches
// summary.json, the logs and the plot titles as valid UTF-8 without control characters, bounded;
// and summary.json is written whatever its strings hold.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "fjr/core/text.hpp"
#include "fjr/runtime/output.hpp"

namespace fs = std::filesystem;
using namespace fjr;

namespace {

const std::string kFffd = "\xEF\xBF\xBD";  // U+FFFD
const std::string kEllipsis = "\xE2\x80\xA6";

TEST(SafeText, KeepsValidTextUnchanged) {
  for (const std::string& s : {std::string(), std::string("paper_r10"),
                               std::string("every: thing \"quoted\""), std::string("$\\frac{$"),
                               std::string("\xC2\xB5s \xE2\x89\xA5 caf\xC3\xA9 \xF0\x9F\x98\x80"),
                               std::string("\xEF\xBF\xBD")}) {
    EXPECT_EQ(safe_text(s), s);
    EXPECT_FALSE(text_problem(s)) << *text_problem(s);
  }
}

TEST(SafeText, ReplacesEveryByteThatIsNotUtf8) {
  EXPECT_EQ(safe_text("\xff\xfe"), kFffd + kFffd);  // the LaneStatus host of the issue
  EXPECT_EQ(safe_text("a\xff"
                      "b"),
            "a" + kFffd + "b");
  EXPECT_EQ(safe_text("\xC0\xAF"), kFffd + kFffd);                          // overlong '/'
  EXPECT_EQ(safe_text("\xE0\x80\xAF"), kFffd + kFffd + kFffd);              // overlong, 3 bytes
  EXPECT_EQ(safe_text("\xED\xA0\x80"), kFffd + kFffd + kFffd);              // a UTF-16 surrogate
  EXPECT_EQ(safe_text("\xF4\x90\x80\x80"), kFffd + kFffd + kFffd + kFffd);  // above U+10FFFF
  EXPECT_EQ(safe_text("x\xE2\x82"), "x" + kFffd + kFffd);  // a character cut at the end
  EXPECT_EQ(safe_text("\x80"
                      "a"),
            kFffd + "a");  // a lone continuation byte
}

TEST(SafeText, ReplacesControlAndDirectionCharacters) {
  EXPECT_EQ(safe_text("a\nb"), "a" + kFffd + "b");  // no forged log line
  EXPECT_EQ(safe_text("\x1b[31mred"), kFffd + "[31mred");
  EXPECT_EQ(safe_text(std::string("a\0b", 3)), "a" + kFffd + "b");
  EXPECT_EQ(safe_text("\x7f\t"), kFffd + kFffd);
  EXPECT_EQ(safe_text("\xC2\x85"), kFffd);      // U+0085, a C1 control
  EXPECT_EQ(safe_text("\xE2\x80\xAE"), kFffd);  // U+202E, right-to-left override
  EXPECT_EQ(safe_text("\xE2\x81\xA6"), kFffd);  // U+2066, left-to-right isolate
  EXPECT_EQ(safe_text("\xE2\x80\xA8"), kFffd);  // U+2028, line separator
}

TEST(SafeText, BoundsTheLengthAtACharacterBoundary) {
  EXPECT_EQ(safe_text(std::string(2000, 'a')).size(), kMaxTextBytes);
  EXPECT_EQ(safe_text(std::string(2000, 'a')), std::string(kMaxTextBytes - 3, 'a') + kEllipsis);
  EXPECT_EQ(safe_text(std::string(kMaxTextBytes, 'a')), std::string(kMaxTextBytes, 'a'));
  EXPECT_EQ(safe_text("abcdef", 3), kEllipsis);
  EXPECT_EQ(safe_text("abc", 3), "abc");
  EXPECT_EQ(safe_text("abcdef", 2), "ab");
  EXPECT_EQ(safe_text("abcdef", 0), "");
  std::string e;
  for (int i = 0; i < 200; ++i) e += "\xC3\xA9";  // 400 bytes of e-acute
  for (std::size_t max : {255u, 256u, 257u, 63u, 31u}) {
    const std::string t = safe_text(e, max);
    EXPECT_LE(t.size(), max);
    EXPECT_GE(t.size(), max - 4);
    EXPECT_FALSE(text_problem(t)) << max;
    EXPECT_EQ(t.substr(t.size() - 3), kEllipsis);
  }
  // An invalid byte counts as the 3 bytes of its replacement.
  EXPECT_EQ(safe_text("\xff\xff\xff", 7), kFffd + kEllipsis);
}

TEST(SafeText, AnyBytesGiveSafeTextWithinTheBound) {
  std::mt19937_64 rng(21);
  for (int n = 0; n < 20000; ++n) {
    std::string s(rng() % 80, '\0');
    for (auto& c : s) {
      // Mostly the interesting bytes: ASCII, controls, continuation and lead bytes.
      const std::uint64_t r = rng();
      c = static_cast<char>(r % 3 == 0 ? 0x80 + (r >> 8) % 0x80 : (r >> 8) % 0x100);
    }
    const std::size_t max = 1 + rng() % 100;
    const std::string t = safe_text(s, max);
    ASSERT_LE(t.size(), max);
    ASSERT_FALSE(text_problem(t)) << *text_problem(t);
    ASSERT_EQ(safe_text(t, max), t);  // safe text is a fixed point
    if (!text_problem(s) && s.size() <= max) {
      ASSERT_EQ(t, s);
    }
  }
}

TEST(SafeText, SaysWhatIsWrongAndWhere) {
  EXPECT_EQ(*text_problem("\xff\xfe"), "byte 0xff at byte 0 is not UTF-8");
  EXPECT_EQ(*text_problem("ab\x1b"), "control character U+001B at byte 2");
  EXPECT_EQ(*text_problem("\xC3\xA9\xE2\x80\xAE"), "control character U+202E at byte 2");
  EXPECT_EQ(utf8_length("\xF0\x9F\x98\x80!"), 4u);
  EXPECT_EQ(utf8_length("\xF0\x9F\x98"), 0u);
  EXPECT_EQ(utf8_length(""), 0u);
}

// ------------------------------------------------------------------------------------------------
// summary.json with foreign text in every kind of string: written, valid JSON, nothing raw.

fs::path scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("fjr_test_text_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

struct ScratchCleaner : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
const auto* const kCleaner = ::testing::AddGlobalTestEnvironment(new ScratchCleaner);

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream o;
  o << in.rdbuf();
  return o.str();
}

TEST(SummaryJson, IsWrittenWhateverItsStringsHold) {
  SummaryInfo info;
  info.mode = "distributed";
  info.h_s = 1e-3;
  info.steps = 10;
  info.status = Status::peer_lost;
  info.scenario = "\xff\xfe";
  info.specs.resize(1);
  MemberResult r;
  r.status = Status::peer_lost;
  r.reason = "lane 0 is busy: \xff\xfe\nforged line";
  info.results.push_back(r);
  // What the launcher copies from a node's LaneStatus (host, version) into "transport".
  info.transport = nlohmann::json{
      {"lanes", {{{"nodes", {{{"role", "plant"}, {"host", "\xff\xfe"}, {"version", "v\x1b"}}}}}}}};
  // A raw invalid string in a section the runtime does not build itself.
  info.optimizer = nlohmann::json{{"about", "x"}, {"note", std::string("\xC0\xAF")}};
  const fs::path p = scratch() / "summary.json";
  ASSERT_NO_THROW(write_summary_json(p.string(), info));
  const std::string text = slurp(p);
  EXPECT_EQ(text.find('\xff'), std::string::npos);
  EXPECT_EQ(text.find('\xC0'), std::string::npos);
  EXPECT_EQ(text.find('\x1b'), std::string::npos);
  const auto j = nlohmann::json::parse(text);  // throws on a byte that is not UTF-8
  EXPECT_EQ(j["scenario"], kFffd + kFffd);
  EXPECT_EQ(j["members"][0]["reason"], "lane 0 is busy: " + kFffd + kFffd + kFffd + "forged line");
  EXPECT_EQ(j["transport"]["lanes"][0]["nodes"][0]["host"], kFffd + kFffd);
  EXPECT_EQ(j["transport"]["lanes"][0]["nodes"][0]["version"], "v" + kFffd);
  EXPECT_EQ(j["optimizer"]["note"], kFffd + kFffd);
}

TEST(SummaryJson, KeepsValidTextAsItIs) {
  SummaryInfo info;
  info.mode = "in-process";
  info.steps = 1;
  info.h_s = 1e-3;
  info.scenario = "$\\frac{$ caf\xC3\xA9";
  info.specs.resize(1);
  info.results.resize(1);
  const auto j = summary_json(info);
  EXPECT_EQ(j["scenario"], info.scenario);
}

TEST(SummaryTable, PrintsAReasonAsSafeText) {
  std::vector<MemberSpec> specs(1);
  std::vector<MemberResult> results(1);
  results[0].status = Status::rejected;
  results[0].reason = "forged\xff\nline";
  std::ostringstream o;
  print_summary_table(o, specs, results);
  EXPECT_NE(o.str().find("reason: forged" + kFffd + kFffd + "line\n"), std::string::npos)
      << o.str();
}

}  // namespace
