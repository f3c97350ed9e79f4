#pragma once
// Which exits of its lane nodes `fjr optimize` reports (launch/optimize_launcher.cpp), decided
// from exit codes alone: nothing in the output folder is consulted.
//
// A lane node exits with code 0 only after its owner's Control(shutdown), and fjr-optimizer
// shuts its lanes down on its way out, whatever its result, just before it exits. So a lane
// node's exit 0 was that shutdown exactly when the optimiser then ends by itself (with an exit
// code, not killed by a signal) within hold_ns; an exit 0 waits for that, and is abnormal when
// the optimiser is killed or still running hold_ns later. Any other exit of a lane node (a
// code other than 0, a signal) is abnormal at once. Times are integer nanoseconds.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace fjr {

class LaneExitJudge {
 public:
  // nodes: the lane nodes, by index 0 .. nodes-1; hold_ns: how long an exit 0 waits.
  LaneExitJudge(std::size_t nodes, std::int64_t hold_ns);

  // Node i exited with waitpid status `status` at now_ns: true when that is abnormal now.
  bool lane_exited(std::size_t i, int status, std::int64_t now_ns);
  // The exits 0 held for longer than hold_ns at now_ns, the optimiser still running: abnormal
  // now (each returned once).
  std::vector<std::size_t> overdue(std::int64_t now_ns);
  // The optimiser ended with waitpid status `status`: the exits 0 still held that are abnormal
  // (every one when a signal ended it, none when it exited by itself).
  std::vector<std::size_t> optimizer_exited(int status);

  std::size_t abnormal() const { return abnormal_; }  // lane exits judged abnormal so far

 private:
  std::vector<std::int64_t> held_since_;  // per node: when its exit 0 came; -1 when not held
  std::int64_t hold_ns_;
  std::size_t abnormal_ = 0;
};

}  // namespace fjr
