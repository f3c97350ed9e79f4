#pragma once
// NetworkOptions (fjr/core/network_options.hpp) as Fast DDS participant QoS, as a log line and
// as the equivalent Fast DDS XML profile (`fjr profile`); the Discovery Server participant
// (`fjr discovery-server`).
//
// What the options become (on top of the built-in loopback-only participant of dds.cpp):
//  * interfaces: UDPv4 whitelisted to 127.0.0.1 plus these addresses; SHM stays for same-host
//    peers. Without interfaces nothing leaves loopback.
//  * peers: unicast initial peers at the well-known metatraffic ports of participants
//    0 .. max_participants_per_host - 1 of each peer (maxInitialPeersRange), plus 127.0.0.1
//    for the participants of this host; with multicast also the multicast locator.
//  * multicast false: the metatraffic locators are unicast only (no multicast socket, nothing
//    sent to 239.255.0.1): peers must be listed.
//  * discovery_server: a CLIENT of the server at IP:PORT (GUID prefix of server id 0, the one
//    `fastdds discovery -i 0` and `fjr discovery-server` use); unicast metatraffic only.
#include <cstdint>
#include <string>

#include "fjr/core/network_options.hpp"
#include "fjr/dds/dds.hpp"

namespace fjr {

// Participants per host assumed when NetworkOptions::max_participants_per_host is 0.
inline constexpr int kDefaultParticipantsPerHost = 16;
// The lanes of one host need 3 participants each, plus the launcher, the optimiser and slack.
inline int participants_for_lanes(int lanes) {
  return 3 * lanes + 4;
}

// A combination of options that cannot work (a DdsError message), or "": interfaces, peers or
// a server with the SHM-only transport, network settings with a profile or with the lossy test
// transport, and the checks of network_problem().
std::string network_options_problem(const DdsOptions& o);

// Applies o.network to q, the built-in participant QoS of o (loopback_participant_qos).
// Throws DdsError for network_options_problem().
void apply_network(dds::DomainParticipantQos& q, const DdsOptions& o);

// One line: the transports, their interfaces, the discovery mode and its locators with the
// ports of domain o.domain_id, e.g. "udpv4 on 127.0.0.1, 10.77.0.2 + shm; simple discovery:
// multicast 239.255.0.1:7400, initial peers 10.77.0.1 (16 participants, ports 7410..7440)".
std::string describe_network(const DdsOptions& o);

// The Fast DDS XML profile file equivalent to the participant QoS of o (a participant profile
// named profile_name, also the default profile), for other tools. Throws DdsError for a
// profile or the lossy test transport.
std::string profile_xml(const DdsOptions& o, const std::string& profile_name = "fjr");

// The RTPS well-known ports of a domain (PortParameters defaults: 7400 + 250 d + offsets).
struct DomainPorts {
  std::uint32_t multicast_metatraffic, unicast_metatraffic_first, unicast_user_first;
  // participant n: unicast metatraffic first + 2 n, unicast user first + 2 n
};
DomainPorts domain_ports(int domain_id);

struct DiscoveryServerOptions {
  std::string listen;  // "IP:PORT"
  int domain_id = 42;
  int server_id = 0;  // GUID prefix 44.53.<id>.5f.45.50.52.4f.53.49.4d.41 (as fastdds discovery)
};
// The participant QoS of a Discovery Server that listens on opt.listen only (UDPv4 whitelisted
// to that address and 127.0.0.1). Throws DdsError for a bad address or id.
dds::DomainParticipantQos discovery_server_qos(const DiscoveryServerOptions& opt);
// `fjr discovery-server`: serves until SIGINT/SIGTERM, logging clients as they come and go;
// returns the exit code (2 for bad options).
int run_discovery_server(const DiscoveryServerOptions& opt, std::ostream& log);

}  // namespace fjr
