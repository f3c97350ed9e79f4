// Scenario validation: physical sanity and the limits of every key (the keys are the YAML keys).
#include "fjr/config/validate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "detail.hpp"
#include "fjr/config/objective.hpp"
#include "fjr/core/effects.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/text.hpp"
#include "fjr/core/time_grid.hpp"

namespace fjr {

using namespace config_detail;

namespace {

const std::vector<std::string> kTransports = names::strings(names::kTransports);
const std::vector<std::string> kAlgorithms = names::strings(names::kAlgorithmNames);
const std::vector<std::string> kGradients{"forward", "central"};
const std::vector<std::string> kFinish{"polish", "none"};
const std::vector<std::string> kPreconditions{"hessian", "none"};
constexpr const char* kWaitBound = "a wait of at most 86400 s (one day)";
static_assert(kMaxWaitS == 86400);
const std::string kNameExpected =
    "at most " + std::to_string(kMaxNameBytes) + " bytes of UTF-8 text without control characters";

void check_plant(const Ctx& c, const PlantParams& p, const std::string& prefix) {
  auto positive = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) c.fail(prefix + "." + name, "a positive number", num(v));
  };
  positive(p.k, "k");
  positive(p.Jm, "Jm");
  positive(p.I, "I");
  if (!(std::isfinite(p.Mgl) && p.Mgl >= 0))
    c.fail(prefix + ".Mgl", "a non-negative number", num(p.Mgl));
  if (!(p.gravity_sign == 1.0 || p.gravity_sign == -1.0))
    c.fail(prefix + ".gravity_sign", "1 or -1", num(p.gravity_sign));
}

void check_gains(const Ctx& c, const Gains& g, const std::string& key) {
  for (double v : g)
    if (!std::isfinite(v)) c.fail(key, "4 finite numbers", vec_text(g, num));
}

void check_noise(const Ctx& c, const NoiseSpec& n, std::int64_t h_ns, const std::string& prefix) {
  if (!(std::isfinite(n.sigma) && n.sigma >= 0))
    c.fail(prefix + ".sigma", "a non-negative number", num(n.sigma));
  if (n.sigma > 0 && (n.hold_ns <= 0 || n.hold_ns % h_ns != 0))
    c.fail(prefix + ".hold", "a positive whole number of steps h = " + ns_to_s(h_ns) + " s",
           ns_to_s(n.hold_ns));
}

Ctx ctx_of(const Scenario& s) {
  return Ctx{s.path.empty() ? std::string("scenario") : s.path};
}

// The name, the plant and model, the time grid, x0, cost and metrics.
void check_episode(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  // The name goes into summary.json, the printed table and the plot titles.
  if (s.name.size() > kMaxNameBytes)
    c.fail("name", kNameExpected, "a name of " + std::to_string(s.name.size()) + " bytes");
  if (const auto p = text_problem(s.name))
    c.fail("name", kNameExpected, "\"" + safe_text(s.name) + "\" (" + *p + ")");

  check_plant(c, ep.plant, "plant");
  check_plant(c, ep.model, "model");
  if (ep.h_ns <= 0) c.fail("h", "a positive step in seconds", ns_to_s(ep.h_ns));
  if (ep.steps < 1)
    c.fail("T", "a positive whole number of steps h", std::to_string(ep.steps) + " steps");
  // An episode of more than 1e8 steps would run for hours: almost certainly a typo.
  if (ep.steps > 100'000'000)
    c.fail("T", "at most 1e8 steps of h", std::to_string(ep.steps) + " steps");
  c.check_range("nodes", ep.nodes, 1, kMaxNodes);
  if (!(std::isfinite(ep.max_substep_s) && ep.max_substep_s > 0))
    c.fail("max_substep", "a positive number of seconds", num(ep.max_substep_s));
  for (double v : ep.x0)
    if (!std::isfinite(v)) c.fail("x0", "4 finite numbers", vec_text(ep.x0, num));

  for (double q : ep.Q)
    if (!(std::isfinite(q) && q >= 0))
      c.fail("cost.Q", "4 non-negative numbers", vec_text(ep.Q, num));
  if (!(std::isfinite(ep.R) && ep.R > 0)) c.fail("cost.R", "a positive number", num(ep.R));
  if (!(std::isfinite(ep.tube_radius) && ep.tube_radius > 0))
    c.fail("metrics.tube_radius", "a positive number", num(ep.tube_radius));
  if (ep.settle_ns < 0) c.fail("metrics.settle_time", "a non-negative time", ns_to_s(ep.settle_ns));
}

