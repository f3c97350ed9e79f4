#pragma once
// The command a real-time plant applies over [t_k, t_k+1] once the loop (pacing.hpp) chose:
// the fresh ControlCommand(k), the previous applied command again (a missed deadline: the
// hold keeps the last input, as hardware does), or the safe torque (u = safe_torque, K = 0,
// g = 0: a zero-order hold of the safe value). Used by the plant node and the in-process runner.
#include <cstddef>

#include "fjr/core/pacing.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

class CommandHold {
 public:
  // Returns the command to integrate with; `fresh` is read only for Applied::fresh.
  const CommandData& choose(Applied a, const CommandData* fresh, std::size_t members,
                            double safe_torque) {
    if (a == Applied::fresh && fresh) {
      applied_ = *fresh;
    } else if (a == Applied::safe || applied_.members.size() != members) {
      applied_.members.assign(members, MemberCommand{});
      for (auto& m : applied_.members) m.u = safe_torque;
    }
    return applied_;
  }
  void reset() { applied_ = CommandData{}; }

 private:
  CommandData applied_;
};

}  // namespace fjr
