// Every wire message survives Fast CDR serialisation bit for bit, at its full bounds, and the
// conversions fjr struct -> wire -> CDR -> wire -> fjr struct copy every double exactly.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "fjr.h"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace {

using namespace fjr;

// Distinct, non-trivial doubles (not representable in fewer bits, mixed signs and scales).
struct Gen {
  std::uint64_t i = 1;
  double d() {
    ++i;
    double v = (static_cast<double>(i) / 3.0 + 1e-13 * static_cast<double>(i * i)) *
               ((i % 2) ? -1.0 : 1.0);
    if (i % 17 == 0) v *= 1e-300;  // tiny
    if (i % 19 == 0) v *= 1e200;   // huge
    return v;
  }
  std::int64_t ll() { return static_cast<std::int64_t>(0x0123456789ABCDEFULL * ++i) ^ 0x55; }
  std::uint64_t ull() { return 0xFEDCBA9876543210ULL ^ (++i * 0x9E3779B97F4A7C15ULL); }
  std::uint32_t ul() { return static_cast<std::uint32_t>(ull() >> 7); }
  std::uint8_t oct(int n) { return static_cast<std::uint8_t>(++i % static_cast<std::uint64_t>(n)); }
  template <std::size_t N>
  std::array<double, N> arr() {
    std::array<double, N> a{};
    for (auto& v : a) v = d();
    return a;
  }
  std::string str(std::size_t n) {
    std::string s;
    for (std::size_t k = 0; k < n; ++k) s.push_back(static_cast<char>('a' + (++i % 26)));
    return s;
  }
};

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}
template <std::size_t N>
bool same_bits(const std::array<double, N>& a, const std::array<double, N>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * N) == 0;
}

// Serialise with the generated type support (what goes on the wire) and back.
template <class PST>
typename PST::type roundtrip(typename PST::type& in) {
  PST t;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(t.m_typeSize);
  EXPECT_TRUE(t.serialize(&in, &payload));
  EXPECT_LE(payload.length, t.m_typeSize);
  typename PST::type out;
  EXPECT_TRUE(t.deserialize(&payload, &out));
  // And once more directly with Fast CDR into a buffer of exactly the computed size.
  std::vector<char> buf(PST::type::getCdrSerializedSize(in) + 4);
  eprosima::fastcdr::FastBuffer fb(buf.data(), buf.size());
  eprosima::fastcdr::Cdr scdr(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                              eprosima::fastcdr::Cdr::DDS_CDR);
  scdr.serialize_encapsulation();
  in.serialize(scdr);
  eprosima::fastcdr::FastBuffer fb2(buf.data(), buf.size());
  eprosima::fastcdr::Cdr dcdr(fb2, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                              eprosima::fastcdr::Cdr::DDS_CDR);
  dcdr.read_encapsulation();
  typename PST::type out2;
  out2.deserialize(dcdr);
  EXPECT_TRUE(out2 == in);
  return out;
}

wire::MsgHeader header(Gen& g) {
  wire::MsgHeader h;
  h.version(kWireProtocolVersion);
  h.source_role(g.oct(5));
  h.lane(g.ul());
  h.run_nonce(g.ull());
  h.episode(g.ull());
  h.step(g.ll());
  h.source_time_ns(g.ll());
  h.flags(g.ul());
  return h;
}

wire::CounterSet counters(Gen& g) {
  wire::CounterSet c;
  c.received(g.ull());
  c.accepted(g.ull());
  c.foreign(g.ull());
  c.stale(g.ull());
  c.duplicate(g.ull());
  c.nonfinite(g.ull());
  c.bad_version(g.ull());
  c.malformed(g.ull());
  c.resends(g.ull());
  return c;
}

void expect_header(const wire::MsgHeader& a, const wire::MsgHeader& b) {
  EXPECT_EQ(a.version(), b.version());
  EXPECT_EQ(a.source_role(), b.source_role());
  EXPECT_EQ(a.lane(), b.lane());
  EXPECT_EQ(a.run_nonce(), b.run_nonce());
  EXPECT_EQ(a.episode(), b.episode());
  EXPECT_EQ(a.step(), b.step());
  EXPECT_EQ(a.source_time_ns(), b.source_time_ns());
  EXPECT_EQ(a.flags(), b.flags());
}