// The members: 1 to kMaxMembers, finite gains, sane plants.
void check_members(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  const auto B = ep.members.size();
  if (B < 1 || B > static_cast<std::size_t>(kMaxMembers))
    c.fail("members", "1 to " + std::to_string(kMaxMembers) + " members",
           std::to_string(B) + " members");
  for (std::size_t m = 0; m < B; ++m) {
    const std::string p = "members[" + std::to_string(m) + "]";
    check_gains(c, ep.members[m].gains, B == 1 ? std::string("gains") : p + ".gains");
    if (ep.members[m].plant) check_plant(c, *ep.members[m].plant, p + ".plant");
    if (ep.members[m].model) check_plant(c, *ep.members[m].model, p + ".model");
  }
}

// plant: {fmu: ...}: what an FMU plant cannot do is refused (docs/fmi.md, "An FMU as the plant of a
// lane").
void check_plant_fmu(const Ctx& c, const Scenario& s, Use use) {
  if (!s.plant_fmu.enabled()) return;
  const EpisodeSpec& ep = s.episode;
  const char* why = "with plant: {fmu: ...}";
  if (ep.hold != Hold::zoh)
    c.fail("hold", std::string("zoh ") + why + " (an FMU takes u at communication points)",
           "affine");
  if (ep.disturbances != Disturbances{})
    c.fail("disturbances", std::string("none ") + why, "a disturbances: section");
  if (ep.effects.any())
    c.fail("plant.fmu",
           "no modelled effects with it (delay, jitter, command_loss, actuator, sensor act in the "
           "built-in plant: docs/studies.md)",
           "an FMU and effects");
  for (std::size_t m = 0; m < ep.members.size(); ++m)
    if (ep.members[m].plant)
      c.fail("members[" + std::to_string(m) + "].plant",
             std::string("no plant of a member's own ") + why +
                 " (every member is an instance of the same FMU)",
             "one");
  if (s.uncertainty.enabled)
    c.fail("uncertainty", std::string("no uncertainty: section ") + why, "one");
  // fjr optimize tunes against the FMU in process (docs/fmi.md): the FMU steps on the scenario's
  // grid with a zero-order hold and reports the scenario's nodes, so must the optimiser's
  // episodes (its search grid, and its finish grid unless finish: none).
  if (use != Use::optimize) return;
  const OptimizerConfig& o = s.optimizer;
  const std::string set =
      " (the FMU's communication points and node outputs are the scenario's: "
      "optimizer: {hold: zoh, h: " +
      num(ep.h()) + ", nodes: " + std::to_string(ep.nodes) + ", finish: none})";
  if (o.hold != Hold::zoh) c.fail("optimizer.hold", std::string("zoh ") + why + set, "affine");
  if (o.h_ns != ep.h_ns)
    c.fail("optimizer.h", std::string("the scenario's h ") + why + set,
           num(static_cast<double>(o.h_ns) * 1e-9));
  if (o.nodes != ep.nodes)
    c.fail("optimizer.nodes", std::string("the scenario's nodes ") + why + set,
           std::to_string(o.nodes));
  if (o.finish == "polish" && (o.finish_h_ns != ep.h_ns || o.finish_nodes != ep.nodes))
    c.fail("optimizer.finish", std::string("none ") + why + set, "polish");
}

