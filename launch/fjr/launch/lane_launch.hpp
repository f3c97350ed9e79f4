#pragma once
// The launcher core that `fjr run` (launch/launcher.cpp) and `fjr optimize`
// (launch/optimize_launcher.cpp) share: which lane roles are started here and which run
// elsewhere (dds.external), the security check before anything starts, the arguments of a
// lane's nodes, starting one lane's nodes and the line that says so. Stopping them is
// stop_children (children.hpp).
#include <sys/types.h>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/launch/children.hpp"

namespace fjr {

// The lane roles of a scenario, each list in names::kLaneRoles' order.
struct LaneRoles {
  std::vector<std::string> started;   // started here
  std::vector<std::string> external;  // dds.external: started by hand elsewhere, never stopped
  std::vector<std::string> exes;      // the programs of `started` (find_node)
  bool is_external(std::string_view role) const;
};
// Throws std::runtime_error when a node program cannot be found (find_node, node_dir its hint).
LaneRoles lane_roles(const Scenario& s, const std::string& node_dir = "");

// Bad security files stop the launch before any node starts (each node checks its own too):
// the files of every lane role and of the client role (names::kLauncher, names::kOptimizer).
// Nothing when dds.security is empty. Throws SecurityError (exit code 2).
void check_lane_security(const DdsOptions& dds, std::string_view client_role);

// What every node of a lane is given: --lane L [--scope S] [--owner PREFIX] and dds_flags
// (node_flags); no scope or owner when they are empty.
std::vector<std::string> lane_node_args(std::uint32_t lane, const std::string& scope,
                                        const std::string& owner,
                                        const std::vector<std::string>& dds_flags);

// Starts the roles.started of lane `lane` with `args` plus extra(role) (may be empty), in
// process group pgid (0: a new one, then set to the first child's pid); appends each to
// `children` and calls on_spawn (may be empty) after each start. Returns what it started,
// "plant 123, reference 124, controller 125" ("nothing" when every role is external).
std::string spawn_lane(const LaneRoles& roles, std::uint32_t lane,
                       const std::vector<std::string>& args,
                       const std::function<std::vector<std::string>(const std::string&)>& extra,
                       const std::function<void(const Child&)>& on_spawn, pid_t& pgid,
                       std::vector<Child>& children);

// "fjr: lane L on domain D (TRANSPORT[, no data-sharing]): started WHAT[; external ROLE ...]"
std::string lane_started_text(std::uint32_t lane, const DdsOptions& dds, const std::string& what,
                              const std::vector<std::string>& external);

}  // namespace fjr
