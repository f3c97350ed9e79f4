#include "fjr/dds/dds.hpp"

#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/attributes/LibrarySettingsAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <memory>
#include <random>

#include "fjr/core/names.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/security.hpp"

namespace fjr {

using eprosima::fastrtps::Duration_t;
using eprosima::fastrtps::types::ReturnCode_t;

Transport parse_transport(const std::string& text) {
  if (text == names::kShmUdp || text == names::kTransportAlias) return Transport::shm_udp;
  if (text == names::kUdp) return Transport::udp;
  if (text == names::kShm) return Transport::shm;
  throw DdsError("transport: expected " + names::join(names::kTransports, ", ", " or ") +
                 ", got '" + text + "'");
}

const char* to_string(Transport t) {
  switch (t) {
    case Transport::shm_udp:
      return names::kShmUdp.data();
    case Transport::udp:
      return names::kUdp.data();
    case Transport::shm:
      return names::kShm.data();
  }
  return "?";
}

std::string lane_partition(std::uint32_t lane, const std::string& scope) {
  return "fjr.lane." + std::to_string(lane) + (scope.empty() ? "" : "." + scope);
}

std::string status_partition(const std::string& scope) {
  return scope.empty() ? std::string(kStatusPartition)
                       : std::string(kStatusPartition) + "." + scope;
}

std::string prefix_hex(const eprosima::fastrtps::rtps::GuidPrefix_t& p) {
  GuidPrefixBytes b{};
  std::copy(p.value, p.value + 12, b.begin());
  return prefix_hex(b);
}

std::string writer_prefix(const dds::SampleInfo& info) {
  return prefix_hex(info.sample_identity.writer_guid().guidPrefix);
}

std::string writer_guid_text(const dds::SampleInfo& info) {
  const auto& g = info.sample_identity.writer_guid();
  char e[16];
  std::snprintf(e, sizeof e, "%02x%02x%02x%02x", g.entityId.value[0], g.entityId.value[1],
                g.entityId.value[2], g.entityId.value[3]);
  return prefix_hex(g.guidPrefix) + "." + e;
}

std::string make_guid_prefix(const DdsOptions& opt) {
  // Fast DDS's own prefix of a participant in this process (vendor, host, process, id); the
  // process and id bytes are then made random, so that the prefix is unique on the host.
  DdsOptions o = opt;
  o.guid_prefix.clear();
  o.security.clear();                      // only the host part of the prefix is wanted
  Participant tmp(o, "fjr-prefix", true);  // never enabled: nothing goes on the wire
  GuidPrefixBytes b{};
  const auto& g = tmp.get()->guid().guidPrefix;
  std::copy(g.value, g.value + 12, b.begin());
  std::random_device rd;
  for (std::size_t i = 4; i < 12; ++i) b[i] = static_cast<std::uint8_t>(rd());
  return prefix_hex(b);
}

std::string Participant::prefix_hex() const {
  return fjr::prefix_hex(dp_->guid().guidPrefix);
}

dds::DomainParticipantQos loopback_participant_qos(Transport t, const std::string& name,
                                                   double drop_data_percent) {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  // Network safety: never the builtin transports (they announce on every interface).
  q.transport().use_builtin_transports = false;
  if (drop_data_percent > 0) {
    // Loss injection: UDP only through the test shim, which drops a percentage of the DATA
    // submessages it sends. Still loopback only.
    auto lossy = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    lossy->interfaceWhiteList.push_back("127.0.0.1");
    lossy->dropDataMessagesPercentage =
        static_cast<std::uint8_t>(std::lround(std::min(100.0, drop_data_percent)));
    q.transport().user_transports.push_back(lossy);
    t = Transport::udp;  // no SHM below
  } else if (t == Transport::shm_udp || t == Transport::shm) {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    // On a loaded 2-core machine a starved listener misses the 1 s default health check and
    // its port is then treated as dead, which silently stops discovery traffic to it: be
    // patient, and give the ports room for bursts (64 members x deep histories).
    shm->healthy_check_timeout_ms(10'000);
    shm->port_queue_capacity(1024);
    shm->segment_size(2 * 1024 * 1024);
    q.transport().user_transports.push_back(shm);
  }
  if (drop_data_percent <= 0 && (t == Transport::shm_udp || t == Transport::udp)) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");  // loopback only, multicast over lo too
    q.transport().user_transports.push_back(udp);
  }
  auto& disc = q.wire_protocol().builtin.discovery_config;
  disc.leaseDuration = Duration_t(3, 0);  // a dead peer in ~3 s
  disc.leaseDuration_announcementperiod = Duration_t(0, 500'000'000);
  disc.initial_announcements.count = 5;
  disc.initial_announcements.period = Duration_t(0, 30'000'000);  // match fast at start
  return q;
}

namespace {

// "FILE#NAME" -> (FILE, NAME)
std::pair<std::string, std::string> split_profile(const std::string& p) {
  auto pos = p.rfind('#');
  if (pos == std::string::npos) return {p, ""};
  return {p.substr(0, pos), p.substr(pos + 1)};
}

}  // namespace

Participant::Participant(const DdsOptions& opt, const std::string& name, bool defer_enable)
    : opt_(opt), malformed_(std::make_shared<MalformedLog>(name)) {
  auto* f = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos q;
  if (!(opt.drop_data_percent >= 0 && opt.drop_data_percent <= 100))
    throw DdsError("drop_data_percent: expected a number in [0, 100], got " +
                   std::to_string(opt.drop_data_percent));
  if (const std::string np = network_options_problem(opt); !np.empty()) throw DdsError(np);
  if (opt.profile.empty()) {
    q = loopback_participant_qos(opt.transport, name, opt.drop_data_percent);
    apply_network(q, opt);  // interfaces, peers, Discovery Server (network.cpp)
  } else if (opt.drop_data_percent > 0) {
    throw DdsError("drop_data_percent needs the built-in loopback profile, not '" + opt.profile +
                   "'");
  } else {
    auto [file, prof] = split_profile(opt.profile);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) {
      throw DdsError("profile '" + file + "': no such file");
    }
    if (f->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("profile '" + file + "': Fast DDS could not load it (see its log above)");
    }
    if (prof.empty()) {
      q = f->get_default_participant_qos();
    } else if (f->get_participant_qos_from_profile(prof, q) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("profile '" + file + "': no participant profile named '" + prof + "'");
    }
    if (q.name().to_string().empty()) q.name(name);
  }
  if (!opt.security.empty()) {
    const std::string role = opt.security_role.empty() ? security_role_of(name) : opt.security_role;
    for (auto& [k, v] : security_properties(opt.security, role))
      q.properties().properties().emplace_back(k, v);
  }
  if (!opt.guid_prefix.empty()) {
    auto pre = parse_prefix_hex(opt.guid_prefix);
    if (!pre) throw DdsError("guid prefix '" + opt.guid_prefix + "': expected 24 hex digits");
    std::copy(pre->begin(), pre->end(), q.wire_protocol().prefix.value);
  }
  static std::mutex factory_mu;  // the factory's autoenable flag is process-wide
  std::lock_guard<std::mutex> fg(factory_mu);
  // Intra-process delivery between two participants of one process deadlocked Fast DDS 2.9
  // here: a liveliness timer of one participant delivering into the other while that one was
  // being deleted (both threads waiting in ResourceEvent::unregister_timer / WLPListener).
  // Samples between participants of one process go through the transports instead.
  static const bool intraprocess_off = [] {
    eprosima::fastrtps::LibrarySettingsAttributes ls;
    ls.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(ls);
    return true;
  }();
  (void)intraprocess_off;
  dds::DomainParticipantFactoryQos fq;
  f->get_qos(fq);
  fq.entity_factory().autoenable_created_entities = !defer_enable;
  f->set_qos(fq);
  dp_ = f->create_participant(static_cast<dds::DomainId_t>(opt.domain_id), q, nullptr,
                              dds::StatusMask::none());
  fq.entity_factory().autoenable_created_entities = true;
  f->set_qos(fq);
  if (!dp_)
    throw DdsError("cannot create the DDS participant on domain " + std::to_string(opt.domain_id));
}