// The disturbances: section.
void check_disturbances(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  const Disturbances& d = ep.disturbances;
  check_noise(c, d.motor, ep.h_ns, "disturbances.motor_noise");
  check_noise(c, d.link, ep.h_ns, "disturbances.link_noise");
  for (double v : d.sensor_sigma)
    if (!(std::isfinite(v) && v >= 0))
      c.fail("disturbances.sensor_noise", "4 non-negative numbers", vec_text(d.sensor_sigma, num));
  if (d.step.enabled) {
    if (d.step.channel != TorqueChannel::motor && d.step.channel != TorqueChannel::link)
      c.fail("disturbances.step_torque.channel", "one of motor, link",
             std::to_string(static_cast<int>(d.step.channel)));
    if (!std::isfinite(d.step.value))
      c.fail("disturbances.step_torque.value", "a finite number", num(d.step.value));
    if (d.step.start_ns < 0 || d.step.start_ns % ep.h_ns != 0)
      c.fail("disturbances.step_torque.time",
             "a non-negative whole number of steps h = " + ns_to_s(ep.h_ns) + " s",
             ns_to_s(d.step.start_ns));
  }
  // The modelled effects (core/fjr/core/effects.hpp): ranges, and the actuator needs the
  // zero-order hold (it acts on the held value u_k).
  if (const auto bad = effects_problem(ep.effects)) c.fail(bad->key, bad->expected, bad->got);
  const ActuatorSpec& a = ep.effects.actuator;
  if (ep.hold == Hold::affine && (a.saturation > 0 || a.rate_limit > 0 || a.deadzone > 0))
    c.fail("actuator",
           "no actuator effects with hold: affine (they act on the value u_k of a "
           "zero-order hold)",
           "saturation/rate_limit/deadzone with hold: affine");
}

// The reference: section.
void check_reference(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  const ReferenceSpec& r = ep.reference;
  if (r.kind == ReferenceKind::sines) {
    if (r.terms.empty()) c.fail("reference.terms", "at least 1 sine term", "none");
    if (!std::isfinite(r.offset)) c.fail("reference.offset", "a finite number", num(r.offset));
    for (std::size_t i = 0; i < r.terms.size(); ++i) {
      const SineTerm& t = r.terms[i];
      if (!(std::isfinite(t.amplitude) && std::isfinite(t.omega) && std::isfinite(t.phase)))
        c.fail("reference.terms[" + std::to_string(i) + "]", "finite amplitude, omega and phase",
               "{amplitude: " + num(t.amplitude) + ", omega: " + num(t.omega) +
                   ", phase: " + num(t.phase) + "}");
    }
  } else if (r.kind == ReferenceKind::rest_to_rest) {
    if (!std::isfinite(r.from)) c.fail("reference.from", "a finite number", num(r.from));
    if (!std::isfinite(r.to)) c.fail("reference.to", "a finite number", num(r.to));
    if (r.duration_ns <= 0)
      c.fail("reference.duration", "a positive time in seconds", ns_to_s(r.duration_ns));
  } else if (r.kind != ReferenceKind::paper) {
    c.fail("reference.type", "one of paper, sines, rest_to_rest",
           std::to_string(static_cast<int>(r.kind)));
  }
}

// The continuous: section.
void check_continuous(const Ctx& c, const Scenario& s) {
  if (!(std::isfinite(s.continuous.rtol) && s.continuous.rtol > 0))
    c.fail("continuous.rtol", "a positive number", num(s.continuous.rtol));
  if (!(std::isfinite(s.continuous.atol) && s.continuous.atol > 0))
    c.fail("continuous.atol", "a positive number", num(s.continuous.atol));
  c.check_at_least("continuous.max_steps", s.continuous.max_steps, 1);
}

