#pragma once
// Fast DDS 2.9 set-up for fjr: the loopback-only participant factory, the control-loop QoS
// presets, partitions per lane and small typed writer/reader helpers. See docs/fast_dds.md
// for the measured facts behind each choice.
#include <atomic>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjr/core/network_options.hpp"
#include "fjr/core/stop.hpp"  // the stop flag every node loop polls
#include "fjr/dds/malformed_log.hpp"
#include "fjr/wire/lane_identity.hpp"
#include "fjr/wire/topics.hpp"

namespace fjr {

namespace dds = eprosima::fastdds::dds;

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Transport { shm_udp, udp, shm };
// "shm+udp" | "udp" | "shm"; throws DdsError naming the value otherwise.
Transport parse_transport(const std::string& text);
const char* to_string(Transport t);

// How the per-step topics (PlantState, ControlCommand) are delivered.
//  best_effort: the loop resends a step's message itself after a timeout (the default:
//               about half the round trip of reliable, docs/fast_dds.md);
//  reliable:    Fast DDS repairs loss, with heartbeats every few ms and no NACK delay.
enum class LoopReliability { best_effort, reliable };

struct DdsOptions {
  int domain_id = 42;
  Transport transport = Transport::shm_udp;
  bool data_sharing = false;  // see DdsConfig::data_sharing
  // Fast DDS XML profile file, optionally "FILE#PROFILE_NAME". Empty: the built-in
  // loopback-only participant (SHM + UDPv4 whitelisted to 127.0.0.1, builtin transports off).
  // Given: the file must exist and load, else DdsError (Fast DDS itself only logs a bad path).
  std::string profile;
  // Interfaces, peers, Discovery Server (dds/fjr/dds/network.hpp); default loopback only.
  NetworkOptions network;
  LoopReliability loop = LoopReliability::best_effort;
  // Fault injection (tests, measurements): > 0 replaces the transports by Fast DDS's
  // test_UDPv4Transport, UDP only (no SHM, no data-sharing), whitelisted to 127.0.0.1, which
  // drops this percentage of the DATA messages it sends (user and discovery data; heartbeats,
  // ack-nacks and gaps go through). Only with the built-in profile.
  double drop_data_percent = 0;
  // DDS-Security directory (`fjr security init DIR`); empty: unsecured. Given: the builtin
  // PKI-DH, Access-Permissions and AES-GCM-GMAC plugins with the files of security_role
  // (empty: the role the participant's name says, fjr-plant-lane0 -> plant; see security.hpp),
  // checked before the participant is created (SecurityError naming the bad file).
  std::string security;
  std::string security_role;
  // The participant's GUID prefix (24 hex digits); empty: the one Fast DDS makes. `fjr optimize`
  // gives fjr-optimizer one it chose (make_guid_prefix), so that the lanes it starts before
  // the optimiser can be told their owner.
  std::string guid_prefix;
};

// The participant QoS of the built-in loopback-only profile (participant lease 3 s).
// drop_data_percent > 0: the lossy test transport instead (see DdsOptions::drop_data_percent).
dds::DomainParticipantQos loopback_participant_qos(Transport t, const std::string& name,
                                                   double drop_data_percent = 0);

// Owns a participant and every entity created through it; deleting it (destructor or
// close()) removes them in order, which also removes the /dev/shm segments.
class Participant {
 public:
  // defer_enable: the participant starts disabled and announces itself only at enable(),
  // once every endpoint exists (all of them then go out in the first discovery exchange;
  // endpoints created while discovery runs were seen to stay unmatched on a loaded machine).
  Participant(const DdsOptions& opt, const std::string& name, bool defer_enable = false);
  void enable();
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds::DomainParticipant* get() const { return dp_; }
  // Known from construction on (Fast DDS computes the GUID before enable()).
  std::string prefix_hex() const;
  const DdsOptions& options() const { return opt_; }
  // Publisher / subscriber in a partition ("" = default partition); cached per partition.
  dds::Publisher* publisher(const std::string& partition);
  dds::Subscriber* subscriber(const std::string& partition);
  // Registers the type (once) and creates or finds the topic.
  dds::Topic* topic(const std::string& name, dds::TopicDataType* type_if_new);
  void close();