Participant::~Participant() {
  close();
}

void Participant::enable() {
  std::lock_guard<std::mutex> g(mu_);
  if (dp_ && dp_->enable() != ReturnCode_t::RETCODE_OK)
    throw DdsError("cannot enable the participant");
}

void Participant::close() {
  std::lock_guard<std::mutex> g(mu_);
  if (!dp_) return;
  open_.reset();  // Reader / Writer destructors from now on leave the entities alone
  dp_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(dp_);
  dp_ = nullptr;
  pubs_.clear();
  subs_.clear();
  kept_listeners_.clear();  // no callback can run any more
}

void Participant::keep_listener(std::shared_ptr<void> listener) {
  std::lock_guard<std::mutex> g(mu_);
  kept_listeners_.push_back(std::move(listener));
}

void Participant::delete_reader(dds::Subscriber* s, dds::DataReader* r) {
  std::lock_guard<std::mutex> g(mu_);
  if (dp_ && s && r) s->delete_datareader(r);
}

void Participant::delete_writer(dds::Publisher* p, dds::DataWriter* w) {
  std::lock_guard<std::mutex> g(mu_);
  if (dp_ && p && w) p->delete_datawriter(w);
}

dds::Publisher* Participant::publisher(const std::string& partition) {
  std::lock_guard<std::mutex> g(mu_);
  for (auto& [n, p] : pubs_)
    if (n == partition) return p;
  dds::PublisherQos q = dds::PUBLISHER_QOS_DEFAULT;
  if (!partition.empty()) q.partition().push_back(partition.c_str());
  dds::Publisher* p = dp_->create_publisher(q, nullptr, dds::StatusMask::none());
  if (!p) throw DdsError("cannot create a publisher in partition " + partition);
  pubs_.emplace_back(partition, p);
  return p;
}