// The dds: section.
void check_dds(const Ctx& c, const Scenario& s) {
  const DdsConfig& dds = s.dds;
  c.check_range("dds.domain", dds.domain_id, 0, kMaxDomain);
  c.check_range("dds.lanes", dds.lanes, 1, kMaxLanes);
  check_choice(c, dds.transport, kTransports, "dds.transport");
  if (!dds.profile.empty()) {
    std::error_code ec;
    // "FILE#NAME" names a participant profile inside FILE (as the node flag --profile does).
    const std::string file = dds.profile.substr(0, dds.profile.rfind('#'));
    if (!std::filesystem::is_regular_file(file, ec))
      c.fail("dds.profile", "an existing Fast DDS XML profile file (or \"\")",
             "\"" + dds.profile + "\", which does not exist");
  }
  if (!dds.security.empty() && !std::filesystem::is_directory(dds.security))
    c.fail("dds.security", "a directory made by `fjr security init DIR` (or \"\")",
           "\"" + dds.security + "\", which is not a directory");
  if (const auto p = network_problem(dds.network))
    c.fail("dds.network." + p->key, p->expected, p->got);
  if (!dds.profile.empty() && dds.transport != names::kDefaultTransport)
    c.fail("dds.transport", "no transport with dds.profile (the profile sets the transports)",
           "\"" + dds.transport + "\"");
  if (!dds.profile.empty() && dds.network.any())
    c.fail("dds.network", "no network settings with dds.profile (the profile sets them)", "both");
  for (std::size_t i = 0; i < dds.external.size(); ++i) {
    const std::string& r = dds.external[i];
    if (!names::contains(names::kLaneRoles, r))
      c.fail("dds.external", "a list of roles (" + names::join(names::kLaneRoles) + ")",
             "\"" + r + "\"");
    for (std::size_t j = 0; j < i; ++j)
      if (dds.external[j] == r)
        c.fail("dds.external", "each role at most once", "\"" + r + "\" twice");
  }
  if (!(std::isfinite(dds.ready_timeout_s) && dds.ready_timeout_s > 0))
    c.fail("dds.ready_timeout", "a positive number of seconds", num(dds.ready_timeout_s));
  if (dds.ready_timeout_s > kMaxWaitS)
    c.fail("dds.ready_timeout", kWaitBound, num(dds.ready_timeout_s));
  if (!(std::isfinite(dds.step_timeout_s) && dds.step_timeout_s > 0))
    c.fail("dds.step_timeout", "a positive number of seconds", num(dds.step_timeout_s));
  if (dds.step_timeout_s > kMaxWaitS)
    c.fail("dds.step_timeout", kWaitBound, num(dds.step_timeout_s));
}

// The pacing: section.
void check_pacing(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  const PacingSpec& pc = s.episode.pacing;
  if (!(std::isfinite(pc.rtf) && pc.rtf > 0 && pc.rtf <= 1000))
    c.fail("pacing.rtf", "a real-time factor in (0, 1000]", num(pc.rtf));
  if (static_cast<double>(pc.watchdog_ns) * 1e-9 > kMaxWaitS)
    c.fail("pacing.watchdog", kWaitBound, ns_to_s(pc.watchdog_ns));
  if (pc.mode == PacingMode::realtime) {
    // The plant's clock: step k starts at t0 + k h / rtf, and waits up to the watchdog.
    const double wall_s = realtime_wall_s(s.episode, pc.rtf);
    if (!(wall_s <= kMaxRealtimeWallS))
      c.fail("pacing.rtf", kRealtimeWallBound, rtf_text(pc.rtf, wall_s));
    if (pc.watchdog_ns == 0 && 10.0 * static_cast<double>(ep.h_ns) * 1e-9 > kMaxWaitS)
      c.fail("pacing.watchdog", std::string(kWaitBound) + " (its default 10 h is longer: set it)",
             "the default 10 h = " + num(10.0 * static_cast<double>(ep.h_ns) * 1e-9) + " s");
  }
  // The deadline is a wall-clock budget per step, so it only binds a paced (real-time) run; in
  // lock-step it must merely be positive (a tiny h with the default deadline is fine).
  if (pc.deadline_ns <= 0 ||
      (pc.mode == PacingMode::realtime && pc.deadline_ns > pc.period_ns(s.episode.h_ns)))
    c.fail("pacing.deadline",
           "a positive time no longer than the wall-clock step h / rtf = " +
               ns_to_s(pc.period_ns(s.episode.h_ns)) + " s",
           ns_to_s(pc.deadline_ns));
  if (pc.watchdog_ns != 0 && pc.watchdog_ns < pc.deadline_ns)
    c.fail("pacing.watchdog", "at least pacing.deadline = " + ns_to_s(pc.deadline_ns) + " s",
           ns_to_s(pc.watchdog_ns));
  if (!std::isfinite(pc.safe_torque))
    c.fail("pacing.safe_torque", "a finite torque in N m", num(pc.safe_torque));
  const SchedulingSpec& sc = pc.scheduling;
  if (sc.policy == SchedPolicy::other && sc.priority != 0)
    c.fail("pacing.scheduling.priority", "0 (or no priority) with policy other",
           std::to_string(sc.priority));
  if (sc.policy != SchedPolicy::other &&
      (sc.priority < kMinRtPriority || sc.priority > kMaxRtPriority))
    c.fail("pacing.scheduling.priority",
           std::string("an integer in [1, 99] with policy ") + to_string(sc.policy),
           sc.priority == 0 ? std::string("none") : std::to_string(sc.priority));
  if (pc.spin_ns > 0 && pc.spin_ns >= pc.period_ns(s.episode.h_ns))
    c.fail("pacing.spin_us",
           "a spin shorter than the wall-clock step h / rtf = " +
               ns_to_s(pc.period_ns(s.episode.h_ns)) + " s",
           std::to_string(pc.spin_ns / 1000) + " us");
}