  // Entity teardown for Reader / Writer. A listener is kept until the participant's entities
  // are deleted: Fast DDS may still be inside one of its callbacks on a receive or event thread
  // while the entity that owns it goes away (that race corrupted the heap under foreign traffic).
  void keep_listener(std::shared_ptr<void> listener);
  // Delete one entity now if the participant is still open (nothing to do after close()).
  void delete_reader(dds::Subscriber* s, dds::DataReader* r);
  void delete_writer(dds::Publisher* p, dds::DataWriter* w);
  // Expires when the participant is closed or destroyed.
  std::weak_ptr<void> open_token() const { return open_; }
  // Samples every Reader of this participant dropped as malformed (malformed_log.hpp).
  const std::shared_ptr<MalformedLog>& malformed() const { return malformed_; }

 private:
  DdsOptions opt_;
  dds::DomainParticipant* dp_ = nullptr;
  std::shared_ptr<void> open_ = std::make_shared<int>(0);
  std::shared_ptr<MalformedLog> malformed_;
  std::vector<std::shared_ptr<void>> kept_listeners_;
  std::mutex mu_;
  std::vector<std::pair<std::string, dds::Publisher*>> pubs_;
  std::vector<std::pair<std::string, dds::Subscriber*>> subs_;
};

// Topic names (topics.hpp) and partitions.
// "fjr.lane.<lane>", or with a run scope "fjr.lane.<lane>.<scope>": the nodes a launcher starts
// get its random scope, so that two runs on one domain never see each other.
std::string lane_partition(std::uint32_t lane, const std::string& scope = "");
inline constexpr const char* kStatusPartition = "fjr.status";
std::string status_partition(const std::string& scope = "");  // "fjr.status[.<scope>]"

// GUID prefixes as 24 hex digits (lane_identity.hpp): of a participant, of a sample's writer;
// the writer's whole GUID as "<prefix>.<entity id>".
std::string prefix_hex(const eprosima::fastrtps::rtps::GuidPrefix_t& p);
std::string writer_prefix(const dds::SampleInfo& info);
std::string writer_guid_text(const dds::SampleInfo& info);
// A fresh GUID prefix for a participant of another process on this host (see
// DdsOptions::guid_prefix).
std::string make_guid_prefix(const DdsOptions& opt);

// QoS presets. All endpoints: automatic liveliness with a 1 s lease, volatile durability,
// data-sharing automatic or off per DdsOptions.
enum class TopicClass {
  step,     // PlantState, ControlCommand: the critical path (LoopReliability)
  stream,   // ReferenceSample, TraceChunk: reliable, deep history, fast heartbeats
  control,  // EpisodeSpec, Control, Ack, EpisodeResult: reliable, fast heartbeats
  status,   // LaneStatus: reliable, the latest per writer, readers keep many writers
};
dds::DataWriterQos writer_qos(TopicClass c, const DdsOptions& o);
dds::DataReaderQos reader_qos(TopicClass c, const DdsOptions& o);
// The writers of the episode record (EpisodeSpec, EpisodeResult, LaneStatus, TraceChunk):
// writer_qos(c, o) but transient-local, keeping the last `depth` samples (0: the class's
// depth), so that a recorder that joins late and asks for transient-local durability still
// gets them. fjr's own readers are volatile: they never see that history (docs/wire.md).
dds::DataWriterQos record_writer_qos(TopicClass c, const DdsOptions& o, std::int32_t depth = 0);

namespace detail {
// What the last GuardedType::deserialize that failed on this thread said, and how many failed:
// the Reader reads it around each take (deserialization runs on the taking thread).
struct DecodeFailures {
  std::uint64_t count = 0;
  std::string what;
};
inline thread_local DecodeFailures decode_failures;
}  // namespace detail

// The generated type support with a decoder that never throws: bytes that Fast CDR refuses
// (any exception: a bad encapsulation, a bool byte other than 0/1, a length past the payload's
// end, memory), and a payload longer than the type's bounds allow, make deserialize return false,
// which Fast DDS 2.9 answers by dropping the sample from the reader's history (ReadTakeCommand). An
// exception thrown instead escapes take_next_sample on the middleware's thread and ends the
// process. Every topic of a Participant registers this type, whether a Reader or a Writer comes
// first.
template <class PST>
class GuardedType : public PST {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length > this->m_typeSize) {  // the largest sample the IDL's bounds allow
      failed("longer than the type's largest sample");
      return false;
    }
    try {
      if (PST::deserialize(payload, data)) return true;
      failed("the payload ends before the sample does");
    } catch (const std::exception& e) {
      failed(e.what());
    } catch (...) {
      failed("an exception that is not a std::exception");
    }
    return false;
  }

 private:
  static void failed(const char* what) {
    auto& f = detail::decode_failures;
    ++f.count;
    f.what = std::string(what).substr(0, 160);  // Fast CDR's own text, never the payload
  }
};

