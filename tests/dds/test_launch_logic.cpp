// The DDS-free decisions of the launchers: which lane-node exits `fjr optimize` reports
// (launch/fjr/launch/lane_exits.hpp), on integer nanosecond time.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <csignal>
#include <vector>

#include "fjr/launch/lane_exits.hpp"

using namespace fjr;

namespace {
constexpr std::int64_t kS = 1'000'000'000;
// waitpid statuses as W* macros read them: exited with `code`, killed by `sig`.
int exited(int code) {
  return (code & 0xff) << 8;
}
int killed(int sig) {
  return sig & 0x7f;
}
}  // namespace

TEST(LaneExitJudge, StatusHelpersAreWhatWaitpidGives) {
  EXPECT_TRUE(WIFEXITED(exited(0)));
  EXPECT_EQ(WEXITSTATUS(exited(3)), 3);
  EXPECT_TRUE(WIFSIGNALED(killed(SIGKILL)));
  EXPECT_EQ(WTERMSIG(killed(SIGKILL)), SIGKILL);
}

TEST(LaneExitJudge, ACodeOtherThanZeroOrASignalIsAbnormalAtOnce) {
  LaneExitJudge j(3, 10 * kS);
  EXPECT_TRUE(j.lane_exited(0, exited(3), 0));
  EXPECT_TRUE(j.lane_exited(1, killed(SIGKILL), 0));
  EXPECT_TRUE(j.lane_exited(2, exited(143), 0));
  EXPECT_EQ(j.abnormal(), 3u);
}

TEST(LaneExitJudge, ExitZeroIsCleanWhenTheOptimiserThenExitsByItselfWhateverItsCode) {
  for (int code : {0, 1, 3, 4, 130}) {
    LaneExitJudge j(2, 10 * kS);
    EXPECT_FALSE(j.lane_exited(0, exited(0), 5 * kS));
    EXPECT_FALSE(j.lane_exited(1, exited(0), 6 * kS));
    EXPECT_TRUE(j.overdue(7 * kS).empty());
    EXPECT_TRUE(j.optimizer_exited(exited(code)).empty()) << code;
    EXPECT_EQ(j.abnormal(), 0u) << code;
  }
}

TEST(LaneExitJudge, ExitZeroIsAbnormalWhenTheOptimiserIsKilled) {
  LaneExitJudge j(3, 10 * kS);
  EXPECT_FALSE(j.lane_exited(0, exited(0), 0));
  EXPECT_TRUE(j.lane_exited(1, exited(2), 0));
  EXPECT_FALSE(j.lane_exited(2, exited(0), 0));
  EXPECT_EQ(j.optimizer_exited(killed(SIGKILL)), (std::vector<std::size_t>{0, 2}));
  EXPECT_EQ(j.abnormal(), 3u);
  EXPECT_TRUE(j.optimizer_exited(killed(SIGKILL)).empty());  // each once
}

TEST(LaneExitJudge, ExitZeroIsAbnormalWhenTheOptimiserRunsOnPastTheHold) {
  LaneExitJudge j(2, 10 * kS);
  EXPECT_FALSE(j.lane_exited(1, exited(0), 2 * kS));
  EXPECT_TRUE(j.overdue(12 * kS).empty());  // exactly the hold: still waiting
  EXPECT_EQ(j.overdue(12 * kS + 1), (std::vector<std::size_t>{1}));
  EXPECT_TRUE(j.overdue(20 * kS).empty());  // reported once
  EXPECT_TRUE(j.optimizer_exited(killed(SIGKILL)).empty());
  EXPECT_EQ(j.abnormal(), 1u);
}