// The uncertainty: section.
void check_uncertainty(const Ctx& c, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  const UncertaintySpec& u = s.uncertainty;
  if (u.enabled) {
    const auto spread = [&](const char* name, const ParamSpread& p) {
      // uniform: 1 + rel xi >= 1 - rel > 0; normal (|xi| <= 3): 1 - 3 rel > 0
      const double max_rel = p.dist == SpreadKind::uniform ? 1.0 : 1.0 / 3.0;
      if (!(std::isfinite(p.rel) && p.rel >= 0 && p.rel < max_rel))
        c.fail(std::string("uncertainty.") + name + ".rel",
               std::string("a relative spread >= 0 and below ") +
                   (p.dist == SpreadKind::uniform ? "1 (uniform)" : "1/3 (normal, |xi| <= 3)"),
               num(p.rel));
    };
    spread("k", u.k);
    spread("Mgl", u.Mgl);
    spread("Jm", u.Jm);
    spread("I", u.I);
    c.check_range("uncertainty.samples", u.samples, 1, kMaxMembers);
    c.check_range("uncertainty.holdout_samples", u.holdout_samples, 1, kMaxMembers);
    if (ep.members.size() != 1)
      c.fail("uncertainty", "a scenario with one member (its gains are run on every sampled plant)",
             std::to_string(ep.members.size()) + " members");
  }
}

// The optimizer: section.
void check_optimizer(const Ctx& c, const Scenario& s) {
  const OptimizerConfig& o = s.optimizer;
  check_choice(c, o.algorithm, kAlgorithms, "optimizer.algorithm");
  check_choice(c, o.gradient, kGradients, "optimizer.gradient");
  check_choice(c, o.finish, kFinish, "optimizer.finish");
  check_choice(c, o.precondition, kPreconditions, "optimizer.precondition");
  if (!(std::isfinite(o.fd_step) && o.fd_step > 0))
    c.fail("optimizer.fd_step", "a positive number", num(o.fd_step));
  c.check_at_least("optimizer.max_evals", o.max_evals, 1);
  c.check_at_least("optimizer.restarts", o.restarts, 0);
  if (!(std::isfinite(o.ftol_rel) && o.ftol_rel >= 0))
    c.fail("optimizer.ftol_rel", "a non-negative number", num(o.ftol_rel));
  if (!(std::isfinite(o.xtol_rel) && o.xtol_rel >= 0))
    c.fail("optimizer.xtol_rel", "a non-negative number", num(o.xtol_rel));
  c.check_range("optimizer.nodes", o.nodes, 1, kMaxNodes);
  if (!(std::isfinite(o.max_substep_s) && o.max_substep_s > 0))
    c.fail("optimizer.max_substep", "a positive number of seconds", num(o.max_substep_s));
  // The optimiser's episodes are the scenario's on its grid: the same disturbance (see
  // regrid_problem).
  if (const std::string p = regrid_problem(s.episode, o.h_ns); !p.empty())
    c.fail("optimizer.h", p, num(static_cast<double>(o.h_ns) * 1e-9));
  c.check_range("optimizer.finish_nodes", o.finish_nodes, 1, kMaxNodes);
  if (const std::string p = regrid_problem(s.episode, o.finish_h_ns);
      o.finish == "polish" && !p.empty())
    c.fail("optimizer.finish_h", p, num(static_cast<double>(o.finish_h_ns) * 1e-9));
  if (!objective_of(o.objective))
    c.fail("optimizer.objective", "one of nominal, mean, worst, cvar:ALPHA (0 < ALPHA <= 1)",
           "\"" + o.objective + "\"");
  if (o.objective != "nominal" && !s.uncertainty.enabled)
    c.fail(
        "optimizer.objective",
        "nominal without an uncertainty: section (the plants to take the " + o.objective + " over)",
        "\"" + o.objective + "\"");
  if (o.lower) check_gains(c, *o.lower, "optimizer.lower");
  if (o.upper) check_gains(c, *o.upper, "optimizer.upper");
  if (o.lower && o.upper)
    for (std::size_t i = 0; i < 4; ++i)
      if (!((*o.lower)[i] < (*o.upper)[i]))
        c.fail("optimizer.lower",
               "bounds below optimizer.upper = " + vec_text(*o.upper, num) + " in every component",
               vec_text(*o.lower, num));
}

}  // namespace