// A typed writer (PST = the generated XxxPubSubType).
template <class PST>
class Writer {
 public:
  using T = typename PST::type;
  Writer(Participant& p, const char* topic, const std::string& partition, TopicClass c)
      : Writer(p, topic, partition, writer_qos(c, p.options())) {}
  Writer(Participant& p, const char* topic, const std::string& partition,
         const dds::DataWriterQos& qos)
      : p_(&p), open_(p.open_token()), listener_(std::make_shared<L>()) {
    dds::Topic* t = p.topic(topic, new GuardedType<PST>());
    pub_ = p.publisher(partition);
    w_ = pub_->create_datawriter(t, qos, listener_.get(), dds::StatusMask::publication_matched());
    if (!w_) throw DdsError(std::string("cannot create the writer of ") + topic);
    p.keep_listener(listener_);
  }
  ~Writer() {
    if (!open_.expired()) p_->delete_writer(pub_, w_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  // False once the participant is closed (its entities are gone) or when Fast DDS refuses.
  bool write(T& sample) { return !open_.expired() && w_->write(&sample); }
  int matched() const { return listener_->matched.load(); }
  dds::DataWriter* get() const { return w_; }

 private:
  struct L : dds::DataWriterListener {
    std::atomic<int> matched{0};
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      matched.store(s.current_count);
    }
  };
  Participant* p_;
  std::weak_ptr<void> open_;
  std::shared_ptr<L> listener_;
  dds::Publisher* pub_ = nullptr;
  dds::DataWriter* w_ = nullptr;
};

// A typed reader that hands every valid sample to a callback on Fast DDS's receive threads
// (several may run at once: the callback must guard shared state). Never create or delete
// entities inside the callback. Nothing from the wire reaches the callback unchecked: a sample
// that does not decode (GuardedType) or breaks the wire's rules (sample_defect(const T&), found
// by argument-dependent lookup: wire_check.hpp for fjr's types) is dropped and counted in the
// participant's MalformedLog, and an exception from the callback itself is caught there too.
template <class PST>
class Reader {
 public:
  using T = typename PST::type;
  using Callback = std::function<void(const T&, const dds::SampleInfo&)>;
  using LivelinessCallback = std::function<void(int alive, int not_alive_change)>;

