// Fuzzing the wire decode path (issue 21): the bytes a reader could be handed under any of
// fjr's type names. The first byte picks the type, the rest is the serialized payload (with its
// 4-byte encapsulation), decoded exactly as the Reader of dds/fjr/dds/dds.hpp decodes it:
// GuardedType<PST>::deserialize, then sample_defect, then the from_wire conversions the roles
// apply (which may refuse with WireError, as they do on the wire). Anything else thrown, or any
// crash, is a finding: the driver (fuzz_driver.cpp) or libFuzzer reports it.
//
// fjr_fuzz_seeds(): a valid sample of every type and the hostile payloads of
// tests/support/wire_samples.hpp, as the driver's corpus.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fjr/dds/dds.hpp"
#include "fjr/wire/wire_check.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"
#include "wire_samples.hpp"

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
  const auto samples = fjr::testing::wire_samples();  // in decode_any's order
  for (std::size_t i = 0; i < samples.size() && i < kTypes; ++i) {
    const std::string selector(1, static_cast<char>(i));
    seeds.push_back(selector + samples[i].valid);
    for (const auto& h : samples[i].hostile) seeds.push_back(selector + h);
  }
  return seeds;
}