PlantParams params(Gen& g) {
  return PlantParams{g.d(), g.d(), g.d(), g.d(), g.d()};
}

EpisodeSpec full_spec(Gen& g) {
  EpisodeSpec s;
  s.h_ns = g.ll();
  s.steps = g.ll();
  s.hold = Hold::affine;
  s.nodes = kMaxNodes;
  s.max_substep_s = g.d();
  s.plant = params(g);
  s.model = params(g);
  s.x0 = g.arr<4>();
  s.Q = g.arr<4>();
  s.R = g.d();
  s.tube_radius = g.d();
  s.pacing.mode = PacingMode::realtime;
  s.pacing.rtf = 0.25 + static_cast<double>(g.ul() % 1000);
  s.pacing.deadline_ns = 1 + static_cast<std::int64_t>(g.ul() % 1'000'000'000u);
  s.pacing.on_miss = OnMiss::fail;
  s.pacing.watchdog_ns = static_cast<std::int64_t>(g.ul() % 1'000'000'000u);
  s.pacing.safe_torque = g.d();
  s.settle_ns = g.ll();
  s.reference.kind = ReferenceKind::rest_to_rest;
  s.reference.offset = g.d();
  s.reference.terms.clear();
  for (int i = 0; i < kMaxSineTerms; ++i) s.reference.terms.push_back({g.d(), g.d(), g.d()});
  s.reference.from = g.d();
  s.reference.to = g.d();
  s.reference.start_ns = g.ll();
  s.reference.duration_ns = g.ll();
  s.disturbances.motor = {g.d(), g.ll()};
  s.disturbances.link = {g.d(), g.ll()};
  s.disturbances.sensor_sigma = g.arr<4>();
  s.disturbances.step = {true, TorqueChannel::link, g.d(), g.ll()};
  s.members.clear();
  for (int m = 0; m < kMaxMembers; ++m) {
    MemberSpec ms;
    ms.gains = g.arr<4>();
    if (m % 2) ms.plant = params(g);
    if (m % 3) ms.model = params(g);
    ms.seed = g.ull();
    s.members.push_back(ms);
  }
  return s;
}

TEST(IdlRoundtrip, EpisodeSpecFullBoundsAndConversion) {
  Gen g;
  const EpisodeSpec spec = full_spec(g);
  wire::EpisodeSpec w;
  w.header(header(g));
  to_wire(spec, w);
  for (int m = 0; m < kMaxMembers; ++m) w.trace().members().push_back(g.ul());
  w.trace().every(g.ul());
  w.step_timeout_s(g.d());
  w.observers(g.ul());
  ASSERT_EQ(w.members().size(), 64u);
  ASSERT_EQ(w.reference().terms().size(), 16u);

  wire::EpisodeSpec r = roundtrip<wire::EpisodeSpecPubSubType>(w);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  EXPECT_EQ(r.pacing().mode(), wire::PACING_REAL_TIME);
  EXPECT_EQ(r.pacing().period_ns(), spec.pacing.period_ns(spec.h_ns));
  EXPECT_EQ(r.pacing().on_miss(), wire::ON_MISS_FAIL);
  EXPECT_TRUE(same_bits(r.pacing().safe_torque(), spec.pacing.safe_torque));
  EXPECT_EQ(r.trace().members(), w.trace().members());
  EXPECT_EQ(r.trace().every(), w.trace().every());
  EXPECT_TRUE(same_bits(r.step_timeout_s(), w.step_timeout_s()));
  EXPECT_EQ(r.observers(), w.observers());

  const EpisodeSpec back = from_wire(r);
  EXPECT_TRUE(back == spec);  // every field (doubles with ==, exact)
  // and bitwise for the doubles that == could hide (signed zero is not used here)
  EXPECT_TRUE(same_bits(back.R, spec.R));
  EXPECT_TRUE(same_bits(back.x0, spec.x0));
  for (std::size_t m = 0; m < spec.members.size(); ++m) {
    EXPECT_TRUE(same_bits(back.members[m].gains, spec.members[m].gains));
    EXPECT_EQ(back.members[m].plant.has_value(), spec.members[m].plant.has_value());
    EXPECT_EQ(back.members[m].model.has_value(), spec.members[m].model.has_value());
    EXPECT_EQ(back.members[m].seed, spec.members[m].seed);
  }
}

TEST(IdlRoundtrip, EpisodeSpecRejectsBeyondBounds) {
  Gen g;
  EpisodeSpec spec = full_spec(g);
  spec.members.push_back(MemberSpec{});
  wire::EpisodeSpec w;
  EXPECT_THROW(to_wire(spec, w), WireError);
  spec.members.resize(3);
  to_wire(spec, w);
  w.members().resize(65);
  EXPECT_THROW(from_wire(w), WireError);
  w.members().resize(3);
  w.hold(7);
  EXPECT_THROW(from_wire(w), WireError);
  w.hold(wire::HOLD_ZOH);
  w.nodes(9);
  EXPECT_THROW(from_wire(w), WireError);
  w.nodes(0);
  EXPECT_THROW(from_wire(w), WireError);
}

TEST(IdlRoundtrip, PlantStateFull) {
  Gen g;
  PlantStateData s;
  s.step = 12345;
  for (int m = 0; m < kMaxMembers; ++m) {
    MemberState ms;
    ms.status = static_cast<Status>(m % 6);
    ms.x = g.arr<4>();
    ms.y = g.arr<4>();
    for (auto& n : ms.nodes) n = g.arr<4>();
    s.members.push_back(ms);
  }
  wire::PlantState w;
  to_wire(s, kMaxNodes, w);
  w.header(header(g));
  w.header().step(s.step);
  w.compute_ns(g.ll());
  wire::PlantState r = roundtrip<wire::PlantStatePubSubType>(w);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  EXPECT_EQ(r.compute_ns(), w.compute_ns());
  const PlantStateData b = from_wire(r);
  EXPECT_EQ(b.step, s.step);
  ASSERT_EQ(b.members.size(), s.members.size());
  for (std::size_t m = 0; m < s.members.size(); ++m) {
    EXPECT_EQ(b.members[m].status, s.members[m].status);
    EXPECT_TRUE(same_bits(b.members[m].x, s.members[m].x));
    EXPECT_TRUE(same_bits(b.members[m].y, s.members[m].y));
    for (int j = 0; j < kMaxNodes; ++j)
      EXPECT_TRUE(same_bits(b.members[m].nodes[j], s.members[m].nodes[j]));
  }
  // Step 0 has no node states on the wire.
  s.step = 0;
  to_wire(s, 3, w);
  EXPECT_TRUE(w.members()[0].nodes().empty());
  // Non-finite values are counted (and left to the roles to mask).
  w.members()[0].x()[2] = std::numeric_limits<double>::quiet_NaN();
  w.members()[0].y()[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(count_nonfinite(w.members()[0]), 2);
  w.members()[1].status(200);
  EXPECT_THROW(from_wire(w), WireError);
}

TEST(IdlRoundtrip, ReferenceSampleFullChunk) {
  Gen g;
  wire::ReferenceSample w;
  w.header(header(g));
  std::vector<ReferenceData> in;
  for (int k = 0; k < kRefChunkSteps; ++k) {
    ReferenceData d;
    d.step = 1000 + k;
    d.at_step = g.arr<kRefDerivs>();
    for (auto& n : d.nodes) n = g.arr<kRefDerivs>();
    in.push_back(d);
    wire::ReferenceStep st;
    to_wire(d, kMaxNodes, st);
    w.steps().push_back(st);
  }
  wire::ReferenceSample r = roundtrip<wire::ReferenceSamplePubSubType>(w);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  ASSERT_EQ(r.steps().size(), 32u);
  for (int k = 0; k < kRefChunkSteps; ++k) {
    const ReferenceData b = from_wire(r.steps()[k]);
    EXPECT_EQ(b.step, in[k].step);
    EXPECT_TRUE(same_bits(b.at_step, in[k].at_step));
    for (int j = 0; j < kMaxNodes; ++j) EXPECT_TRUE(same_bits(b.nodes[j], in[k].nodes[j]));
  }
}

TEST(IdlRoundtrip, ControlCommandFull) {
  Gen g;
  CommandData c;
  c.step = 6999;
  for (int m = 0; m < kMaxMembers; ++m) {
    MemberCommand mc;
    mc.status = static_cast<Status>((m * 5) % 6);
    mc.u = g.d();
    mc.K = g.arr<4>();
    mc.g = g.d();
    mc.x_ref = g.arr<4>();
    c.members.push_back(mc);
  }
  wire::ControlCommand w;
  to_wire(c, w);
  w.header(header(g));
  w.header().step(c.step);
  w.compute_ns(g.ll());
  wire::ControlCommand r = roundtrip<wire::ControlCommandPubSubType>(w);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  EXPECT_EQ(r.compute_ns(), w.compute_ns());
  const CommandData b = from_wire(r);
  EXPECT_EQ(b.step, c.step);
  ASSERT_EQ(b.members.size(), c.members.size());
  for (std::size_t m = 0; m < c.members.size(); ++m) {
    EXPECT_EQ(b.members[m].status, c.members[m].status);
    EXPECT_TRUE(same_bits(b.members[m].u, c.members[m].u));
    EXPECT_TRUE(same_bits(b.members[m].K, c.members[m].K));
    EXPECT_TRUE(same_bits(b.members[m].g, c.members[m].g));
    EXPECT_TRUE(same_bits(b.members[m].x_ref, c.members[m].x_ref));
  }
  w.members()[3].g(-std::numeric_limits<double>::infinity());
  EXPECT_EQ(count_nonfinite(w.members()[3]), 1);
}

TEST(IdlRoundtrip, EpisodeResultFull) {
  Gen g;
  wire::EpisodeResult w;
  w.header(header(g));
  w.status(wire::STATUS_PEER_LOST);
  w.reason(g.str(255));
  std::vector<MemberResult> in;
  for (int m = 0; m < kMaxMembers; ++m) {
    MemberResult mr;
    mr.status = static_cast<Status>(m % 7);
    mr.reason = g.str(200 + m % 50);
    mr.J = g.d();
    mr.J_e = g.d();
    mr.int_du2 = g.d();
    mr.u0 = g.d();
    mr.tube_s = g.arr<4>();
    mr.max_e_after = g.arr<4>();
    mr.diverged_step = g.ll();
    in.push_back(mr);
    wire::MemberResult wm;
    to_wire(mr, wm);
    w.members().push_back(wm);
  }
  w.trace_chunks(g.ul());
  w.wall_ns(g.ll());
  w.steps_done(g.ll());
  w.counters(counters(g));
  TimingSummary t;  // every sequence at its bound
  t.realtime = true;
  t.rtf_requested = g.d();
  t.rtf_achieved = g.d();
  t.period_ns = g.ll();
  t.deadline_ns = g.ll();
  t.watchdog_ns = g.ll();
  t.on_miss = OnMiss::fail;
  t.steps = g.ll();
  t.wall_ns = g.ll();
  t.latency_median_ns = g.ll();
  t.latency_p99_ns = g.ll();
  t.latency_p999_ns = g.ll();
  t.latency_max_ns = g.ll();
  t.misses = g.ull();
  for (int i = 0; i < kMaxReportedMisses; ++i) {
    t.miss_steps.push_back(g.ll());
    t.miss_lateness_ns.push_back(g.ll());
  }
  for (auto& c : t.lateness_hist) c = g.ull();
  t.held_steps = g.ull();
  t.watchdog_fired = true;
  t.watchdog_step = g.ll();
  t.safe_torque = g.d();
  t.deadline_failed = true;
  t.series_stride = 3;
  for (int i = 0; i < kMaxSeriesPoints; ++i) t.latency_series_ns.push_back(g.ll());
  // protocol 3: the spin, the wake-up lateness and the scheduling in force
  t.spin_ns = g.ll();
  t.wake_median_ns = g.ll();
  t.wake_p99_ns = g.ll();
  t.wake_max_ns = g.ll();
  t.scheduling = {true,
                  SchedPolicy::fifo,
                  80,
                  SchedPolicy::rr,
                  7,
                  {0, 3, 1023},
                  true,
                  false,
                  "policy fifo priority 80 not granted: Operation not permitted"};
  to_wire(t, w.timing());
  wire::EpisodeResult r = roundtrip<wire::EpisodeResultPubSubType>(w);
  const TimingSummary tb = from_wire(r.timing());
  EXPECT_EQ(tb.miss_steps, t.miss_steps);
  EXPECT_EQ(tb.miss_lateness_ns, t.miss_lateness_ns);
  EXPECT_EQ(tb.latency_series_ns, t.latency_series_ns);
  EXPECT_EQ(tb.lateness_hist, t.lateness_hist);
  EXPECT_TRUE(same_bits(tb.rtf_achieved, t.rtf_achieved));
  EXPECT_TRUE(same_bits(tb.safe_torque, t.safe_torque));
  EXPECT_EQ(tb.latency_p999_ns, t.latency_p999_ns);
  EXPECT_EQ(tb.watchdog_step, t.watchdog_step);
  EXPECT_TRUE(tb.watchdog_fired && tb.deadline_failed && tb.realtime);
  EXPECT_EQ(tb.on_miss, OnMiss::fail);
  EXPECT_EQ(tb.spin_ns, t.spin_ns);
  EXPECT_EQ(tb.wake_max_ns, t.wake_max_ns);
  EXPECT_EQ(tb.scheduling, t.scheduling);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  EXPECT_EQ(r.reason().to_string(), w.reason().to_string());
  EXPECT_EQ(r.trace_chunks(), w.trace_chunks());
  EXPECT_EQ(r.wall_ns(), w.wall_ns());
  EXPECT_EQ(r.steps_done(), w.steps_done());
  EXPECT_TRUE(r.counters() == w.counters());
  for (int m = 0; m < kMaxMembers; ++m) {
    const MemberResult b = from_wire(r.members()[m]);
    EXPECT_EQ(b.status, in[m].status);
    EXPECT_EQ(b.reason, in[m].reason);
    EXPECT_TRUE(same_bits(b.J, in[m].J));
    EXPECT_TRUE(same_bits(b.J_e, in[m].J_e));
    EXPECT_TRUE(same_bits(b.int_du2, in[m].int_du2));
    EXPECT_TRUE(same_bits(b.u0, in[m].u0));
    EXPECT_TRUE(same_bits(b.tube_s, in[m].tube_s));
    EXPECT_TRUE(same_bits(b.max_e_after, in[m].max_e_after));
    EXPECT_EQ(b.diverged_step, in[m].diverged_step);
  }
}

TEST(IdlRoundtrip, TraceChunkFull) {
  Gen g;
  wire::TraceChunk w;
  w.header(header(g));
  w.member(g.ul());
  w.chunk_index(g.ul());
  std::vector<TraceRow> in;
  for (int i = 0; i < kTraceChunkRows; ++i) {
    TraceRow row;
    row.step = g.ll();
    row.t = g.d();
    row.x = g.arr<4>();
    row.xd = g.d();
    row.e = g.arr<4>();
    row.u = g.d();
    row.uss = g.d();
    in.push_back(row);
    wire::TraceRow wr;
    to_wire(row, wr);
    w.rows().push_back(wr);
  }
  wire::TraceChunk r = roundtrip<wire::TraceChunkPubSubType>(w);
  EXPECT_TRUE(r == w);
  expect_header(r.header(), w.header());
  EXPECT_EQ(r.member(), w.member());
  EXPECT_EQ(r.chunk_index(), w.chunk_index());
  ASSERT_EQ(r.rows().size(), 256u);
  for (int i = 0; i < kTraceChunkRows; ++i) {
    const TraceRow b = from_wire(r.rows()[i]);
    EXPECT_EQ(b.step, in[i].step);
    EXPECT_TRUE(same_bits(b.t, in[i].t));
    EXPECT_TRUE(same_bits(b.x, in[i].x));
    EXPECT_TRUE(same_bits(b.xd, in[i].xd));
    EXPECT_TRUE(same_bits(b.e, in[i].e));
    EXPECT_TRUE(same_bits(b.u, in[i].u));
    EXPECT_TRUE(same_bits(b.uss, in[i].uss));
  }
}

TEST(IdlRoundtrip, ControlAckLaneStatus) {
  Gen g;
  wire::Control c;
  c.header(header(g));
  c.kind(wire::CONTROL_ABORT);
  c.reason(g.str(255));
  wire::Control cr = roundtrip<wire::ControlPubSubType>(c);
  EXPECT_TRUE(cr == c);
  expect_header(cr.header(), c.header());
  EXPECT_EQ(cr.kind(), wire::CONTROL_ABORT);
  EXPECT_EQ(cr.reason().to_string(), c.reason().to_string());

  wire::Ack a;
  a.header(header(g));
  a.kind(wire::ACK_PROGRESS);
  a.code(g.ll());
  a.detail(g.str(255));
  a.counters(counters(g));
  wire::Ack ar = roundtrip<wire::AckPubSubType>(a);
  EXPECT_TRUE(ar == a);
  expect_header(ar.header(), a.header());
  EXPECT_EQ(ar.kind(), a.kind());
  EXPECT_EQ(ar.code(), a.code());
  EXPECT_EQ(ar.detail().to_string(), a.detail().to_string());
  EXPECT_TRUE(ar.counters() == a.counters());

  wire::LaneStatus s;
  s.header(header(g));
  s.state(wire::LANE_BUSY);
  s.capabilities(wire::CAP_ZOH | wire::CAP_AFFINE | wire::CAP_TRACE);
  s.member_capacity(wire::MAX_MEMBERS);
  s.node_capacity(wire::MAX_NODES);
  s.pid(-123456);
  s.host(g.str(63));
  s.version(g.str(31));
  s.counters(counters(g));
  wire::LaneStatus sr = roundtrip<wire::LaneStatusPubSubType>(s);
  EXPECT_TRUE(sr == s);
  expect_header(sr.header(), s.header());
  EXPECT_EQ(sr.state(), s.state());
  EXPECT_EQ(sr.capabilities(), s.capabilities());
  EXPECT_EQ(sr.member_capacity(), 64u);
  EXPECT_EQ(sr.node_capacity(), 8u);
  EXPECT_EQ(sr.pid(), -123456);
  EXPECT_EQ(sr.host().to_string(), s.host().to_string());
  EXPECT_EQ(sr.version().to_string(), s.version().to_string());
  EXPECT_TRUE(sr.counters() == s.counters());
}

// Data-sharing needs bounded types; fastddsgen 2.3 marks a struct with an enum member
// unbounded, which is why the wire enums are octets. Keep it that way.
TEST(IdlRoundtrip, EveryMessageTypeIsBounded) {
  EXPECT_TRUE(wire::EpisodeSpecPubSubType().is_bounded());
  EXPECT_TRUE(wire::PlantStatePubSubType().is_bounded());
  EXPECT_TRUE(wire::ReferenceSamplePubSubType().is_bounded());
  EXPECT_TRUE(wire::ControlCommandPubSubType().is_bounded());
  EXPECT_TRUE(wire::EpisodeResultPubSubType().is_bounded());
  EXPECT_TRUE(wire::TraceChunkPubSubType().is_bounded());
  EXPECT_TRUE(wire::ControlPubSubType().is_bounded());
  EXPECT_TRUE(wire::AckPubSubType().is_bounded());
  EXPECT_TRUE(wire::LaneStatusPubSubType().is_bounded());
  // Type names other vendors register too.
  EXPECT_STREQ(wire::PlantStatePubSubType().getName(), "fjr::wire::PlantState");
}

TEST(IdlRoundtrip, HeaderMatching) {
  EpisodeKey key{3, 0xABCDEF0123456789ULL, 17};
  wire::MsgHeader h = make_header(wire::ROLE_PLANT, key, 5);
  EXPECT_TRUE(same_episode(h, key));
  EXPECT_EQ(h.step(), 5);
  EXPECT_GT(h.source_time_ns(), 0);
  EpisodeKey other = key;
  other.nonce ^= 1;
  EXPECT_FALSE(same_episode(h, other));
  other = key;
  other.lane = 4;
  EXPECT_FALSE(same_episode(h, other));
  other = key;
  other.episode = 16;
  EXPECT_FALSE(same_episode(h, other));
  h.version(kWireProtocolVersion + 1);
  EXPECT_FALSE(same_episode(h, key));
}

}  // namespace
