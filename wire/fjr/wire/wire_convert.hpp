#pragma once
// Conversions between the plain fjr structs (core/fjr/core/spec.hpp, step_data.hpp,
// trace_row.hpp) and the generated wire types (idl/fjr.idl). Every double is copied as
// is (no arithmetic), so a value crosses the wire bit for bit. from_wire checks what a peer
// could get wrong (sizes beyond the bounds, enums out of range) and throws WireError; it does
// not reject non-finite per-step values (the roles mask those members), see count_nonfinite.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/core/text.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/wire/wire_check.hpp"  // the Reader checks every sample with sample_defect

namespace fjr {

class WireError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint16_t kWireProtocolVersion = wire::PROTOCOL_VERSION;
inline constexpr int kRefChunkSteps = static_cast<int>(wire::REF_CHUNK_STEPS);
inline constexpr int kTraceChunkRows = static_cast<int>(wire::TRACE_CHUNK_ROWS);
// The TraceChunks of one episode's whole trace: ceil((N / every + 1) / kTraceChunkRows) per
// traced member (every >= 1).
inline std::int64_t trace_chunks_of(std::int64_t steps, int every, std::size_t members) {
  const std::int64_t rows = steps / every + 1;
  return (rows + kTraceChunkRows - 1) / kTraceChunkRows * static_cast<std::int64_t>(members);
}
inline constexpr int kMaxSineTerms = static_cast<int>(wire::MAX_SINE_TERMS);

// A string field of a received sample as safe text (fjr/core/text.hpp): whatever a peer put
// there, what reaches a summary, a log or a reply is valid UTF-8 without control characters.
// A string for a field of a sample to send goes through safe_text(s, N) (N the field's bound),
// never through substr, which can cut a UTF-8 character in two.
template <std::size_t N>
std::string wire_text(const eprosima::fastrtps::fixed_string<N>& s) {
  return safe_text(s.to_string());
}

// Identity of the messages of one episode on one lane.
struct EpisodeKey {
  std::uint32_t lane = 0;
  std::uint64_t nonce = 0;
  std::uint64_t episode = 0;
  bool operator==(const EpisodeKey&) const = default;
};

std::int64_t monotonic_ns();
wire::MsgHeader make_header(std::uint8_t role, const EpisodeKey& key, std::int64_t step);
// true if version, lane, nonce and episode match.
bool same_episode(const wire::MsgHeader& h, const EpisodeKey& key);
inline EpisodeKey key_of(const wire::MsgHeader& h) {
  return {h.lane(), h.run_nonce(), h.episode()};
}

// Enums.
// Enums travel as octets (see fjr.idl); unknown values throw WireError.
std::uint8_t status_to_wire(Status s);
Status status_from_wire(std::uint8_t s);
std::uint8_t hold_to_wire(Hold h);
Hold hold_from_wire(std::uint8_t h);

// Episode spec with its pacing (the header, trace request and step timeout are the caller's).
void to_wire(const EpisodeSpec& in, wire::EpisodeSpec& out);
EpisodeSpec from_wire(const wire::EpisodeSpec& in);

// Per-step data.
void to_wire(const PlantStateData& in, int nodes, wire::PlantState& out);
PlantStateData from_wire(const wire::PlantState& in);
void to_wire(const ReferenceData& in, int nodes, wire::ReferenceStep& out);
ReferenceData from_wire(const wire::ReferenceStep& in);
void to_wire(const CommandData& in, wire::ControlCommand& out);
CommandData from_wire(const wire::ControlCommand& in);

// Results and trace.
void to_wire(const MemberResult& in, wire::MemberResult& out);
MemberResult from_wire(const wire::MemberResult& in);
void to_wire(const TraceRow& in, wire::TraceRow& out);
TraceRow from_wire(const wire::TraceRow& in);
// The plant's real-time statistics (EpisodeResult.timing).
void to_wire(const TimingSummary& in, wire::TimingReport& out);
TimingSummary from_wire(const wire::TimingReport& in);
// Only the scheduling part (the controller's result carries its own, timing otherwise zero).
void to_wire(const SchedulingReport& in, wire::TimingReport& out);
SchedulingReport scheduling_from_wire(const wire::TimingReport& in);

// Number of non-finite doubles in a message's payload.
int count_nonfinite(const wire::MemberCommand& c);
int count_nonfinite(const wire::MemberState& s);

}  // namespace fjr
