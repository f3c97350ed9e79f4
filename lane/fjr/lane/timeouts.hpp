#pragma once
// Every time limit of the lane protocol in one place. The launchers fill one from the
// scenario's dds.* keys (timeouts_of); the nodes take the step timeout from the EpisodeSpec and
// keep the defaults for the rest.
#include <algorithm>

#include "fjr/config/scenario.hpp"

namespace fjr {

struct Timeouts {
  double ready_s = 10.0;  // dds.ready_timeout: EpisodeSpec to every node's Ack(ready)
  double step_s = 3.0;    // dds.step_timeout: a node without progress this long ends the episode
  double status_loss_s = 2.5;  // a node silent on the status topic this long is lost
  // The controller: an expired plant liveliness ends the episode only if no PlantState of the
  // episode follows within this time (liveliness assertions are lost with the data under loss).
  double liveliness_grace_s = 1.0;
  double trace_wait_s = 5.0;             // client: trace chunks still missing after the result
  double client_step_margin_s = 2.0;     // client: no progress for step_s + this fails the episode
  double reference_idle_margin_s = 5.0;  // reference: idle after 2 step_s + this without progress
  double spec_resend_s = 0.1;            // client: EpisodeSpec again until every node is ready
  double start_resend_s = 0.2;           // client: Control(start) again until the first progress
  // client: after every role answered the claim, wait this long for a second node of a role.
  double claim_settle_s = 0.25;

  // The client's limit without progress on the lane: the nodes' own step timeout comes first.
  double client_step_s() const { return step_s + client_step_margin_s; }
  // The reference node's limit without the controller's progress (it then goes idle).
  double reference_idle_s() const { return 2 * step_s + reference_idle_margin_s; }
  // fjr-optimizer: how long to wait for the expected lanes before going on with the live ones.
  double discovery_s() const { return std::max(15.0, ready_s + 5.0); }
  // fjr optimize: how long the optimiser may run on after every lane lost a node.
  double all_lanes_dead_grace_s() const { return ready_s + step_s + 5.0; }
};

inline Timeouts timeouts_of(const DdsConfig& d) {
  Timeouts t;
  t.ready_s = d.ready_timeout_s;
  t.step_s = d.step_timeout_s;
  return t;
}

}  // namespace fjr
