#pragma once
// Samples of every fjr wire type for the hostile-bytes tests: one valid serialized sample of
// each (the fuzz corpus of tests/fuzz/fuzz_wire.cpp), and payloads a reader must drop without
// harm (the raw flood of tests/dds/fjr_raw_flood.cpp): a bad encapsulation, a body cut short,
// lengths of 0xffffffff, random bytes, a boolean byte of 2, strings that are not UTF-8.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr::testing {

struct WireSample {
  std::string type_name;             // "fjr::wire::Control"
  std::string valid;                 // a serialized sample, with its encapsulation
  std::vector<std::string> hostile;  // payloads that must be dropped as malformed
};

template <class PST>
std::string serialized(typename PST::type& sample) {
  PST type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  type.serialize(&sample, &payload);
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

// The payload `a` with the byte where it differs from `b` (a boolean: false in a, true in b)
// set to 2, which Fast CDR refuses ("Unexpected byte value in Cdr::deserialize(bool)").
inline std::string bool_byte_two(const std::string& a, const std::string& b) {
  std::string out = a;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (a[i] != b[i]) {
      out[i] = 2;
      return out;
    }
  return out;
}

// Cut a string field's UTF-8 apart: the same sample with the text `ff fe`.
inline constexpr const char* kNotUtf8 = "\xff\xfe";

template <class PST>
WireSample wire_sample(typename PST::type valid, std::vector<std::string> typed = {}) {
  WireSample w;
  w.type_name = PST().getName();
  w.valid = serialized<PST>(valid);
  const std::string& v = w.valid;
  w.hostile = {
      std::string("\x01\x00\x00\x00", 4),                            // bad encapsulation
      std::string("\x00\x01", 2),                                    // encapsulation cut
      std::string("\x00\x01\x00\x00", 4),                            // no body
      v.substr(0, v.size() / 2),                                     // body cut short
      std::string("\x00\x01\x00\x00", 4) + std::string(64, '\xff'),  // lengths 0xffffffff
      std::string("\x00\x00\x00\x00", 4) + v.substr(4),              // big-endian reading
      // longer than the largest sample the type's bounds allow
      v + std::string(PST().m_typeSize + 1 - std::min<std::size_t>(v.size(), PST().m_typeSize),
                      '\x7f'),
  };
  for (auto& t : typed) w.hostile.push_back(std::move(t));
  return w;
}

// Every wire type once (header lane 1, nonce 77, episode 3, step 5, role plant), with the
// payloads specific to it.
inline std::vector<WireSample> wire_samples() {
  namespace w = fjr::wire;
  const w::MsgHeader h = make_header(w::ROLE_PLANT, EpisodeKey{1, 77, 3}, 5);
  std::vector<WireSample> all;
  {
    EpisodeSpec plain;
    plain.members.resize(2);
    w::EpisodeSpec s;
    to_wire(plain, s);
    s.header(h);
    s.trace().members({0, 1});
    s.trace().every(1);
    w::EpisodeSpec t = s;
    t.members()[0].has_plant(true);
    all.push_back(wire_sample<w::EpisodeSpecPubSubType>(
        s, {bool_byte_two(serialized<w::EpisodeSpecPubSubType>(s),
                          serialized<w::EpisodeSpecPubSubType>(t))}));
  }
  {
    w::Control c;
    c.header(h);
    c.kind(w::CONTROL_CLAIM);
    c.reason("host=h;pid=1");
    w::Control bad = c;
    bad.reason(kNotUtf8);
    all.push_back(wire_sample<w::ControlPubSubType>(c, {serialized<w::ControlPubSubType>(bad)}));
  }
  {
    w::Ack a;
    a.header(h);
    a.kind(w::ACK_CLAIMED);
    a.detail("host=h;pid=1");
    w::Ack bad = a;
    bad.kind(w::ACK_BUSY);
    bad.detail(kNotUtf8);
    all.push_back(wire_sample<w::AckPubSubType>(a, {serialized<w::AckPubSubType>(bad)}));
  }
  {
    w::PlantState s;
    s.header(h);
    s.members().resize(2);
    s.members()[0].nodes(std::vector<double>(8, 0.5));
    all.push_back(wire_sample<w::PlantStatePubSubType>(s));
  }
  {
    w::ControlCommand c;
    c.header(h);
    c.members().resize(3);
    all.push_back(wire_sample<w::ControlCommandPubSubType>(c));
  }
  {
    w::ReferenceSample r;
    r.header(h);
    r.steps().resize(2);
    r.steps()[1].nodes(std::vector<double>(12, 1.5));
    all.push_back(wire_sample<w::ReferenceSamplePubSubType>(r));
  }
  {
    w::EpisodeResult r;
    r.header(h);
    r.reason("ok");
    r.members().resize(2);
    r.members()[0].reason("fine");
    r.timing().miss_steps({1, 2});
    r.timing().latency_series_ns({3, 4, 5});
    w::EpisodeResult t = r, bad = r;
    t.timing().valid(true);
    bad.reason(kNotUtf8);
    all.push_back(wire_sample<w::EpisodeResultPubSubType>(
        r, {bool_byte_two(serialized<w::EpisodeResultPubSubType>(r),
                          serialized<w::EpisodeResultPubSubType>(t)),
            serialized<w::EpisodeResultPubSubType>(bad)}));
  }
  {
    w::TraceChunk t;
    t.header(h);
    t.rows().resize(3);
    all.push_back(wire_sample<w::TraceChunkPubSubType>(t));
  }
  {
    w::LaneStatus s;
    s.header(h);
    s.pid(42);
    s.host("host");
    s.version("0.6");
    w::LaneStatus bad = s;
    bad.host(kNotUtf8);
    all.push_back(
        wire_sample<w::LaneStatusPubSubType>(s, {serialized<w::LaneStatusPubSubType>(bad)}));
  }
  return all;
}

}  // namespace fjr::testing
