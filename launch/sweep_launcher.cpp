#include "fjr/launch/sweep_launcher.hpp"

#include <unistd.h>

#include <string>

#include "fjr/core/input_error.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/distributed_evaluator.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/wire/lane_identity.hpp"
#include "fjr/wire/topics.hpp"

namespace fjr {

namespace {

// Lane l's three nodes, children of the group `pgid`, told their scope and owner.
void start_lane(int l, const std::vector<std::string>& flags, const std::string& scope,
                const std::string& owner, std::vector<Child>& cs, pid_t& pgid,
                DistributedEvaluatorOptions& eo) {
  std::vector<std::string> args = {"--lane", std::to_string(l), "--scope", scope};
  if (!owner.empty()) args.insert(args.end(), {"--owner", owner});
  args.insert(args.end(), flags.begin(), flags.end());
  const std::string here = host_name();
  const std::pair<const char*, std::uint8_t> roles[] = {
      {names::kPlant.data(), wire::ROLE_PLANT},
      {names::kReference.data(), wire::ROLE_REFERENCE},
      {names::kController.data(), wire::ROLE_CONTROLLER}};
  for (const auto& [role, wrole] : roles) {
    Child c;
    c.node = role;
    c.lane = l;
    c.pid = spawn_child(find_node("fjr-" + c.node), args, pgid);
    if (pgid == 0) pgid = c.pid;
    cs.push_back(c);
    eo.expected_nodes[static_cast<std::uint32_t>(l)][wrole] = LaneNodeId{here, c.pid};
  }
  eo.prepare_lanes.push_back(static_cast<std::uint32_t>(l));
}

}  // namespace

void run_sweep_distributed(const Scenario& s, const std::vector<EpisodeSpec>& episodes, int lanes,
                           std::ostream& progress,
                           const std::function<void(std::size_t, const EpisodeOutcome&)>& on_done) {
  if (lanes < 1 || lanes > 64)
    throw InputError("--lanes", "--lanes", "an integer in [1, 64]", std::to_string(lanes));
  if (!s.dds.external.empty())
    throw InputError(s.path, "dds.external", "no external roles with `fjr sweep`",
                     std::to_string(s.dds.external.size()) + " role(s)");
  DdsOptions dds = dds_options_of(s);
  const std::string scope = random_scope();
  dds.guid_prefix = dds.security.empty() ? make_guid_prefix(dds) : "";
  DistributedEvaluatorOptions eo;
  eo.expected_lanes = lanes;
  eo.timeouts = timeouts_of(s.dds);
  eo.discovery_timeout_s = eo.timeouts.discovery_s();
  eo.scope = scope;
  eo.log = &progress;
  SignalScope signals;
  std::vector<Child> cs;
  pid_t pgid = 0;
  try {
    const std::vector<std::string> flags = node_flags(dds, false);
    for (int l = 0; l < lanes; ++l) start_lane(l, flags, scope, dds.guid_prefix, cs, pgid, eo);
    progress << "fjr: sweep: " << lanes << " lane(s) started on domain " << dds.domain_id << "\n";
    {
      DistributedEvaluator ev(dds, eo);
      try {
        ev.discover();
        for (std::size_t i = 0; i < episodes.size() && !stop_requested();
             i += static_cast<std::size_t>(lanes)) {
          const std::size_t n = std::min(episodes.size() - i, static_cast<std::size_t>(lanes));
          const std::vector<EpisodeSpec> batch(episodes.begin() + static_cast<long>(i),
                                               episodes.begin() + static_cast<long>(i + n));
          const auto outs = ev.run(batch);
          for (std::size_t j = 0; j < outs.size(); ++j) on_done(i + j, outs[j]);
        }
      } catch (...) {
        ev.shutdown_lanes(0.5);
        throw;
      }
      ev.shutdown_lanes(1.0);
    }  // the participant goes before the children are stopped
    stop_children(cs, pgid, 1.0);
  } catch (...) {
    stop_children(cs, pgid, 0.0);
    throw;
  }
}

}  // namespace fjr
