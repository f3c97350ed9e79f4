#pragma once
// `fjr sweep` over DDS: starts `lanes` lanes (fjr-plant, fjr-reference, fjr-controller each) on
// the scenario's domain as children of this process, owned by this process's participant (its
// GUID prefix and a run scope of its own: docs/wire.md, "Who a lane obeys"), runs the episodes on
// them through the DistributedEvaluator (the same role code as in-process, so the same bits),
// shuts the lanes down and stops the children (no child outlives the launcher).
#include <functional>
#include <ostream>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

// Runs the episodes in batches of `lanes` (one episode per lane at a time) and calls
// `on_done(i, outcome)` for each as its batch ends. Throws InputError for bad dds settings,
// DdsError when no lane comes up.
void run_sweep_distributed(const Scenario& s, const std::vector<EpisodeSpec>& episodes, int lanes,
                           std::ostream& progress,
                           const std::function<void(std::size_t, const EpisodeOutcome&)>& on_done);

}  // namespace fjr
