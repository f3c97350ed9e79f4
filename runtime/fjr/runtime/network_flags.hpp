#pragma once
// The network flags shared by `fjr run`, `fjr optimize`, `fjr profile` and the node programs
// (CLI11): --interface IP, --peer IP (each repeatable or comma-separated), --discovery-server
// IP:PORT, --no-multicast, --max-participants-per-host N. They override `dds.network`.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/core/network_options.hpp"

namespace fjr {

struct NetworkFlags {
  std::vector<std::string> interfaces, peers;
  std::optional<std::string> discovery_server;
  bool no_multicast = false;
  std::optional<int> max_participants_per_host;
  bool given() const {
    return !interfaces.empty() || !peers.empty() || discovery_server || no_multicast ||
           max_participants_per_host;
  }
};

inline void add_network_flags(CLI::App* app, NetworkFlags& f) {
  app->add_option("--interface", f.interfaces,
                  "IPv4 address of a local interface DDS may use besides loopback (repeatable)")
      ->delimiter(',');
  app->add_option("--peer", f.peers, "IPv4 address of another host to discover (repeatable)")
      ->delimiter(',');
  app->add_option("--discovery-server", f.discovery_server,
                  "IP:PORT of a Discovery Server (fjr discovery-server) to discover through");
  app->add_flag("--no-multicast", f.no_multicast,
                "no multicast discovery: unicast to the peers and loopback only");
  app->add_option("--max-participants-per-host", f.max_participants_per_host,
                  "participants per host that initial peers must reach (default 16)");
}

// The flags over the options; a bad value throws InputError naming the flag.
inline void apply_network_flags(const NetworkFlags& f, NetworkOptions& n) {
  if (!f.interfaces.empty()) n.interfaces = f.interfaces;
  if (!f.peers.empty()) n.peers = f.peers;
  if (f.discovery_server) n.discovery_server = *f.discovery_server;
  if (f.no_multicast) n.multicast = false;
  if (f.max_participants_per_host) n.max_participants_per_host = *f.max_participants_per_host;
  if (const auto p = network_problem(n)) {
    std::string flag = "--" + p->key;
    for (auto& ch : flag)
      if (ch == '_') ch = '-';
    if (p->key == "interfaces") flag = "--interface";
    if (p->key == "peers") flag = "--peer";
    throw InputError("command line", flag, p->expected, p->got);
  }
}

}  // namespace fjr
