#include "fjr/dds/network.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/PortParameters.h>
#include <fastdds/rtps/transport/SocketTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <sstream>

namespace fjr {

namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::SocketTransportDescriptor;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;

namespace {

constexpr const char* kMulticastGroup = "239.255.0.1";  // the RTPS default metatraffic group

int per_host(const NetworkOptions& n) {
  return n.max_participants_per_host > 0 ? n.max_participants_per_host
                                         : kDefaultParticipantsPerHost;
}

rtps::Locator_t udp_locator(const std::string& ip, std::uint32_t port) {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(l, ip);
  l.port = port;
  return l;
}

bool has_udp(Transport t) {
  return t == Transport::udp || t == Transport::shm_udp;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The interfaces UDPv4 may use: loopback first, then the named ones (no duplicates).
std::vector<std::string> whitelist(const NetworkOptions& n) {
  std::vector<std::string> w = {"127.0.0.1"};
  for (const auto& a : n.interfaces)
    if (std::find(w.begin(), w.end(), a) == w.end()) w.push_back(a);
  return w;
}

// The unicast initial peers: every named peer, and loopback for this host's participants.
std::vector<std::string> peer_hosts(const NetworkOptions& n) {
  std::vector<std::string> p = {"127.0.0.1"};
  for (const auto& a : n.peers)
    if (std::find(p.begin(), p.end(), a) == p.end()) p.push_back(a);
  return p;
}

}  // namespace

DomainPorts domain_ports(int domain_id) {
  rtps::PortParameters p;
  const auto d = static_cast<std::uint32_t>(domain_id);
  return {p.getMulticastPort(d), p.getUnicastPort(d, 0),
          p.portBase + p.domainIDGain * d + p.offsetd3};
}

std::string network_options_problem(const DdsOptions& o) {
  const NetworkOptions& n = o.network;
  if (const auto p = network_problem(n))
    return "network " + p->key + ": expected " + p->expected + ", got " + p->got;
  if (!n.any()) return "";
  if (!o.profile.empty())
    return "network settings (interfaces, peers, discovery server, multicast) cannot be combined "
           "with the profile '" +
           o.profile + "', which sets them itself";
  if (o.drop_data_percent > 0)
    return "network settings cannot be combined with the lossy test transport (loopback only)";
  if (!has_udp(o.transport) &&
      (!n.interfaces.empty() || !n.peers.empty() || !n.discovery_server.empty()))
    return "network interfaces, peers and a discovery server need UDP: transport 'shm' never "
           "leaves the host (use udp or shm+udp)";
  return "";
}

void apply_network(dds::DomainParticipantQos& q, const DdsOptions& o) {
  if (const std::string p = network_options_problem(o); !p.empty()) throw DdsError(p);
  const NetworkOptions& n = o.network;
  if (!n.any()) return;
  const std::vector<std::string> allowed = whitelist(n);
  for (auto& t : q.transport().user_transports) {
    if (auto s = std::dynamic_pointer_cast<SocketTransportDescriptor>(t)) {
      s->interfaceWhiteList = allowed;
      s->maxInitialPeersRange = static_cast<std::uint32_t>(per_host(n));
    }
  }
  auto& b = q.wire_protocol().builtin;
  const DomainPorts ports = domain_ports(o.domain_id);
  const bool unicast_only = !n.multicast || !n.discovery_server.empty();
  if (unicast_only) {
    // Port 0 on the ANY address: Fast DDS puts in this participant's well-known port and
    // expands ANY to the whitelisted interfaces. No multicast locator at all.
    b.metatrafficUnicastLocatorList.clear();
    b.metatrafficMulticastLocatorList.clear();
    b.metatrafficUnicastLocatorList.push_back(udp_locator("0.0.0.0", 0));
  }
  if (!n.discovery_server.empty()) {
    const auto server = parse_ip_port(n.discovery_server);
    auto& disc = b.discovery_config;
    disc.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    rtps::RemoteServerAttributes r;
    rtps::get_server_client_default_guidPrefix(0, r.guidPrefix);
    r.metatrafficUnicastLocatorList.push_back(udp_locator(server->first, server->second));
    disc.m_DiscoveryServers.clear();
    disc.m_DiscoveryServers.push_back(r);
    return;
  }
  if (!n.peers.empty() || unicast_only) {
    b.initialPeersList.clear();
    for (const auto& h : peer_hosts(n)) b.initialPeersList.push_back(udp_locator(h, 0));
    if (n.multicast)
      b.initialPeersList.push_back(udp_locator(kMulticastGroup, ports.multicast_metatraffic));
  }
}

std::string describe_network(const DdsOptions& o) {
  std::ostringstream s;
  const DomainPorts p = domain_ports(o.domain_id);
  if (!o.profile.empty()) {
    s << "Fast DDS profile " << o.profile << " (transports and discovery as it says)";
    return s.str();
  }
  const NetworkOptions& n = o.network;
  if (o.drop_data_percent > 0) {
    s << "lossy test udpv4 on 127.0.0.1 (drops " << o.drop_data_percent << " % of DATA)";
  } else {
    if (has_udp(o.transport)) s << "udpv4 on " << join(whitelist(n));
    if (o.transport == Transport::shm_udp) s << " + ";
    if (o.transport != Transport::udp) s << "shm";
  }
  s << " (domain " << o.domain_id << "); ";
  const int k = per_host(n);
  auto range = [&](const std::vector<std::string>& hosts) {
    std::ostringstream r;
    r << join(hosts) << " (" << k << " participants per host, ports " << p.unicast_metatraffic_first
      << ".." << p.unicast_metatraffic_first + 2 * (k - 1) << ")";
    return r.str();
  };
  if (!n.discovery_server.empty()) {
    s << "discovery server client of " << n.discovery_server << " (server id 0), unicast only";
  } else if (!n.multicast) {
    s << "simple discovery, unicast only, initial peers " << range(peer_hosts(n));
  } else if (!n.peers.empty()) {
    s << "simple discovery: multicast " << kMulticastGroup << ":" << p.multicast_metatraffic
      << ", initial peers " << range(peer_hosts(n));
  } else {
    s << "simple discovery: multicast " << kMulticastGroup << ":" << p.multicast_metatraffic;
  }
  s << "; user data unicast from port " << p.unicast_user_first;
  return s.str();
}

namespace {

std::string xml_locator(const std::string& ip, std::uint32_t port) {
  std::ostringstream s;
  s << "<locator><udpv4><address>" << ip << "</address>";
  if (port) s << "<port>" << port << "</port>";
  s << "</udpv4></locator>";
  return s.str();
}

std::string xml_duration(const eprosima::fastrtps::Duration_t& d) {
  return "<sec>" + std::to_string(d.seconds) + "</sec><nanosec>" + std::to_string(d.nanosec) +
         "</nanosec>";
}

}  // namespace

std::string profile_xml(const DdsOptions& o, const std::string& profile_name) {
  if (!o.profile.empty())
    throw DdsError("a profile is written from the built-in settings, not from the profile '" +
                   o.profile + "'");
  if (o.drop_data_percent > 0) throw DdsError("the lossy test transport has no XML form");
  // The XML is written from the QoS the code builds, so the two cannot drift apart
  // (tests/dds/test_network.cpp loads it back and compares).
  dds::DomainParticipantQos q = loopback_participant_qos(o.transport, profile_name, 0);
  apply_network(q, o);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Written by `fjr profile`: " << describe_network(o) << " -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
    << "  <profiles>\n    <transport_descriptors>\n";
  std::vector<std::string> ids;
  int i = 0;
  for (const auto& t : q.transport().user_transports) {
    const std::string id = profile_name + "_transport_" + std::to_string(i++);
    ids.push_back(id);
    x << "      <transport_descriptor>\n        <transport_id>" << id << "</transport_id>\n";
    if (auto shm = std::dynamic_pointer_cast<SharedMemTransportDescriptor>(t)) {
      x << "        <type>SHM</type>\n        <segment_size>" << shm->segment_size()
        << "</segment_size>\n        <port_queue_capacity>" << shm->port_queue_capacity()
        << "</port_queue_capacity>\n        <healthy_check_timeout_ms>"
        << shm->healthy_check_timeout_ms() << "</healthy_check_timeout_ms>\n";
    } else if (auto udp = std::dynamic_pointer_cast<UDPv4TransportDescriptor>(t)) {
      x << "        <type>UDPv4</type>\n        <maxInitialPeersRange>" << udp->maxInitialPeersRange
        << "</maxInitialPeersRange>\n        <interfaceWhiteList>\n";
      for (const auto& a : udp->interfaceWhiteList)
        x << "          <address>" << a << "</address>\n";
      x << "        </interfaceWhiteList>\n";
    }
    x << "      </transport_descriptor>\n";
  }
  x << "    </transport_descriptors>\n";
  x << "    <participant profile_name=\"" << profile_name << "\" is_default_profile=\"true\">\n"
    << "      <rtps>\n        <name>" << profile_name << "</name>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n        <userTransports>\n";
  for (const auto& id : ids) x << "          <transport_id>" << id << "</transport_id>\n";
  x << "        </userTransports>\n        <builtin>\n          <discovery_config>\n";
  const auto& b = q.wire_protocol().builtin;
  const auto& d = b.discovery_config;
  if (d.discoveryProtocol == rtps::DiscoveryProtocol_t::CLIENT) {
    x << "            <discoveryProtocol>CLIENT</discoveryProtocol>\n"
      << "            <discoveryServersList>\n";
    for (const auto& r : d.m_DiscoveryServers) {
      std::ostringstream pfx;
      pfx << r.guidPrefix;
      x << "              <RemoteServer prefix=\"" << pfx.str() << "\">\n"
        << "                <metatrafficUnicastLocatorList>\n";
      for (const auto& l : r.metatrafficUnicastLocatorList)
        x << "                  " << xml_locator(rtps::IPLocator::ip_to_string(l), l.port) << "\n";
      x << "                </metatrafficUnicastLocatorList>\n              </RemoteServer>\n";
    }
    x << "            </discoveryServersList>\n";
  }
  x << "            <leaseDuration>" << xml_duration(d.leaseDuration) << "</leaseDuration>\n"
    << "            <leaseAnnouncement>" << xml_duration(d.leaseDuration_announcementperiod)
    << "</leaseAnnouncement>\n"
    << "            <initialAnnouncements><count>" << d.initial_announcements.count
    << "</count><period>" << xml_duration(d.initial_announcements.period)
    << "</period></initialAnnouncements>\n"
    << "          </discovery_config>\n";
  if (!b.metatrafficUnicastLocatorList.empty()) {
    x << "          <metatrafficUnicastLocatorList>\n";
    for (const auto& l : b.metatrafficUnicastLocatorList)
      x << "            " << xml_locator(rtps::IPLocator::ip_to_string(l), l.port) << "\n";
    x << "          </metatrafficUnicastLocatorList>\n";
  }
  if (!b.initialPeersList.empty()) {
    x << "          <initialPeersList>\n";
    for (const auto& l : b.initialPeersList)
      x << "            " << xml_locator(rtps::IPLocator::ip_to_string(l), l.port) << "\n";
    x << "          </initialPeersList>\n";
  }
  x << "        </builtin>\n      </rtps>\n    </participant>\n  </profiles>\n</dds>\n";
  return x.str();
}

dds::DomainParticipantQos discovery_server_qos(const DiscoveryServerOptions& opt) {
  const auto ep = parse_ip_port(opt.listen);
  if (!ep)
    throw DdsError("key '--listen': expected IP:PORT (e.g. 10.77.0.1:11811), got \"" + opt.listen +
                   "\"");
  if (opt.server_id < 0 || opt.server_id > 255)
    throw DdsError("key '--id': expected an integer from 0 to 255, got " +
                   std::to_string(opt.server_id));
  if (opt.domain_id < 0 || opt.domain_id > 232)
    throw DdsError("key '--domain': expected an integer from 0 to 232, got " +
                   std::to_string(opt.domain_id));
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name("fjr-discovery-server");
  q.transport().use_builtin_transports = false;
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  if (ep->first != "127.0.0.1") udp->interfaceWhiteList.push_back(ep->first);
  q.transport().user_transports.push_back(udp);
  auto& b = q.wire_protocol().builtin;
  b.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::SERVER;
  rtps::get_server_client_default_guidPrefix(opt.server_id, q.wire_protocol().prefix);
  b.metatrafficUnicastLocatorList.push_back(udp_locator(ep->first, ep->second));
  b.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(3, 0);
  b.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(0, 500'000'000);
  return q;
}

}  // namespace fjr