dds::Subscriber* Participant::subscriber(const std::string& partition) {
  std::lock_guard<std::mutex> g(mu_);
  for (auto& [n, s] : subs_)
    if (n == partition) return s;
  dds::SubscriberQos q = dds::SUBSCRIBER_QOS_DEFAULT;
  if (!partition.empty()) q.partition().push_back(partition.c_str());
  dds::Subscriber* s = dp_->create_subscriber(q, nullptr, dds::StatusMask::none());
  if (!s) throw DdsError("cannot create a subscriber in partition " + partition);
  subs_.emplace_back(partition, s);
  return s;
}

dds::Topic* Participant::topic(const std::string& name, dds::TopicDataType* type_if_new) {
  std::lock_guard<std::mutex> g(mu_);
  dds::TypeSupport ts(type_if_new);  // owns it
  ts->auto_fill_type_object(false);
  ts->auto_fill_type_information(false);
  if (!dp_->find_type(ts->getName()).empty() || ts.register_type(dp_) == ReturnCode_t::RETCODE_OK) {
    // registered
  } else {
    throw DdsError("cannot register type " + std::string(ts->getName()));
  }
  if (auto* d = dp_->lookup_topicdescription(name)) {
    if (auto* t = dynamic_cast<dds::Topic*>(d)) return t;
  }
  dds::Topic* t = dp_->create_topic(name, ts->getName(), dds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create topic " + name);
  return t;
}

namespace {

constexpr std::int64_t ms(std::int64_t v) {
  return v * 1'000'000;
}

Duration_t dur_ns(std::int64_t ns) {
  return Duration_t(static_cast<std::int32_t>(ns / 1'000'000'000),
                    static_cast<std::uint32_t>(ns % 1'000'000'000));
}

// This host's shared-memory unicast locator on PORT. Only the SHM transport knows how it names
// this host: a transport object that is never initialised (no segment, no port) tells it.
eprosima::fastrtps::rtps::Locator_t shm_unicast_locator(std::uint32_t port) {
  static const eprosima::fastrtps::rtps::Locator_t host = [] {
    const eprosima::fastdds::rtps::SharedMemTransportDescriptor d;
    const std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> t(d.create_transport());
    eprosima::fastrtps::rtps::LocatorList_t l;
    t->getDefaultUnicastLocators(l, 0);
    return *l.begin();
  }();
  eprosima::fastrtps::rtps::Locator_t l = host;
  l.port = port;
  return l;
}

// A shared-memory port of this process's own for one step reader: unique on the host while the
// process lives (it is made of the pid), 64 per process. Fast DDS opens an endpoint's explicit
// port exclusively and, unlike the participant's ports, does not move to another one when it is
// taken, so the port must be free: the participants' own ports are below 65536 (7400 + 250 d +
// ...), these start at 2^20. A port with port 0 is not filled in with the participant's port for
// SHM (both processes of a ping-pong then opened port 0 and one of them heard nothing).
std::uint32_t private_shm_port() {
  static std::atomic<std::uint32_t> next{0};
  return (1u << 20) + static_cast<std::uint32_t>(getpid()) * 64u + next++ % 64u;
}

// Whether the step readers (PlantState, ControlCommand) announce one shared-memory locator of
// their own instead of the participant's SHM + UDP pair: on the built-in shm+udp profile only.
bool step_reader_shm_only(const DdsOptions& o) {
  return o.profile.empty() && o.drop_data_percent <= 0 && o.transport == Transport::shm_udp &&
         !o.network.any() && o.security.empty();
}

template <class Q>
void common(Q& q, const DdsOptions& o) {
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = dur_ns(ms(1000));
  if (o.data_sharing && o.drop_data_percent <= 0) {  // loss tests really go through UDP
    q.data_sharing().automatic();
  } else {
    q.data_sharing().off();
  }
}

void reliable_writer(dds::DataWriterQos& q, std::int64_t hb_ns) {
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = dur_ns(ms(100));
  auto& t = q.reliable_writer_qos().times;
  t.heartbeatPeriod = dur_ns(hb_ns);
  t.nackResponseDelay = dur_ns(0);
  t.nackSupressionDuration = dur_ns(0);
  t.initialHeartbeatDelay = dur_ns(ms(1));
}

void reliable_reader(dds::DataReaderQos& q) {
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  auto& t = q.reliable_reader_qos().times;
  t.heartbeatResponseDelay = dur_ns(0);
  t.initialAcknackDelay = dur_ns(ms(1));
}

}  // namespace

dds::DataWriterQos writer_qos(TopicClass c, const DdsOptions& o) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  common(q, o);
  q.liveliness().announcement_period = dur_ns(ms(250));
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  switch (c) {
    case TopicClass::step:
      if (o.loop == LoopReliability::reliable) {
        reliable_writer(q, ms(5));
        q.history().depth = 4;
      } else {
        q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
        q.history().depth = 1;
      }
      break;
    case TopicClass::stream:
      reliable_writer(q, ms(10));
      q.history().depth = 64;
      break;
    case TopicClass::control:
      reliable_writer(q, ms(10));
      q.history().depth = 16;
      break;
    case TopicClass::status:
      reliable_writer(q, ms(50));
      q.history().depth = 1;
      break;
  }
  q.resource_limits().max_samples = q.history().depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = q.history().depth;
  return q;
}

dds::DataWriterQos record_writer_qos(TopicClass c, const DdsOptions& o, std::int32_t depth) {
  dds::DataWriterQos q = writer_qos(c, o);
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  if (depth > 0) {
    q.history().depth = depth;
    q.resource_limits().max_samples = depth;
    q.resource_limits().max_samples_per_instance = depth;
  }
  return q;
}

dds::DataReaderQos reader_qos(TopicClass c, const DdsOptions& o) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  common(q, o);
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  switch (c) {
    case TopicClass::step:
      // Deep enough that stray samples (resends, duplicates) never evict the awaited one.
      if (o.loop == LoopReliability::reliable) {
        reliable_reader(q);
      } else {
        q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      }
      q.history().depth = 16;
      // Fast DDS 2.9 sends a sample to every locator a reader announces: with the
      // participant's SHM + UDP pair each step sample went twice, at twice the round trip.
      // Only fjr's own nodes on this host write these topics, so shared memory alone serves.
      if (step_reader_shm_only(o)) {
        q.endpoint().unicast_locator_list.clear();
        q.endpoint().unicast_locator_list.push_back(shm_unicast_locator(private_shm_port()));
      }
      break;
    case TopicClass::stream:
      reliable_reader(q);
      q.history().depth = 128;
      break;
    case TopicClass::control:
      reliable_reader(q);
      q.history().depth = 64;
      break;
    case TopicClass::status:
      reliable_reader(q);
      q.history().depth = 256;
      break;
  }
  q.resource_limits().max_samples = q.history().depth;
  q.resource_limits().max_instances = 1;
  q.resource_limits().max_samples_per_instance = q.history().depth;
  return q;
}

}  // namespace fjr