  Reader(Participant& p, const char* topic, const std::string& partition, TopicClass c, Callback cb,
         LivelinessCallback live = {})
      : Reader(p, topic, partition, reader_qos(c, p.options()), std::move(cb), std::move(live)) {}
  Reader(Participant& p, const char* topic, const std::string& partition,
         const dds::DataReaderQos& qos, Callback cb, LivelinessCallback live = {})
      : p_(&p), open_(p.open_token()), listener_(std::make_shared<L>()) {
    listener_->cb = std::move(cb);
    listener_->live = std::move(live);
    listener_->topic = topic;
    listener_->malformed = p.malformed();
    dds::Topic* t = p.topic(topic, new GuardedType<PST>());
    auto mask = dds::StatusMask::data_available()
                << dds::StatusMask::subscription_matched() << dds::StatusMask::liveliness_changed();
    sub_ = p.subscriber(partition);
    r_ = sub_->create_datareader(t, qos, listener_.get(), mask);
    if (!r_) throw DdsError(std::string("cannot create the reader of ") + topic);
    p.keep_listener(listener_);
  }
  // Called with the GUID prefix of a writer that stopped matching (its participant left or
  // was lost). Set before the participant is enabled.
  void on_unmatched(std::function<void(const std::string& writer_prefix)> f) {
    std::lock_guard<std::recursive_mutex> g(listener_->mu);
    listener_->unmatched = std::move(f);
  }
  // No callback reaches the owner once this returns (one in progress is waited for); the
  // listener itself lives on in the participant until its entities are deleted.
  ~Reader() {
    listener_->detach();
    if (!open_.expired()) p_->delete_reader(sub_, r_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  int matched() const { return listener_->matched.load(); }
  dds::DataReader* get() const { return r_; }

 private:
  struct L : dds::DataReaderListener {
    Callback cb;
    LivelinessCallback live;
    std::function<void(const std::string&)> unmatched;
    std::atomic<int> matched{0};
    std::recursive_mutex mu;  // guards cb, live and sample
    T sample;
    std::string topic;
    std::shared_ptr<MalformedLog> malformed;
    void detach() {
      std::lock_guard<std::recursive_mutex> g(mu);
      cb = nullptr;
      live = nullptr;
      unmatched = nullptr;
    }
    // A failed decode drops that sample inside take_next_sample, which then goes on to the next
    // one: the writer of the first untaken sample, peeked before the take, is the one named.
    void on_data_available(dds::DataReader* r) override {
      std::lock_guard<std::recursive_mutex> g(mu);
      dds::SampleInfo info, first;
      auto& failures = detail::decode_failures;
      for (;;) {
        const bool peeked = r->get_first_untaken_info(&first) == ReturnCode_OK();
        const std::uint64_t before = failures.count;
        const bool got = r->take_next_sample(&sample, &info) == ReturnCode_OK();
        if (failures.count != before)
          malformed->drop(topic, peeked ? writer_guid_text(first) : "(unknown)", failures.what,
                          failures.count - before);
        if (!got) break;
        if (!info.valid_data || !cb) continue;
        if (const char* defect = sample_defect(sample)) {
          malformed->drop(topic, writer_guid_text(info), defect);
          continue;
        }
        try {
          cb(sample, info);
        } catch (const std::exception& e) {
          malformed->drop(topic, writer_guid_text(info),
                          std::string("refused by its handler: ") + e.what());
        }
      }
    }
    void on_subscription_matched(dds::DataReader*,
                                 const dds::SubscriptionMatchedStatus& s) override {
      matched.store(s.current_count);
      std::lock_guard<std::recursive_mutex> g(mu);
      if (s.current_count_change < 0 && unmatched)
        unmatched(prefix_hex(
            eprosima::fastrtps::rtps::iHandle2GUID(s.last_publication_handle).guidPrefix));
    }
    void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
      std::lock_guard<std::recursive_mutex> g(mu);
      if (live) live(s.alive_count, s.not_alive_count_change);
    }
  };
  static eprosima::fastrtps::types::ReturnCode_t ReturnCode_OK() {
    return eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  Participant* p_;
  std::weak_ptr<void> open_;
  std::shared_ptr<L> listener_;
  dds::Subscriber* sub_ = nullptr;
  dds::DataReader* r_ = nullptr;
};

}  // namespace fjr
