#include "fjr/launch/lane_launch.hpp"

#include <algorithm>

#include "fjr/core/names.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/launch/launcher.hpp"

namespace fjr {

bool LaneRoles::is_external(std::string_view role) const {
  return std::find(external.begin(), external.end(), role) != external.end();
}

LaneRoles lane_roles(const Scenario& s, const std::string& node_dir) {
  LaneRoles r;
  for (std::string_view role : names::kLaneRoles) {
    const bool ext =
        std::find(s.dds.external.begin(), s.dds.external.end(), role) != s.dds.external.end();
    (ext ? r.external : r.started).emplace_back(role);
  }
  for (const auto& role : r.started) r.exes.push_back(find_node("fjr-" + role, node_dir));
  return r;
}

void check_lane_security(const DdsOptions& dds, std::string_view client_role) {
  if (dds.security.empty()) return;
  for (std::string_view role : names::kLaneRoles)
    check_security_files(dds.security, std::string(role));
  check_security_files(dds.security, std::string(client_role));
}

std::vector<std::string> lane_node_args(std::uint32_t lane, const std::string& scope,
                                        const std::string& owner,
                                        const std::vector<std::string>& dds_flags) {
  std::vector<std::string> a = {"--lane", std::to_string(lane)};
  if (!scope.empty()) a.insert(a.end(), {"--scope", scope});
  if (!owner.empty()) a.insert(a.end(), {"--owner", owner});
  a.insert(a.end(), dds_flags.begin(), dds_flags.end());
  return a;
}

std::string spawn_lane(const LaneRoles& roles, std::uint32_t lane,
                       const std::vector<std::string>& args,
                       const std::function<std::vector<std::string>(const std::string&)>& extra,
                       const std::function<void(const Child&)>& on_spawn, pid_t& pgid,
                       std::vector<Child>& children) {
  std::string what;
  for (std::size_t i = 0; i < roles.started.size(); ++i) {
    Child c;
    c.node = roles.started[i];
    c.lane = lane;
    std::vector<std::string> a = args;
    if (extra) {
      const std::vector<std::string> more = extra(c.node);
      a.insert(a.end(), more.begin(), more.end());
    }
    c.pid = spawn_child(roles.exes[i], a, pgid);
    if (pgid == 0) pgid = c.pid;
    children.push_back(c);
    if (on_spawn) on_spawn(c);
    what += (what.empty() ? "" : ", ") + c.node + " " + std::to_string(c.pid);
  }
  return what.empty() ? "nothing" : what;
}

std::string lane_started_text(std::uint32_t lane, const DdsOptions& dds, const std::string& what,
                              const std::vector<std::string>& external) {
  std::string t = "fjr: lane " + std::to_string(lane) + " on domain " +
                  std::to_string(dds.domain_id) + " (" + to_string(dds.transport) +
                  (dds.data_sharing ? "" : ", no data-sharing") + "): started " + what;
  for (const auto& e : external) t += "; external " + e;
  return t;
}

}  // namespace fjr
