// Fuzzing the wire decode path (issue 21): the bytes a reader could be handed under any of
// fjr's type names. The first byte picks the type, the rest is the serialized payload (with its
// 4-byte encapsulation), decoded exactly as the Reader of cosim/fjr/cosim/dds.hpp decodes it:
// GuardedType<PST>::deserialize, then sample_defect, then the from_wire conversions the roles
// apply (which may refuse with WireError, as they do on the wire). Anything else thrown, or any
// crash, is a finding: the driver (fuzz_driver.cpp) or libFuzzer reports it.
//
// fjr_fuzz_seeds(): one valid sample of every type, serialized, as the driver's corpus.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/wire_check.hpp"
#include "fjr/cosim/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
namespace w = fjr::wire;

// What became of the inputs, per type: undecodable, decoded but breaking a rule, refused by
// from_wire, accepted. The driver prints it (fjr_fuzz_report), so a run shows that every path
// was taken, and a type whose inputs all end the same way stands out.
struct Outcomes {
  long long undecodable = 0, defect = 0, refused = 0, accepted = 0;
};
Outcomes g_outcomes[9];
unsigned g_which = 0;

template <class PST, class Use>
void decode(const std::uint8_t* data, std::size_t size, Use use) {
  Outcomes& o = g_outcomes[g_which];
  fjr::GuardedType<PST> type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  typename PST::type sample;
  if (!type.deserialize(&payload, &sample)) {  // dropped: counted malformed
    ++o.undecodable;
    return;
  }
  if (w::sample_defect(sample) != nullptr) {  // dropped: counted malformed
    ++o.defect;
    return;
  }
  try {
    use(sample);
    ++o.accepted;
  } catch (const fjr::WireError&) {
    ++o.refused;  // refused by the role, counted malformed there
  }
}

void nothing(const auto&) {}

void decode_any(unsigned which, const std::uint8_t* p, std::size_t n) {
  switch (which) {
    case 0:
      return decode<w::EpisodeSpecPubSubType>(
          p, n, [](const w::EpisodeSpec& s) { (void)fjr::from_wire(s); });
    case 1:
      return decode<w::ControlPubSubType>(p, n, nothing<w::Control>);
    case 2:
      return decode<w::AckPubSubType>(p, n, nothing<w::Ack>);
    case 3:
      return decode<w::PlantStatePubSubType>(
          p, n, [](const w::PlantState& s) { (void)fjr::from_wire(s); });
    case 4:
      return decode<w::ControlCommandPubSubType>(
          p, n, [](const w::ControlCommand& s) { (void)fjr::from_wire(s); });
    case 5:
      return decode<w::ReferenceSamplePubSubType>(p, n, [](const w::ReferenceSample& s) {
        for (const auto& st : s.steps()) (void)fjr::from_wire(st);
      });
    case 6:
      return decode<w::EpisodeResultPubSubType>(p, n, [](const w::EpisodeResult& s) {
        for (const auto& m : s.members()) (void)fjr::from_wire(m);
        (void)fjr::from_wire(s.timing());
        (void)fjr::status_from_wire(s.status());
      });
    case 7:
      return decode<w::TraceChunkPubSubType>(p, n, [](const w::TraceChunk& s) {
        for (const auto& r : s.rows()) (void)fjr::from_wire(r);
      });
    default:
      return decode<w::LaneStatusPubSubType>(p, n, nothing<w::LaneStatus>);
  }
}
constexpr unsigned kTypes = 9;

template <class PST>
std::string serialized(unsigned which, typename PST::type& sample) {
  PST type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  type.serialize(&sample, &payload);
  std::string out(1, static_cast<char>(which));
  out.append(reinterpret_cast<const char*>(payload.data), payload.length);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  g_which = data[0] % kTypes;
  decode_any(g_which, data + 1, size - 1);
  return 0;
}

std::string fjr_fuzz_report() {
  static const char* names[kTypes] = {"EpisodeSpec",   "Control",        "Ack",
                                      "PlantState",    "ControlCommand", "ReferenceSample",
                                      "EpisodeResult", "TraceChunk",     "LaneStatus"};
  std::string r = "type: undecodable / rule broken / refused by from_wire / accepted\n";
  for (unsigned i = 0; i < kTypes; ++i) {
    const Outcomes& o = g_outcomes[i];
    r += std::string("  ") + names[i] + ": " + std::to_string(o.undecodable) + " / " +
         std::to_string(o.defect) + " / " + std::to_string(o.refused) + " / " +
         std::to_string(o.accepted) + "\n";
  }
  return r;
}

std::vector<std::string> fjr_fuzz_seeds() {
  std::vector<std::string> seeds;
  w::MsgHeader h = fjr::make_header(w::ROLE_PLANT, fjr::EpisodeKey{1, 77, 3}, 5);
  {
    fjr::EpisodeSpec plain;
    plain.members.resize(2);
    w::EpisodeSpec s;
    fjr::to_wire(plain, s);
    s.header(h);
    s.trace().members({0, 1});
    s.trace().every(1);
    seeds.push_back(serialized<w::EpisodeSpecPubSubType>(0, s));
  }
  {
    w::Control c;
    c.header(h);
    c.kind(w::CONTROL_CLAIM);
    c.reason("host=h;pid=1");
    seeds.push_back(serialized<w::ControlPubSubType>(1, c));
  }
  {
    w::Ack a;
    a.header(h);
    a.kind(w::ACK_CLAIMED);
    a.detail("host=h;pid=1");
    seeds.push_back(serialized<w::AckPubSubType>(2, a));
  }
  {
    w::PlantState s;
    s.header(h);
    s.members().resize(2);
    s.members()[0].nodes(std::vector<double>(8, 0.5));
    seeds.push_back(serialized<w::PlantStatePubSubType>(3, s));
  }
  {
    w::ControlCommand c;
    c.header(h);
    c.members().resize(3);
    seeds.push_back(serialized<w::ControlCommandPubSubType>(4, c));
  }
  {
    w::ReferenceSample r;
    r.header(h);
    r.steps().resize(2);
    r.steps()[1].nodes(std::vector<double>(12, 1.5));
    seeds.push_back(serialized<w::ReferenceSamplePubSubType>(5, r));
  }
  {
    w::EpisodeResult r;
    r.header(h);
    r.reason("ok");
    r.members().resize(2);
    r.members()[0].reason("fine");
    r.timing().miss_steps({1, 2});
    r.timing().latency_series_ns({3, 4, 5});
    seeds.push_back(serialized<w::EpisodeResultPubSubType>(6, r));
  }
  {
    w::TraceChunk t;
    t.header(h);
    t.rows().resize(3);
    seeds.push_back(serialized<w::TraceChunkPubSubType>(7, t));
  }
  {
    w::LaneStatus s;
    s.header(h);
    s.pid(42);
    s.host("host");
    s.version("0.6");
    seeds.push_back(serialized<w::LaneStatusPubSubType>(8, s));
  }
  return seeds;
}
