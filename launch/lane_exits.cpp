#include "fjr/launch/lane_exits.hpp"

#include <sys/wait.h>

namespace fjr {

LaneExitJudge::LaneExitJudge(std::size_t nodes, std::int64_t hold_ns)
    : held_since_(nodes, -1), hold_ns_(hold_ns) {}

bool LaneExitJudge::lane_exited(std::size_t i, int status, std::int64_t now_ns) {
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    held_since_.at(i) = now_ns;
    return false;
  }
  ++abnormal_;
  return true;
}

std::vector<std::size_t> LaneExitJudge::overdue(std::int64_t now_ns) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < held_since_.size(); ++i)
    if (held_since_[i] >= 0 && now_ns - held_since_[i] > hold_ns_) {
      held_since_[i] = -1;
      out.push_back(i);
    }
  abnormal_ += out.size();
  return out;
}

std::vector<std::size_t> LaneExitJudge::optimizer_exited(int status) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < held_since_.size(); ++i)
    if (held_since_[i] >= 0) {
      held_since_[i] = -1;
      if (!WIFEXITED(status)) out.push_back(i);
    }
  abnormal_ += out.size();
  return out;
}

}  // namespace fjr
