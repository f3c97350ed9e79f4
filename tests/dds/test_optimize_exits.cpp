// How `fjr optimize` (run_optimize_distributed) judges its children's exits: from their exit
// codes, never from the output folder. The node programs here are small shell scripts in a
// temporary FJR_NODE_DIR: lane nodes that exit 0 on SIGUSR1 (as a real one does on its owner's
// Control(shutdown)) and an fjr-optimizer that "shuts its lanes down" by sending them SIGUSR1,
// writes nothing, and then exits 0 or is killed. One participant is created (never enabled) for
// the optimiser's GUID prefix; domain 232.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "fjr/config/parse.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/launch/optimize_launcher.hpp"

using namespace fjr;
namespace fs = std::filesystem;

namespace {

constexpr const char* kLaneScript = R"(#!/bin/sh
trap 'exit 0' USR1
while :; do sleep 0.05; done
)";

// Waits for the lanes' shells to set their traps, shuts them down, waits for their exits, then
// ends as $FJR_FAKE_OPTIMIZER says: "exit0" (no summary.json written) or "killed" (SIGKILL).
constexpr const char* kOptimizerScript = R"(#!/bin/sh
sleep 1
prev=
for a in "$@"; do
  if [ "$prev" = --lane-node ]; then kill -USR1 "${a##*:}"; fi
  prev=$a
done
sleep 1
if [ "$FJR_FAKE_OPTIMIZER" = killed ]; then kill -9 $$; fi
exit 0
)";

void write_exe(const fs::path& p, const char* text) {
  std::ofstream(p) << text;
  fs::permissions(p, fs::perms::owner_all);
}

class OptimizeExits : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fjr-optimize-exits-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "nodes");
    for (const char* r : {"plant", "reference", "controller"})
      write_exe(dir_ / "nodes" / (std::string("fjr-") + r), kLaneScript);
    write_exe(dir_ / "nodes" / "fjr-optimizer", kOptimizerScript);
    ::setenv("FJR_NODE_DIR", (dir_ / "nodes").c_str(), 1);
  }
  void TearDown() override {
    ::unsetenv("FJR_NODE_DIR");
    ::unsetenv("FJR_FAKE_OPTIMIZER");
    fs::remove_all(dir_);
  }
  // The launcher's exit code; its progress text in log.
  int optimize(const char* mode, std::string& log) {
    ::setenv("FJR_FAKE_OPTIMIZER", mode, 1);
    Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
    s.dds.domain_id = 232;
    s.dds.lanes = 1;
    OptimizeJob job;
    job.dir = (dir_ / "out").string();
    job.plots = false;
    std::ostringstream progress;
    const int code = run_optimize_distributed(s, job, progress);
    log = progress.str();
    return code;
  }
  fs::path dir_;
};

}  // namespace

// The optimiser's exit 0 is the completion, whether or not a summary.json is there; the lane
// nodes' exits 0 were its shutdown and are not reported.
TEST_F(OptimizeExits, LaneExitsZeroBeforeAnOptimiserThatExitsZeroAreItsShutdown) {
  std::string log;
  EXPECT_EQ(optimize("exit0", log), exit_code::ok) << log;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "summary.json"));
  EXPECT_EQ(log.find("exited with code 0"), std::string::npos) << log;
  EXPECT_EQ(log.find("every lane has lost a node"), std::string::npos) << log;
}

// A summary.json that is not this run's (an earlier run's, here dated in the future) does not
// make the lanes' exits 0 clean when the optimiser is killed: it did not shut them down.
TEST_F(OptimizeExits, AStaleSummaryDoesNotMakeLaneExitsCleanWhenTheOptimiserIsKilled) {
  fs::create_directories(dir_ / "out");
  std::ofstream(dir_ / "out" / "summary.json") << "{}\n";
  fs::last_write_time(dir_ / "out" / "summary.json",
                      fs::file_time_type::clock::now() + std::chrono::hours(1));
  std::string log;
  EXPECT_EQ(optimize("killed", log), exit_code::peer_lost) << log;
  for (const char* r : {"plant", "reference", "controller"})
    EXPECT_NE(log.find(std::string(r) + " node (lane 0, pid "), std::string::npos) << r << "\n"
                                                                                   << log;
  EXPECT_NE(log.find("exited with code 0 before the optimisation ended"), std::string::npos) << log;
  EXPECT_NE(log.find("fjr-optimizer"), std::string::npos) << log;
}
