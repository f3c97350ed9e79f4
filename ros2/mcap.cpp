#include "fjr/ros2/mcap.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "fjr/ros2/ros2.hpp"

namespace fjr::ros2 {

namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const std::array<std::uint32_t, 256>& crc_table() {
  static const std::array<std::uint32_t, 256> t = [] {
    std::array<std::uint32_t, 256> a{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      a[i] = c;
    }
    return a;
  }();
  return t;
}

// Little-endian serialisation of the format's field types.
struct Bytes {
  std::vector<std::uint8_t> b;
  template <class T>
  Bytes& num(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
    return *this;
  }
  Bytes& raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const std::uint8_t*>(p);
    b.insert(b.end(), c, c + n);
    return *this;
  }
  Bytes& str(const std::string& s) {  // String: uint32 byte length, bytes
    num(static_cast<std::uint32_t>(s.size()));
    return raw(s.data(), s.size());
  }
  Bytes& map(const std::map<std::string, std::string>& m) {  // Map<string, string>
    Bytes e;
    for (const auto& [k, v] : m) e.str(k).str(v);
    num(static_cast<std::uint32_t>(e.b.size()));
    return raw(e.b.data(), e.b.size());
  }
};

std::vector<std::uint8_t> framed(std::uint8_t op, const std::vector<std::uint8_t>& content) {
  Bytes r;
  r.num(op).num(static_cast<std::uint64_t>(content.size())).raw(content.data(), content.size());
  return r.b;
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc) {
  const auto& t = crc_table();
  std::uint32_t c = ~crc;
  for (std::size_t i = 0; i < n; ++i) c = t[(c ^ data[i]) & 0xFFu] ^ (c >> 8);
  return ~c;
}

McapWriter::McapWriter(const std::string& path, const std::string& profile,
                       const std::string& library)
    : path_(path) {
  f_ = std::fopen(path.c_str(), "wb");
  if (!f_) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  put(std::vector<std::uint8_t>(kMagic, kMagic + 8));
  Bytes h;
  h.str(profile).str(library);
  record(kHeader, h.b);
}

McapWriter::~McapWriter() {
  if (f_) std::fclose(f_);
}

void McapWriter::put(const std::vector<std::uint8_t>& bytes) {
  if (!f_) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), f_) != bytes.size()) failed_ = true;
  crc_ = crc32(bytes.data(), bytes.size(), crc_);
  offset_ += bytes.size();
}

void McapWriter::record(std::uint8_t op, const std::vector<std::uint8_t>& content) {
  put(framed(op, content));
}

std::uint16_t McapWriter::add_schema(const std::string& name, const std::string& encoding,
                                     const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 is "no schema"
  Bytes s;
  s.num(id).str(name).str(encoding).str(data);  // data: uint32 length-prefixed bytes
  schemas_.push_back(s.b);
  record(kSchema, s.b);
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                      const std::string& message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  const auto id = static_cast<std::uint16_t>(channels_.size());
  Bytes c;
  c.num(id).num(schema_id).str(topic).str(message_encoding).map(metadata);
  channels_.push_back(c.b);
  per_channel_[id] = 0;
  record(kChannel, c.b);
  return id;
}

void McapWriter::add_message(std::uint16_t channel_id, std::uint32_t sequence,
                             std::uint64_t log_time, std::uint64_t publish_time,
                             const std::uint8_t* data, std::size_t size) {
  Bytes m;
  m.num(channel_id).num(sequence).num(log_time).num(publish_time).raw(data, size);
  record(kMessage, m.b);
  if (message_count_ == 0 || log_time < start_time_) start_time_ = log_time;
  if (message_count_ == 0 || log_time > end_time_) end_time_ = log_time;
  ++message_count_;
  ++per_channel_[channel_id];
}

void McapWriter::add_metadata(const std::string& name,
                              const std::map<std::string, std::string>& entries) {
  Bytes m;
  m.str(name).map(entries);
  const std::uint64_t at = offset_;
  record(kMetadata, m.b);
  metadata_.push_back({at, offset_ - at, name});
}

