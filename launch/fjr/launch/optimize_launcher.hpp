#pragma once
// `fjr optimize` over DDS: starts dds.lanes lanes (an fjr-plant, fjr-reference and
// fjr-controller each) and the fjr-optimizer node as child processes, supervises them with the
// rules of run_distributed (no child outlives the launcher; a dead child is named), and
// returns the optimiser's exit code. The optimiser discovers the live lanes from their status
// announcements and runs the same optimize job as `fjr optimize --in-process`.
#include <ostream>

#include "fjr/config/scenario.hpp"
#include "fjr/optimizer/optimize_job.hpp"

namespace fjr {

// How fjr-optimizer spreads the work over the lanes (its --split and --max-members flags).
struct OptimizeLaunchOptions {
  bool split = false;   // spread one ensemble's members over several idle lanes
  int max_members = 0;  // at most this many members per episode (0: no limit; 1: B = 1)
};

int run_optimize_distributed(const Scenario& s, const OptimizeJob& job, std::ostream& progress,
                             const OptimizeLaunchOptions& lo = {});

}  // namespace fjr
