#pragma once
// The controller role: the law (7) on the measured state at each step, as the command the
// plant holds over the step (zoh: u_k; affine: u_k + K_k (x - x_k) + g_k (t - t_k)). What the
// episode is judged by (J, tube times, u(0), the trace) is the EpisodeObserver's
// (runtime/fjr/runtime/episode_observer.hpp), fed with these commands.
#include <vector>

#include "fjr/controller/backstepping.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

class ControllerRole {
 public:
  explicit ControllerRole(const EpisodeSpec& spec);
  // On PlantState(k) with the reference sample of step k: ControlCommand(k), the law at the
  // measured state y_k. A member whose plant reported a failure, or whose law is not finite,
  // is commanded no more (its command carries the status). At k = N (the last state) the
  // command is not applied; the episode is done.
  const CommandData& on_state(const PlantStateData& s, const ReferenceData& ref_k);
  bool done() const { return done_; }
  // The error coordinates e1..e4 (2)-(5) at y_k of each member, as the last on_state computed
  // them (members no longer commanded keep their last value).
  const std::vector<Vec4>& errors() const { return e_; }

 private:
  EpisodeSpec spec_;
  std::vector<Nu> nu_;
  std::vector<Status> status_;
  std::vector<Vec4> e_;
  CommandData cmd_;
  bool done_ = false;
};

}  // namespace fjr
