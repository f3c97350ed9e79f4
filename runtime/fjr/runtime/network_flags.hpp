#pragma once
// The network flags, declared once for `fjr run`, `fjr optimize`, `fjr profile` and every node
// program (lane/node_cli.cpp): --interface IP, --peer IP (each repeatable or comma-separated),
// --discovery-server IP:PORT, --no-multicast, --max-participants-per-host N. In `fjr` they
// override `dds.network`; a node program has no scenario and takes them as they are.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "fjr/core/input_error.hpp"
#include "fjr/core/network_options.hpp"

namespace fjr {

// The options of the declared flags, to ask which were given (Option::count).
struct NetworkFlagOptions {
  CLI::Option* interface = nullptr;
  CLI::Option* peer = nullptr;
  CLI::Option* discovery_server = nullptr;
  CLI::Option* no_multicast = nullptr;
  CLI::Option* max_participants_per_host = nullptr;
};

// The one declaration: each flag given writes its value into `n`. Values are checked after
// parsing, by network_problem (core/fjr/core/network_options.hpp), with the scenario's rules.
inline NetworkFlagOptions declare_network_flags(CLI::App& app, NetworkOptions& n) {
  NetworkFlagOptions o;
  o.interface = app.add_option("--interface", n.interfaces,
                               "IPv4 address of a local interface DDS may use besides loopback "
                               "(repeatable)")
                    ->delimiter(',');
  o.peer =
      app.add_option("--peer", n.peers, "IPv4 address of another host to discover (repeatable)")
          ->delimiter(',');
  o.discovery_server =
      app.add_option("--discovery-server", n.discovery_server,
                     "IP:PORT of a Discovery Server (fjr discovery-server) to discover through");
  o.no_multicast = app.add_flag_callback(
      "--no-multicast", [&n] { n.multicast = false; },
      "no multicast discovery: unicast to the peers and loopback only");
  o.max_participants_per_host =
      app.add_option("--max-participants-per-host", n.max_participants_per_host,
                     "participants per host that initial peers must reach (default 16)");
  return o;
}

// The flags of one `fjr` subcommand: their values, and which of them were given.
struct NetworkFlags {
  NetworkOptions values;  // what the given flags say; the defaults elsewhere
  NetworkFlagOptions options;
  static bool given(const CLI::Option* o) { return o != nullptr && o->count() > 0; }
  bool given() const {
    return given(options.interface) || given(options.peer) || given(options.discovery_server) ||
           given(options.no_multicast) || given(options.max_participants_per_host);
  }
};

inline void add_network_flags(CLI::App* app, NetworkFlags& f) {
  f.options = declare_network_flags(*app, f.values);
}

// The given flags over the options; a bad value throws InputError naming the flag.
inline void apply_network_flags(const NetworkFlags& f, NetworkOptions& n) {
  const NetworkFlagOptions& o = f.options;
  if (NetworkFlags::given(o.interface)) n.interfaces = f.values.interfaces;
  if (NetworkFlags::given(o.peer)) n.peers = f.values.peers;
  if (NetworkFlags::given(o.discovery_server)) n.discovery_server = f.values.discovery_server;
  if (NetworkFlags::given(o.no_multicast)) n.multicast = false;
  if (NetworkFlags::given(o.max_participants_per_host))
    n.max_participants_per_host = f.values.max_participants_per_host;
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