std::int64_t estimated_trace_bytes(const Scenario& s, std::size_t traced_members) {
  const std::int64_t every = std::max(s.trace_every, 1);
  const std::int64_t rows = s.episode.steps / every + 1;
  // steps <= 1e8 and members <= 64 (checked before): no overflow.
  return rows * kTraceRowBytes * static_cast<std::int64_t>(traced_members);
}

void check_trace_size(const Scenario& s, std::size_t traced_members, const std::string& where,
                      const std::string& key) {
  const std::int64_t bytes = estimated_trace_bytes(s, traced_members);
  if (bytes <= s.trace_max_bytes) return;
  // The smallest trace_every n that fits: steps / n + 1 <= max_rows, i.e. steps / n <= r with
  // r = max_rows - 1, i.e. n = steps / (r + 1) + 1.
  const std::int64_t max_rows =
      s.trace_max_bytes / (kTraceRowBytes * static_cast<std::int64_t>(traced_members));
  std::string how;
  if (max_rows >= 2) {
    const std::int64_t n = s.episode.steps / max_rows + 1;
    how = "; write every n-th step with trace_every: " + std::to_string(n) + " (or --trace-every " +
          std::to_string(n) + ") or more, or raise trace_max_bytes";
  } else {
    how = "; raise trace_max_bytes";
  }
  std::ostringstream got;
  got << "an estimated " << std::setprecision(3) << static_cast<double>(bytes) * 1e-9 << " GB ("
      << s.episode.steps / std::max(s.trace_every, 1) + 1 << " rows of ~" << kTraceRowBytes
      << " bytes";
  if (traced_members > 1) got << " in each of " << traced_members << " trace files";
  got << " with h = " << ns_to_s(s.episode.h_ns) << " s, trace_every = " << s.trace_every << ")";
  throw InputError(
      where, key,
      "a trace of at most trace_max_bytes = " + std::to_string(s.trace_max_bytes) + " bytes" + how,
      got.str());
}

void validate(const Scenario& s, Use use) {
  const Ctx c = ctx_of(s);
  check_episode(c, s);
  check_members(c, s);
  check_disturbances(c, s);
  check_reference(c, s);
  check_continuous(c, s);
  check_dds(c, s);
  check_pacing(c, s);
  check_uncertainty(c, s);
  check_plant_fmu(c, s, use);
  c.check_at_least("trace_every", s.trace_every, 1);
  if (s.trace_max_bytes < 1)
    c.fail("trace_max_bytes", "a positive number of bytes", std::to_string(s.trace_max_bytes));
  check_trace_size(s, 1, c.where, "trace_max_bytes");

  // The optimizer section: read by `fjr optimize` only.
  if (use != Use::run) check_optimizer(c, s);
  if (use == Use::optimize && s.dds.ros2_robot)
    c.fail("dds.ros2_robot",
           "no ROS 2 robot for fjr optimize (its episodes run in lock step on fjr's lanes; "
           "`fjr run` drives the robot)",
           "true");
}

}  // namespace fjr
