#include "fjr/wire/wire_check.hpp"

#include "fjr/core/text.hpp"

namespace fjr::wire {

namespace {

// A bounded IDL string is a Fast DDS fixed_string: the decoder already cut it at its bound and at
// the first NUL, so only its bytes are left to check. A cut inside a character is not UTF-8.
template <std::size_t N>
bool text_ok(const eprosima::fastrtps::fixed_string<N>& s) {
  return valid_utf8(s.to_string());
}

template <class V>
bool within(const V& v, std::size_t bound) {
  return v.size() <= bound;
}

}  // namespace

const char* sample_defect(const EpisodeSpec& s) {
  if (!within(s.members(), MAX_MEMBERS)) return "more members than MAX_MEMBERS";
  if (!within(s.reference().terms(), MAX_SINE_TERMS)) return "more sine terms than MAX_SINE_TERMS";
  if (!within(s.trace().members(), MAX_MEMBERS)) return "more traced members than MAX_MEMBERS";
  return nullptr;
}

const char* sample_defect(const Control& s) {
  return text_ok(s.reason()) ? nullptr : "reason: not UTF-8";
}

const char* sample_defect(const Ack& s) {
  return text_ok(s.detail()) ? nullptr : "detail: not UTF-8";
}

const char* sample_defect(const PlantState& s) {
  if (!within(s.members(), MAX_MEMBERS)) return "more members than MAX_MEMBERS";
  for (const auto& m : s.members())
    if (!within(m.nodes(), 4 * MAX_NODES)) return "more node values than 4 MAX_NODES";
  return nullptr;
}

const char* sample_defect(const ControlCommand& s) {
  return within(s.members(), MAX_MEMBERS) ? nullptr : "more members than MAX_MEMBERS";
}

const char* sample_defect(const ReferenceSample& s) {
  if (!within(s.steps(), REF_CHUNK_STEPS)) return "more steps than REF_CHUNK_STEPS";
  for (const auto& st : s.steps())
    if (!within(st.nodes(), 6 * MAX_NODES)) return "more node values than 6 MAX_NODES";
  return nullptr;
}

const char* sample_defect(const EpisodeResult& s) {
  if (!text_ok(s.reason())) return "reason: not UTF-8";
  if (!within(s.members(), MAX_MEMBERS)) return "more members than MAX_MEMBERS";
  for (const auto& m : s.members())
    if (!text_ok(m.reason())) return "member reason: not UTF-8";
  const TimingReport& t = s.timing();
  if (!within(t.miss_steps(), TIMING_MAX_MISSES) ||
      !within(t.miss_lateness_ns(), TIMING_MAX_MISSES))
    return "more misses than TIMING_MAX_MISSES";
  if (!within(t.latency_series_ns(), TIMING_SERIES)) return "longer series than TIMING_SERIES";
  if (!text_ok(t.scheduling().warning())) return "scheduling warning: not UTF-8";
  if (!within(t.scheduling().cpus(), 64)) return "more than 64 scheduling CPUs";
  return nullptr;
}

const char* sample_defect(const TraceChunk& s) {
  return within(s.rows(), TRACE_CHUNK_ROWS) ? nullptr : "more rows than TRACE_CHUNK_ROWS";
}

const char* sample_defect(const LaneStatus& s) {
  if (!text_ok(s.host())) return "host: not UTF-8";
  if (!text_ok(s.version())) return "version: not UTF-8";
  return nullptr;
}

}  // namespace fjr::wire
