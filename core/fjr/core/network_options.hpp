#pragma once
// Where a lane's participants may talk, as plain data (scenario key `dds.network`, the flags
// --interface, --peer, --discovery-server, --no-multicast of `fjr` and every node program).
// The default is loopback only: nothing reaches another interface unless it is named here.
// dds/network.cpp turns it into Fast DDS participant QoS (and `fjr profile` into XML).
#include <arpa/inet.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fjr {

struct NetworkOptions {
  // IPv4 addresses of this host's interfaces that UDPv4 may use, besides 127.0.0.1.
  std::vector<std::string> interfaces;
  // IPv4 addresses of other hosts to announce this participant to (unicast initial peers), each
  // at the well-known ports of participants 0 .. max_participants_per_host - 1.
  std::vector<std::string> peers;
  // "IP:PORT" of a Discovery Server (fjr discovery-server, fastdds discovery): the participant
  // is its client and discovers through it only. Empty: simple (peer-to-peer) discovery.
  std::string discovery_server;
  // Simple discovery by multicast (239.255.0.1 on the named interfaces). false: unicast only,
  // to the peers and to loopback, and no multicast socket at all.
  bool multicast = true;
  // Participants of one domain on one host that initial peers must reach: Fast DDS gives the
  // n-th participant of a host the unicast port 7410 + 250 domain + 2 n. 0: the default (16;
  // the launchers size it for their lanes: 3 per lane + 4).
  int max_participants_per_host = 0;

  // True when anything differs from the loopback-only default.
  bool any() const {
    return !interfaces.empty() || !peers.empty() || !discovery_server.empty() || !multicast ||
           max_participants_per_host != 0;
  }
};

// An IPv4 address in dotted-quad form (inet_pton), e.g. "10.77.0.2".
inline bool is_ipv4(const std::string& text) {
  in_addr a{};
  return inet_pton(AF_INET, text.c_str(), &a) == 1;
}

// "IP:PORT" with an IPv4 address and a port 1..65535; nullopt if not.
inline std::optional<std::pair<std::string, std::uint16_t>> parse_ip_port(const std::string& t) {
  const auto c = t.rfind(':');
  if (c == std::string::npos || c == 0 || c + 1 >= t.size()) return std::nullopt;
  const std::string ip = t.substr(0, c), port = t.substr(c + 1);
  if (!is_ipv4(ip) || port.size() > 5) return std::nullopt;
  long p = 0;
  for (char ch : port) {
    if (ch < '0' || ch > '9') return std::nullopt;
    p = p * 10 + (ch - '0');
  }
  if (p < 1 || p > 65535) return std::nullopt;
  return std::make_pair(ip, static_cast<std::uint16_t>(p));
}

// A problem with the options, as (key suffix, expected, got), or nothing. Key suffixes are
// "interfaces", "peers", "discovery_server", "max_participants_per_host"; callers prefix them
// ("dds.network." or a flag name).
struct NetworkProblem {
  std::string key, expected, got;
};
inline std::optional<NetworkProblem> network_problem(const NetworkOptions& n) {
  auto unicast_ipv4 = [](const std::string& a) {
    if (!is_ipv4(a)) return false;
    in_addr x{};
    inet_pton(AF_INET, a.c_str(), &x);
    const std::uint32_t h = ntohl(x.s_addr);
    return h != 0 && (h >> 28) != 0xE && h != 0xFFFFFFFFu;  // not 0.0.0.0, multicast, broadcast
  };
  for (const auto& a : n.interfaces)
    if (!unicast_ipv4(a))
      return NetworkProblem{"interfaces", "IPv4 unicast addresses of this host", "\"" + a + "\""};
  for (const auto& a : n.peers)
    if (!unicast_ipv4(a))
      return NetworkProblem{"peers", "IPv4 unicast addresses of other hosts", "\"" + a + "\""};
  if (!n.discovery_server.empty() && !parse_ip_port(n.discovery_server))
    return NetworkProblem{"discovery_server", "IP:PORT (e.g. 10.77.0.1:11811) or \"\"",
                          "\"" + n.discovery_server + "\""};
  if (n.max_participants_per_host < 0 || n.max_participants_per_host > 120)
    return NetworkProblem{"max_participants_per_host", "an integer from 0 (default) to 120",
                          std::to_string(n.max_participants_per_host)};
  // A Discovery Server client discovers through its server only: Fast DDS announces it to no
  // initial peer (dds/network.cpp sets none), so peers beside a server would vanish, silently.
  // multicast: false beside a server is allowed and changes nothing (a client never multicasts).
  if (!n.discovery_server.empty() && !n.peers.empty()) {
    std::string peers;
    for (const auto& a : n.peers) peers += (peers.empty() ? "\"" : ", \"") + a + "\"";
    return NetworkProblem{
        "peers",
        "no peers beside a discovery server (dds.network.discovery_server, "
        "--discovery-server): a client discovers through the server only",
        "[" + peers + "] and the discovery server \"" + n.discovery_server + "\""};
  }
  // Nothing leaves loopback unless an interface is named: peers or a server elsewhere would be
  // unreachable, silently.
  auto loopback = [](const std::string& a) { return a.rfind("127.", 0) == 0; };
  if (n.interfaces.empty()) {
    for (const auto& a : n.peers)
      if (!loopback(a))
        return NetworkProblem{"peers",
                              "peers on loopback only, unless dds.network.interfaces names the "
                              "local address to reach them from",
                              "\"" + a + "\""};
    if (const auto s = parse_ip_port(n.discovery_server); s && !loopback(s->first))
      return NetworkProblem{"discovery_server",
                            "a server on loopback, unless dds.network.interfaces names the local "
                            "address to reach it from",
                            "\"" + n.discovery_server + "\""};
  }
  return std::nullopt;
}

}  // namespace fjr
