// fjr-raw-flood (tests only): a stranger on a DDS domain that answers every fjr reader it
// discovers with bytes that are not a sample of its type (issue 21, "Hostile bytes"). For each
// reader whose type name is one of fjr's (tests/support/wire_samples.hpp) it creates, in that
// reader's own partitions, a writer under the same topic and type name whose type support
// writes raw payloads: a bad encapsulation (01 00 00 00), a body cut short, lengths of
// 0xffffffff, a boolean byte of 2 (EpisodeSpec, EpisodeResult), strings ff fe (Control, Ack,
// EpisodeResult, LaneStatus), a sample too long for its type. Every 2 ms each writer sends the
// next payload of its type, for --seconds S.
//
//   fjr-raw-flood --domain D --seconds S [--security DIR --security-role ROLE]
//
// Prints "fjr-raw-flood: GUID prefix X" first and, at the end, "fjr-raw-flood: sent N raw
// samples on W writers (T topics): <topic> ..." (matched readers per writer in brackets).
// With DDS-Security it holds ROLE's certificate: a writer that the permissions refuse is
// skipped and named ("refused: <topic>").
#include <chrono>
#include <cstring>
#include <deque>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "fjr/dds/dds.hpp"
#include "fjr/lane/node_cli.hpp"
#include "fjr/wire/wire_check.hpp"
#include "wire_samples.hpp"

using namespace fjr;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

// A type support that writes the bytes it is handed under another type's name.
struct RawSample {
  std::string bytes;
};
class RawType : public fjr::dds::TopicDataType {
 public:
  explicit RawType(const std::string& name) {
    setName(name.c_str());
    m_typeSize = 65536;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto* s = static_cast<RawSample*>(data);
    if (s->bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, s->bytes.data(), s->bytes.size());
    payload->length = static_cast<std::uint32_t>(s->bytes.size());
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return
        [data] { return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

struct Seen {
  std::string topic, type;
  std::vector<std::string> partitions;
};

// Discovered readers, queued for the main thread (no entity is created in a callback).
struct Discovery : fjr::dds::DomainParticipantListener {
  std::mutex mu;
  std::deque<Seen> seen;
  void on_subscriber_discovery(fjr::dds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    Seen s{info.info.topicName().to_string(), info.info.typeName().to_string(),
           info.info.m_qos.m_partition.names()};
    std::lock_guard<std::mutex> g(mu);
    seen.push_back(std::move(s));
  }
};

struct RawWriter {
  std::string topic;
  const testing::WireSample* sample;
  fjr::dds::DataWriter* w;
  std::size_t next = 0;
  std::uint64_t sent = 0;
};

}  // namespace

int main(int argc, char** argv) {
  DdsOptions opts;
  double seconds = 10;
  CLI::App app{"fjr-raw-flood: raw malformed samples on every fjr topic (tests)", "fjr-raw-flood"};
  app.add_option("--domain", opts.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--seconds", seconds, "how long to run")->check(CLI::Range(0.1, 600.0));
  app.add_option("--security", opts.security, "DDS-Security directory (fjr security init)");
  app.add_option("--security-role", opts.security_role, "the role whose certificate to hold");
  if (const int code = parse_command_line(app, argc, argv, "fjr-raw-flood"); code >= 0) return code;
  install_stop_handlers();
  const auto samples = testing::wire_samples();
  std::map<std::string, const testing::WireSample*> by_type;
  for (const auto& s : samples) by_type[s.type_name] = &s;

  Participant p(opts, "fjr-raw-flood", true);
  Discovery disc;
  p.get()->set_listener(&disc, fjr::dds::StatusMask::none());
  p.enable();
  std::cout << "fjr-raw-flood: GUID prefix " << p.prefix_hex() << "\n" << std::flush;

  std::set<std::string> types_registered, made, refused;
  std::vector<RawWriter> writers;
  auto make_writer = [&](const Seen& s) {
    const auto it = by_type.find(s.type);
    if (it == by_type.end()) return;
    std::string key = s.topic + "|" + s.type;
    for (const auto& part : s.partitions) key += "|" + part;
    if (!made.insert(key).second) return;
    if (types_registered.insert(s.type).second)
      fjr::dds::TypeSupport(new RawType(s.type)).register_type(p.get());
    fjr::dds::Topic* t = p.get()->find_topic(s.topic, eprosima::fastrtps::Duration_t(0, 0));
    if (!t) t = p.get()->create_topic(s.topic, s.type, fjr::dds::TOPIC_QOS_DEFAULT);
    if (!t) return;
    fjr::dds::PublisherQos pq = fjr::dds::PUBLISHER_QOS_DEFAULT;
    for (const auto& part : s.partitions) pq.partition().push_back(part.c_str());
    fjr::dds::Publisher* pub = p.get()->create_publisher(pq);
    // fjr's control-class writer (reliable, liveliness lease 1 s as every fjr reader asks),
    // without data-sharing (the raw type is unbounded).
    fjr::dds::DataWriterQos wq = writer_qos(TopicClass::control, opts);
    wq.durability().kind = fjr::dds::VOLATILE_DURABILITY_QOS;
    wq.data_sharing().off();
    fjr::dds::DataWriter* w = pub ? pub->create_datawriter(t, wq) : nullptr;
    if (!w) {
      refused.insert(s.topic);
      return;
    }
    writers.push_back({s.topic, it->second, w});
  };

  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  RawSample raw;
  while (std::chrono::steady_clock::now() < until && !stop_requested()) {
    std::deque<Seen> seen;
    {
      std::lock_guard<std::mutex> g(disc.mu);
      seen.swap(disc.seen);
    }
    for (const auto& s : seen) make_writer(s);
    for (auto& w : writers) {
      const auto& hostile = w.sample->hostile;
      raw.bytes = hostile[w.next++ % hostile.size()];
      if (w.w->write(&raw)) ++w.sent;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::uint64_t sent = 0;
  std::set<std::string> topics;
  std::string per;
  for (auto& w : writers) {
    sent += w.sent;
    topics.insert(w.topic);
    fjr::dds::PublicationMatchedStatus m;
    w.w->get_publication_matched_status(m);
    per += " " + w.topic + "[" + std::to_string(m.total_count) + "]";
  }
  std::cout << "fjr-raw-flood: sent " << sent << " raw samples on " << writers.size()
            << " writers (" << topics.size() << " topics):" << per << "\n";
  for (const auto& t : refused) std::cout << "fjr-raw-flood: refused: " << t << "\n";
  std::cout << std::flush;
  p.get()->set_listener(nullptr);
  p.close();
  return 0;
}