void McapWriter::close() {
  if (!f_) return;
  Bytes de;
  de.num(crc_);  // every byte from the file's start up to this record
  record(kDataEnd, de.b);

  // The summary, grouped by opcode, and one Summary Offset per group.
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  std::vector<std::uint8_t> offsets;
  auto group = [&](std::uint8_t op, const std::vector<std::vector<std::uint8_t>>& contents) {
    if (contents.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& c : contents) {
      const auto r = framed(op, c);
      summary_crc = crc32(r.data(), r.size(), summary_crc);
      put(r);
    }
    Bytes so;
    so.num(op).num(start).num(offset_ - start);
    const auto r = framed(kSummaryOffset, so.b);
    offsets.insert(offsets.end(), r.begin(), r.end());
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  Bytes st;
  st.num(message_count_)
      .num(static_cast<std::uint16_t>(schemas_.size()))
      .num(static_cast<std::uint32_t>(channels_.size()))
      .num(std::uint32_t{0})  // attachments
      .num(static_cast<std::uint32_t>(metadata_.size()))
      .num(std::uint32_t{0})  // chunks
      .num(start_time_)
      .num(end_time_);
  Bytes counts;  // Map<uint16, uint64>
  for (const auto& [id, n] : per_channel_) counts.num(id).num(n);
  st.num(static_cast<std::uint32_t>(counts.b.size())).raw(counts.b.data(), counts.b.size());
  group(kStatistics, {st.b});
  std::vector<std::vector<std::uint8_t>> mi;
  for (const auto& m : metadata_) {
    Bytes b;
    b.num(m.offset).num(m.length).str(m.name);
    mi.push_back(b.b);
  }
  group(kMetadataIndex, mi);
  const std::uint64_t summary_offset_start = offset_;
  summary_crc = crc32(offsets.data(), offsets.size(), summary_crc);
  put(offsets);

  Bytes ft;  // the Footer's CRC covers its own opcode, length and both offsets
  ft.num(kFooter).num(std::uint64_t{20}).num(summary_start).num(summary_offset_start);
  summary_crc = crc32(ft.b.data(), ft.b.size(), summary_crc);
  ft.num(summary_crc);
  put(ft.b);
  put(std::vector<std::uint8_t>(kMagic, kMagic + 8));
  const bool ok = std::fflush(f_) == 0 && !failed_;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) throw std::runtime_error("could not write " + path_);
}

std::string ros2msg_schema(const std::string& ros_type) {
  const std::string sep =
      "================================================================================\n";
  const std::string time = "int32 sec\nuint32 nanosec\n";
  const std::string header = "builtin_interfaces/Time stamp\nstring frame_id\n";
  if (ros_type == kJointStateRosType)
    return "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n"
           "float64[] effort\n" +
           sep + "MSG: std_msgs/Header\n" + header + sep + "MSG: builtin_interfaces/Time\n" + time;
  if (ros_type == kFloat64MultiArrayRosType)
    return "std_msgs/MultiArrayLayout layout\nfloat64[] data\n" + sep +
           "MSG: std_msgs/MultiArrayLayout\nstd_msgs/MultiArrayDimension[] dim\nuint32 "
           "data_offset\n" +
           sep + "MSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n";
  if (ros_type == "std_msgs/msg/Float64") return "float64 data\n";
  throw std::invalid_argument("no ros2msg schema for " + ros_type);
}

struct McapEpisodeRecorder::Impl {
  McapWriter w;
  std::int64_t h_ns;
  std::uint16_t joints, commands, reference, errors;
  std::uint32_t seq = 0;
  JointStateType js_type;
  Float64MultiArrayType fa_type;

  Impl(const std::string& path, const std::string& ns, std::int64_t h)
      : w(path, "ros2", "fjr"), h_ns(h) {
    const std::uint16_t s_js =
        w.add_schema(kJointStateRosType, "ros2msg", ros2msg_schema(kJointStateRosType));
    const std::uint16_t s_fa = w.add_schema(kFloat64MultiArrayRosType, "ros2msg",
                                            ros2msg_schema(kFloat64MultiArrayRosType));
    joints = w.add_channel(s_js, ros_name(ns, kJointStates), "cdr");
    commands = w.add_channel(s_fa, ros_name(ns, kCommands), "cdr");
    reference = w.add_channel(s_js, ros_name(ns, kReference), "cdr");
    errors = w.add_channel(s_fa, ros_name(ns, kErrors), "cdr");
  }

  template <class PST, class M>
  void put(PST& type, std::uint16_t channel, std::uint64_t t, M& msg) {
    // The same serialisation as on the wire: encapsulation header (CDR little endian), fields.
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&msg)());
    if (!type.serialize(&msg, &payload)) throw std::runtime_error("CDR serialisation failed");
    w.add_message(channel, seq, t, t, payload.data, payload.length);
  }
};

McapEpisodeRecorder::McapEpisodeRecorder(const std::string& path, const std::string& ns,
                                         std::int64_t h_ns)
    : impl_(std::make_unique<Impl>(path, ns, h_ns)) {}
McapEpisodeRecorder::~McapEpisodeRecorder() = default;

void McapEpisodeRecorder::add(const TraceRow& r) {
  Impl& m = *impl_;
  const std::int64_t ns = r.step * m.h_ns;
  const auto t = static_cast<std::uint64_t>(ns < 0 ? 0 : ns);
  JointState js = joint_state_of(r, ns);
  Float64MultiArray cmd = command_of(r);
  JointState ref = reference_of(r, ns);
  Float64MultiArray err = errors_of(r);
  m.put(m.js_type, m.joints, t, js);
  m.put(m.fa_type, m.commands, t, cmd);
  m.put(m.js_type, m.reference, t, ref);
  m.put(m.fa_type, m.errors, t, err);
  ++m.seq;
}

void McapEpisodeRecorder::finish(const std::map<std::string, std::string>& metadata) {
  impl_->w.add_metadata("fjr", metadata);
  impl_->w.close();
}

std::uint64_t McapEpisodeRecorder::bytes() const {
  return impl_->w.bytes();
}
std::uint64_t McapEpisodeRecorder::messages() const {
  return impl_->w.messages();
}

}  // namespace fjr::ros2
