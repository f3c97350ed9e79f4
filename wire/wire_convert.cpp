#include "fjr/wire/wire_convert.hpp"

#include <cmath>
#include <ctime>

#include "fjr/core/effects.hpp"

namespace fjr {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

wire::MsgHeader make_header(std::uint8_t role, const EpisodeKey& key, std::int64_t step) {
  wire::MsgHeader h;
  h.version(kWireProtocolVersion);
  h.source_role(role);
  h.lane(key.lane);
  h.run_nonce(key.nonce);
  h.episode(key.episode);
  h.step(step);
  h.source_time_ns(monotonic_ns());
  h.flags(0);
  return h;
}

bool same_episode(const wire::MsgHeader& h, const EpisodeKey& key) {
  return h.version() == kWireProtocolVersion && h.lane() == key.lane &&
         h.run_nonce() == key.nonce && h.episode() == key.episode;
}

namespace {

template <class E>
E checked_enum(std::uint32_t v, std::uint32_t count, const char* what) {
  if (v >= count) throw WireError(std::string(what) + " out of range: " + std::to_string(v));
  return static_cast<E>(v);
}

void check_size(std::size_t n, std::size_t max, const char* what) {
  if (n > max) {
    throw WireError(std::string(what) + ": " + std::to_string(n) + " entries, at most " +
                    std::to_string(max));
  }
}

void to_wire(const PlantParams& in, wire::PlantParams& out) {
  out.k(in.k);
  out.Mgl(in.Mgl);
  out.Jm(in.Jm);
  out.I(in.I);
  out.gravity_sign(in.gravity_sign);
}

PlantParams from_wire(const wire::PlantParams& in) {
  PlantParams p;
  p.k = in.k();
  p.Mgl = in.Mgl();
  p.Jm = in.Jm();
  p.I = in.I();
  p.gravity_sign = in.gravity_sign();
  return p;
}

void to_wire(const NoiseSpec& in, wire::NoiseSpec& out) {
  out.sigma(in.sigma);
  out.hold_ns(in.hold_ns);
}

NoiseSpec from_wire(const wire::NoiseSpec& in) {
  return NoiseSpec{in.sigma(), in.hold_ns()};
}

}  // namespace

std::uint8_t status_to_wire(Status s) {
  return static_cast<std::uint8_t>(s);
}
Status status_from_wire(std::uint8_t s) {
  return checked_enum<Status>(s, 7, "status");
}
std::uint8_t hold_to_wire(Hold h) {
  return static_cast<std::uint8_t>(h);
}
Hold hold_from_wire(std::uint8_t h) {
  return checked_enum<Hold>(h, 2, "hold");
}

void to_wire(const EpisodeSpec& in, wire::EpisodeSpec& out) {
  check_size(in.members.size(), kMaxMembers, "members");
  check_size(in.reference.terms.size(), kMaxSineTerms, "reference.terms");
  out.h_ns(in.h_ns);
  out.steps(in.steps);
  out.hold(hold_to_wire(in.hold));
  out.nodes(static_cast<std::uint32_t>(in.nodes));
  out.max_substep_s(in.max_substep_s);
  to_wire(in.plant, out.plant());
  to_wire(in.model, out.model());
  out.x0(in.x0);
  out.Q(in.Q);
  out.R(in.R);
  out.tube_radius(in.tube_radius);
  out.settle_ns(in.settle_ns);

  auto& r = out.reference();
  r.kind(static_cast<std::uint8_t>(in.reference.kind));
  r.offset(in.reference.offset);
  r.terms().clear();
  for (const auto& t : in.reference.terms) {
    wire::SineTerm w;
    w.amplitude(t.amplitude);
    w.omega(t.omega);
    w.phase(t.phase);
    r.terms().push_back(w);
  }
  r.from(in.reference.from);
  r.to(in.reference.to);
  r.start_ns(in.reference.start_ns);
  r.duration_ns(in.reference.duration_ns);

  auto& d = out.disturbances();
  to_wire(in.disturbances.motor, d.motor());
  to_wire(in.disturbances.link, d.link());
  d.sensor_sigma(in.disturbances.sensor_sigma);
  d.step().enabled(in.disturbances.step.enabled);
  d.step().channel(static_cast<std::uint8_t>(in.disturbances.step.channel));
  d.step().value(in.disturbances.step.value);
  d.step().start_ns(in.disturbances.step.start_ns);

  auto& fx = out.effects();
  const EffectsSpec& ef = in.effects;
  fx.delay_steps(ef.command.delay_steps);
  fx.jitter_max_steps(ef.command.jitter_max_steps);
  fx.jitter_p(ef.command.jitter_p);
  fx.loss_p(ef.command.loss_p);
  fx.saturation(ef.actuator.saturation);
  fx.rate_limit(ef.actuator.rate_limit);
  fx.deadzone(ef.actuator.deadzone);
  fx.quantization(ef.sensor.quantization);
  fx.sensor_delay_steps(ef.sensor.delay_steps);

  auto& pc = out.pacing();
  const bool rt = in.pacing.mode == PacingMode::realtime;
  pc.mode(rt ? wire::PACING_REAL_TIME : wire::PACING_LOCK_STEP);
  pc.period_ns(rt ? in.pacing.period_ns(in.h_ns) : 0);
  pc.rtf(in.pacing.rtf);
  pc.deadline_ns(in.pacing.deadline_ns);
  pc.on_miss(in.pacing.on_miss == OnMiss::fail ? wire::ON_MISS_FAIL : wire::ON_MISS_HOLD);
  pc.watchdog_ns(in.pacing.watchdog_ns);
  pc.safe_torque(in.pacing.safe_torque);

  out.members().clear();
  for (const auto& m : in.members) {
    wire::MemberSpec w;
    w.gains(m.gains);
    w.has_plant(m.plant.has_value());
    if (m.plant) to_wire(*m.plant, w.plant());
    w.has_model(m.model.has_value());
    if (m.model) to_wire(*m.model, w.model());
    w.seed(m.seed);
    out.members().push_back(w);
  }
}

EpisodeSpec from_wire(const wire::EpisodeSpec& in) {
  check_size(in.members().size(), kMaxMembers, "members");
  check_size(in.reference().terms().size(), kMaxSineTerms, "reference.terms");
  if (in.members().empty()) throw WireError("members: empty");
  if (in.nodes() < 1 || in.nodes() > static_cast<std::uint32_t>(kMaxNodes)) {
    throw WireError("nodes out of range: " + std::to_string(in.nodes()));
  }
  EpisodeSpec s;
  s.h_ns = in.h_ns();
  s.steps = in.steps();
  s.hold = hold_from_wire(in.hold());
  s.nodes = static_cast<int>(in.nodes());
  s.max_substep_s = in.max_substep_s();
  s.plant = from_wire(in.plant());
  s.model = from_wire(in.model());
  s.x0 = in.x0();
  s.Q = in.Q();
  s.R = in.R();
  s.tube_radius = in.tube_radius();
  s.settle_ns = in.settle_ns();

  const auto& r = in.reference();
  s.reference.kind = checked_enum<ReferenceKind>(r.kind(), 3, "reference.kind");
  s.reference.offset = r.offset();
  s.reference.terms.clear();
  for (const auto& t : r.terms())
    s.reference.terms.push_back({t.amplitude(), t.omega(), t.phase()});
  s.reference.from = r.from();
  s.reference.to = r.to();
  s.reference.start_ns = r.start_ns();
  s.reference.duration_ns = r.duration_ns();

  const auto& d = in.disturbances();
  s.disturbances.motor = from_wire(d.motor());
  s.disturbances.link = from_wire(d.link());
  s.disturbances.sensor_sigma = d.sensor_sigma();
  s.disturbances.step.enabled = d.step().enabled();
  s.disturbances.step.channel =
      checked_enum<TorqueChannel>(d.step().channel(), 2, "disturbances.step.channel");
  s.disturbances.step.value = d.step().value();
  s.disturbances.step.start_ns = d.step().start_ns();

  const auto& pc = in.pacing();
  s.pacing.mode = checked_enum<PacingMode>(pc.mode(), 2, "pacing.mode");
  s.pacing.rtf = pc.rtf();
  s.pacing.deadline_ns = pc.deadline_ns();
  s.pacing.on_miss = checked_enum<OnMiss>(pc.on_miss(), 2, "pacing.on_miss");
  s.pacing.watchdog_ns = pc.watchdog_ns();
  s.pacing.safe_torque = pc.safe_torque();
  if (s.pacing.mode == PacingMode::realtime &&
      (!(s.pacing.rtf > 0) || !std::isfinite(s.pacing.rtf) || s.pacing.deadline_ns <= 0 ||
       s.pacing.watchdog_ns < 0 || !std::isfinite(s.pacing.safe_torque)))
    throw WireError("pacing: rtf, deadline, watchdog or safe torque out of range");

  const auto& fx = in.effects();
  s.effects.command = {fx.delay_steps(), fx.jitter_max_steps(), fx.jitter_p(), fx.loss_p()};
  s.effects.actuator = {fx.saturation(), fx.rate_limit(), fx.deadzone()};
  s.effects.sensor = {fx.quantization(), fx.sensor_delay_steps()};
  if (const auto bad = effects_problem(s.effects)) throw WireError("effects: " + bad->text());

  s.members.clear();
  for (const auto& w : in.members()) {
    MemberSpec m;
    m.gains = w.gains();
    if (w.has_plant()) m.plant = from_wire(w.plant());
    if (w.has_model()) m.model = from_wire(w.model());
    m.seed = w.seed();
    s.members.push_back(m);
  }
  return s;
}

void to_wire(const PlantStateData& in, int nodes, wire::PlantState& out) {
  check_size(in.members.size(), kMaxMembers, "members");
  auto& ms = out.members();
  ms.resize(in.members.size());
  const std::size_t nn = in.step > 0 ? static_cast<std::size_t>(nodes) : 0;
  for (std::size_t m = 0; m < in.members.size(); ++m) {
    const MemberState& a = in.members[m];
    wire::MemberState& b = ms[m];
    b.status(status_to_wire(a.status));
    b.x(a.x);
    b.y(a.y);
    auto& v = b.nodes();
    v.resize(4 * nn);
    for (std::size_t j = 0; j < nn; ++j)
      for (std::size_t i = 0; i < 4; ++i) v[4 * j + i] = a.nodes[j][i];
  }
}

PlantStateData from_wire(const wire::PlantState& in) {
  check_size(in.members().size(), kMaxMembers, "members");
  PlantStateData out;
  out.step = in.header().step();
  out.members.resize(in.members().size());
  for (std::size_t m = 0; m < in.members().size(); ++m) {
    const wire::MemberState& a = in.members()[m];
    MemberState& b = out.members[m];
    b.status = status_from_wire(a.status());
    b.x = a.x();
    b.y = a.y();
    const auto& v = a.nodes();
    if (v.size() % 4 != 0) throw WireError("member state nodes: size not a multiple of 4");
    check_size(v.size() / 4, kMaxNodes, "member state nodes");
    for (std::size_t j = 0; j < v.size() / 4; ++j)
      for (std::size_t i = 0; i < 4; ++i) b.nodes[j][i] = v[4 * j + i];
  }
  return out;
}

void to_wire(const ReferenceData& in, int nodes, wire::ReferenceStep& out) {
  out.step(in.step);
  out.at_step(in.at_step);
  auto& v = out.nodes();
  v.resize(static_cast<std::size_t>(kRefDerivs * nodes));
  for (int j = 0; j < nodes; ++j)
    for (int d = 0; d < kRefDerivs; ++d) v[kRefDerivs * j + d] = in.nodes[j][d];
}

ReferenceData from_wire(const wire::ReferenceStep& in) {
  ReferenceData out;
  out.step = in.step();
  out.at_step = in.at_step();
  const auto& v = in.nodes();
  if (v.size() % kRefDerivs != 0) throw WireError("reference nodes: size not a multiple of 6");
  check_size(v.size() / kRefDerivs, kMaxNodes, "reference nodes");
  for (std::size_t j = 0; j < v.size() / kRefDerivs; ++j)
    for (std::size_t d = 0; d < kRefDerivs; ++d) out.nodes[j][d] = v[kRefDerivs * j + d];
  return out;
}

void to_wire(const CommandData& in, wire::ControlCommand& out) {
  check_size(in.members.size(), kMaxMembers, "members");
  auto& ms = out.members();
  ms.resize(in.members.size());
  for (std::size_t m = 0; m < in.members.size(); ++m) {
    const MemberCommand& a = in.members[m];
    wire::MemberCommand& b = ms[m];
    b.status(status_to_wire(a.status));
    b.u(a.u);
    b.K(a.K);
    b.g(a.g);
    b.x_ref(a.x_ref);
  }
}

CommandData from_wire(const wire::ControlCommand& in) {
  check_size(in.members().size(), kMaxMembers, "members");
  CommandData out;
  out.step = in.header().step();
  out.members.resize(in.members().size());
  for (std::size_t m = 0; m < in.members().size(); ++m) {
    const wire::MemberCommand& a = in.members()[m];
    MemberCommand& b = out.members[m];
    b.status = status_from_wire(a.status());
    b.u = a.u();
    b.K = a.K();
    b.g = a.g();
    b.x_ref = a.x_ref();
  }
  return out;
}

void to_wire(const MemberResult& in, wire::MemberResult& out) {
  out.status(status_to_wire(in.status));
  out.reason(safe_text(in.reason, 255));
  out.J(in.J);
  out.J_e(in.J_e);
  out.int_du2(in.int_du2);
  out.u0(in.u0);
  out.tube_s(in.tube_s);
  out.max_e_after(in.max_e_after);
  out.diverged_step(in.diverged_step);
}

MemberResult from_wire(const wire::MemberResult& in) {
  MemberResult r;
  r.status = status_from_wire(in.status());
  r.reason = wire_text(in.reason());
  r.J = in.J();
  r.J_e = in.J_e();
  r.int_du2 = in.int_du2();
  r.u0 = in.u0();
  r.tube_s = in.tube_s();
  r.max_e_after = in.max_e_after();
  r.diverged_step = in.diverged_step();
  return r;
}

void to_wire(const TraceRow& in, wire::TraceRow& out) {
  out.step(in.step);
  out.t(in.t);
  out.x(in.x);
  out.xd(in.xd);
  out.e(in.e);
  out.u(in.u);
  out.uss(in.uss);
}

TraceRow from_wire(const wire::TraceRow& in) {
  TraceRow r;
  r.step = in.step();
  r.t = in.t();
  r.x = in.x();
  r.xd = in.xd();
  r.e = in.e();
  r.u = in.u();
  r.uss = in.uss();
  return r;
}

int count_nonfinite(const wire::MemberCommand& c) {
  int n = std::isfinite(c.u()) ? 0 : 1;
  n += std::isfinite(c.g()) ? 0 : 1;
  for (double v : c.K()) n += std::isfinite(v) ? 0 : 1;
  for (double v : c.x_ref()) n += std::isfinite(v) ? 0 : 1;
  return n;
}

int count_nonfinite(const wire::MemberState& s) {
  int n = 0;
  for (double v : s.x()) n += std::isfinite(v) ? 0 : 1;
  for (double v : s.y()) n += std::isfinite(v) ? 0 : 1;
  for (double v : s.nodes()) n += std::isfinite(v) ? 0 : 1;
  return n;
}

namespace {

void to_wire(const SchedulingReport& in, wire::SchedulingReport& out) {
  out.requested(in.requested);
  out.policy_requested(static_cast<std::uint8_t>(in.policy_requested));
  out.priority_requested(in.priority_requested);
  out.policy(static_cast<std::uint8_t>(in.policy));
  out.priority(in.priority);
  std::vector<std::int16_t> cpus;
  for (int c : in.cpus)
    if (cpus.size() < kMaxSchedCpus) cpus.push_back(static_cast<std::int16_t>(c));
  out.cpus(cpus);
  out.lock_requested(in.lock_requested);
  out.memory_locked(in.memory_locked);
  out.warning(safe_text(in.warning, 255));
}

SchedulingReport from_wire(const wire::SchedulingReport& in) {
  SchedulingReport r;
  r.requested = in.requested();
  r.policy_requested = checked_enum<SchedPolicy>(in.policy_requested(), 3, "scheduling.policy");
  r.priority_requested = in.priority_requested();
  r.policy = checked_enum<SchedPolicy>(in.policy(), 3, "scheduling.policy");
  r.priority = in.priority();
  for (auto c : in.cpus()) r.cpus.push_back(c);
  r.lock_requested = in.lock_requested();
  r.memory_locked = in.memory_locked();
  r.warning = wire_text(in.warning());
  return r;
}

}  // namespace

void to_wire(const SchedulingReport& in, wire::TimingReport& out) {
  to_wire(in, out.scheduling());
}

SchedulingReport scheduling_from_wire(const wire::TimingReport& in) {
  return from_wire(in.scheduling());
}

void to_wire(const TimingSummary& in, wire::TimingReport& out) {
  out.valid(in.realtime);
  out.rtf_requested(in.rtf_requested);
  out.rtf_achieved(in.rtf_achieved);
  out.period_ns(in.period_ns);
  out.deadline_ns(in.deadline_ns);
  out.watchdog_ns(in.watchdog_ns);
  out.on_miss(in.on_miss == OnMiss::fail ? wire::ON_MISS_FAIL : wire::ON_MISS_HOLD);
  out.steps(in.steps);
  out.wall_ns(in.wall_ns);
  out.latency_median_ns(in.latency_median_ns);
  out.latency_p99_ns(in.latency_p99_ns);
  out.latency_p999_ns(in.latency_p999_ns);
  out.latency_max_ns(in.latency_max_ns);
  out.misses(in.misses);
  check_size(in.miss_steps.size(), wire::TIMING_MAX_MISSES, "timing.miss_steps");
  check_size(in.miss_lateness_ns.size(), wire::TIMING_MAX_MISSES, "timing.miss_lateness_ns");
  check_size(in.latency_series_ns.size(), wire::TIMING_SERIES, "timing.latency_series_ns");
  out.miss_steps(in.miss_steps);
  out.miss_lateness_ns(in.miss_lateness_ns);
  static_assert(kLatenessBins == 12, "TimingReport.lateness_hist has 12 bins");
  out.lateness_hist(in.lateness_hist);
  out.held_steps(in.held_steps);
  out.watchdog_fired(in.watchdog_fired);
  out.watchdog_step(in.watchdog_step);
  out.safe_torque(in.safe_torque);
  out.deadline_failed(in.deadline_failed);
  out.series_stride(in.series_stride);
  out.latency_series_ns(in.latency_series_ns);
  out.spin_ns(in.spin_ns);
  out.wake_median_ns(in.wake_median_ns);
  out.wake_p99_ns(in.wake_p99_ns);
  out.wake_max_ns(in.wake_max_ns);
  to_wire(in.scheduling, out.scheduling());
}

TimingSummary from_wire(const wire::TimingReport& in) {
  TimingSummary t;
  t.realtime = in.valid();
  t.rtf_requested = in.rtf_requested();
  t.rtf_achieved = in.rtf_achieved();
  t.period_ns = in.period_ns();
  t.deadline_ns = in.deadline_ns();
  t.watchdog_ns = in.watchdog_ns();
  t.on_miss = checked_enum<OnMiss>(in.on_miss(), 2, "timing.on_miss");
  t.steps = in.steps();
  t.wall_ns = in.wall_ns();
  t.latency_median_ns = in.latency_median_ns();
  t.latency_p99_ns = in.latency_p99_ns();
  t.latency_p999_ns = in.latency_p999_ns();
  t.latency_max_ns = in.latency_max_ns();
  t.misses = in.misses();
  t.miss_steps = in.miss_steps();
  t.miss_lateness_ns = in.miss_lateness_ns();
  t.lateness_hist = in.lateness_hist();
  t.held_steps = in.held_steps();
  t.watchdog_fired = in.watchdog_fired();
  t.watchdog_step = in.watchdog_step();
  t.safe_torque = in.safe_torque();
  t.deadline_failed = in.deadline_failed();
  t.series_stride = in.series_stride() > 0 ? in.series_stride() : 1;
  t.latency_series_ns = in.latency_series_ns();
  t.spin_ns = in.spin_ns();
  t.wake_median_ns = in.wake_median_ns();
  t.wake_p99_ns = in.wake_p99_ns();
  t.wake_max_ns = in.wake_max_ns();
  t.scheduling = from_wire(in.scheduling());
  return t;
}

}  // namespace fjr
