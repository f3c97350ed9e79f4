// MalformedLog (dds/fjr/dds/malformed_log.hpp): every dropped sample is counted, the log
// names a writer at most once a second, and no byte of a stranger's text reaches a log line.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fjr/core/text.hpp"
#include "fjr/dds/malformed_log.hpp"

namespace {

struct Fixture {
  std::int64_t now = 5'000'000'000;
  std::vector<std::string> lines;
  fjr::MalformedLog log{"fjr-test", [this] { return now; },
                        [this](const std::string& l) { lines.push_back(l); }};
};

TEST(MalformedLog, CountsEveryDropButLogsAWriterAtMostOnceASecond) {
  Fixture f;
  for (int i = 0; i < 1000; ++i) {
    f.log.drop("fjr/control", "w1", "bad encapsulation");
    f.now += 1'000'000;  // 1 ms apart: 1000 drops over 1 s
  }
  EXPECT_EQ(f.log.count(), 1000u);
  ASSERT_EQ(f.lines.size(), 1u);  // the first; the next second has not begun at the last drop
  f.log.drop("fjr/control", "w1", "bad encapsulation");
  ASSERT_EQ(f.lines.size(), 2u);
  // The second line counts what the quiet second held back.
  EXPECT_NE(f.lines[1].find("dropped 1000 malformed fjr/control"), std::string::npos) << f.lines[1];
  EXPECT_NE(f.lines[1].find("1001 malformed in all"), std::string::npos) << f.lines[1];
}

TEST(MalformedLog, EachWriterGetsItsOwnLine) {
  Fixture f;
  f.log.drop("fjr/ack", "w1", "x");
  f.log.drop("fjr/ack", "w2", "x", 3);
  f.log.drop("fjr/ack", "w1", "x");
  EXPECT_EQ(f.log.count(), 5u);
  EXPECT_EQ(f.lines.size(), 2u);
  EXPECT_EQ(f.log.lines_logged(), 2u);
}

TEST(MalformedLog, ALineCarriesOnlyPrintableAscii) {
  Fixture f;
  f.log.drop("fjr/lane_status", std::string("w\xff\xfe\n", 4), std::string("r\x1b[31m\xc3", 7));
  ASSERT_EQ(f.lines.size(), 1u);
  for (unsigned char c : f.lines[0]) EXPECT_TRUE(c >= 0x20 && c <= 0x7e) << int(c);
}

TEST(MalformedLog, ManyStrangerWritersKeepTheTableBounded) {
  Fixture f;
  for (std::size_t i = 0; i < 3 * fjr::MalformedLog::kMaxWriters; ++i)
    f.log.drop("fjr/ack", "w" + std::to_string(i), "x");
  EXPECT_EQ(f.log.count(), 3 * fjr::MalformedLog::kMaxWriters);
  EXPECT_EQ(f.lines.size(), 3 * fjr::MalformedLog::kMaxWriters);  // each a new writer
}

TEST(ValidUtf8, AcceptsUtf8AndRefusesWhatIsNot) {
  EXPECT_TRUE(fjr::valid_utf8(""));
  EXPECT_TRUE(fjr::valid_utf8("host-1"));
  EXPECT_TRUE(fjr::valid_utf8("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\xa4\x96"));  // été € robot
  EXPECT_FALSE(fjr::valid_utf8("\xff\xfe"));
  EXPECT_FALSE(fjr::valid_utf8("\xc3"));              // cut short
  EXPECT_FALSE(fjr::valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(fjr::valid_utf8("\xe0\x80\xaf"));      // overlong, 3 bytes
  EXPECT_FALSE(fjr::valid_utf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(fjr::valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(fjr::valid_utf8("\x80"));              // a continuation byte first
}

}  // namespace
