// The resolved scenario file: every default and override filled in.
#include "fjr/config/resolved.hpp"

#include <cstdio>
#include <ostream>
#include <sstream>
#include <vector>

#include "detail.hpp"

namespace fjr {

using namespace config_detail;

namespace {

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string plant_text(const PlantParams& p) {
  return "{k: " + num(p.k) + ", Mgl: " + num(p.Mgl) + ", Jm: " + num(p.Jm) + ", I: " + num(p.I) +
         ", gravity_sign: " + num(p.gravity_sign) + "}";
}

std::string list_text(const std::vector<std::string>& v) {
  std::string t = "[";
  for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + yaml_quote(v[i]);
  return t + "]";
}

const char* bool_text(bool b) {
  return b ? "true" : "false";
}

// name, the grid, x0, plant and model.
void write_grid(std::ostream& y, const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  y << "name: " << yaml_quote(s.name) << "\n";
  y << "T: " << ns_to_s(ep.steps * ep.h_ns) << "\n";
  y << "h: " << ns_to_s(ep.h_ns) << "\n";
  y << "hold: " << (ep.hold == Hold::affine ? "affine" : "zoh") << "\n";
  y << "nodes: " << ep.nodes << "\n";
  y << "max_substep: " << num(ep.max_substep_s) << "\n";
  y << "x0: " << vec_text(ep.x0, num) << "\n";
  if (s.plant_fmu.enabled()) {  // the FMU's absolute path and the variables it maps
    const PlantFmuSpec& f = s.plant_fmu;
    y << "plant: {fmu: " << yaml_quote(f.path) << ", inputs: {u: " << yaml_quote(f.u)
      << "}, outputs: {x1: " << yaml_quote(f.x[0]) << ", x2: " << yaml_quote(f.x[1])
      << ", x3: " << yaml_quote(f.x[2]) << ", x4: " << yaml_quote(f.x[3]) << "}}\n";
  } else {
    y << "plant: " << plant_text(ep.plant) << "\n";
  }
  y << "model: " << plant_text(ep.model) << "\n";
}

// reference, cost and metrics.
void write_problem(std::ostream& y, const EpisodeSpec& ep) {
  const ReferenceSpec& r = ep.reference;
  switch (r.kind) {
    case ReferenceKind::sines: {
      y << "reference:\n  type: sines\n  offset: " << num(r.offset)
        << "\n  terms:" << (r.terms.empty() ? " []\n" : "\n");
      for (const SineTerm& t : r.terms)
        y << "    - {amplitude: " << num(t.amplitude) << ", omega: " << num(t.omega)
          << ", phase: " << num(t.phase) << "}\n";
      break;
    }
    case ReferenceKind::rest_to_rest:
      y << "reference: {type: rest_to_rest, from: " << num(r.from) << ", to: " << num(r.to)
        << ", start: " << ns_to_s(r.start_ns) << ", duration: " << ns_to_s(r.duration_ns) << "}\n";
      break;
    default:
      y << "reference: {type: paper}\n";
      break;
  }
  y << "cost: {Q: " << vec_text(ep.Q, num) << ", R: " << num(ep.R) << "}\n";
  y << "metrics: {tube_radius: " << num(ep.tube_radius)
    << ", settle_time: " << ns_to_s(ep.settle_ns) << "}\n";
}

void write_members(std::ostream& y, const EpisodeSpec& ep) {
  y << "members:" << (ep.members.empty() ? " []\n" : "\n");
  for (const MemberSpec& m : ep.members) {
    y << "  - gains: " << vec_text(m.gains, num) << "\n";
    y << "    seed: " << m.seed << "\n";
    if (m.plant) y << "    plant: " << plant_text(*m.plant) << "\n";
    if (m.model) y << "    model: " << plant_text(*m.model) << "\n";
  }
}

void write_disturbances(std::ostream& y, const Disturbances& d, const CommandEffects& e) {
  y << "disturbances:\n";
  y << "  motor_noise: {sigma: " << num(d.motor.sigma) << ", hold: " << ns_to_s(d.motor.hold_ns)
    << "}\n";
  y << "  link_noise: {sigma: " << num(d.link.sigma) << ", hold: " << ns_to_s(d.link.hold_ns)
    << "}\n";
  y << "  sensor_noise: " << vec_text(d.sensor_sigma, num) << "\n";
  y << "  step_torque: {enabled: " << bool_text(d.step.enabled)
    << ", channel: " << (d.step.channel == TorqueChannel::link ? "link" : "motor")
    << ", value: " << num(d.step.value) << ", time: " << ns_to_s(d.step.start_ns) << "}\n";
  // The modelled effects (docs/studies.md): steps of h, 0 = off.
  y << "  delay: {steps: " << e.delay_steps << "}\n";
  y << "  jitter: {max_steps: " << e.jitter_max_steps << ", p: " << num(e.jitter_p) << "}\n";
  y << "  command_loss: {p: " << num(e.loss_p) << "}\n";
}

void write_io_effects(std::ostream& y, const EffectsSpec& e) {
  y << "actuator: {saturation: " << num(e.actuator.saturation)
    << ", rate_limit: " << num(e.actuator.rate_limit) << ", deadzone: " << num(e.actuator.deadzone)
    << "}\n";
  y << "sensor: {quantization: " << vec_text(e.sensor.quantization, num)
    << ", delay_steps: " << e.sensor.delay_steps << "}\n";
}

void write_continuous(std::ostream& y, const CvodeOptions& c) {
  y << "continuous: {rtol: " << num(c.rtol) << ", atol: " << num(c.atol)
    << ", max_steps: " << c.max_steps << "}\n";
}

// dds, with dds.network and dds.external.
void write_dds(std::ostream& y, const DdsConfig& dds) {
  y << "dds:\n  domain: " << dds.domain_id << "\n  profile: " << yaml_quote(dds.profile)
    << "\n  transport: " << yaml_quote(dds.transport)
    << "\n  data_sharing: " << bool_text(dds.data_sharing)
    << "\n  ready_timeout: " << num(dds.ready_timeout_s)
    << "\n  step_timeout: " << num(dds.step_timeout_s) << "\n  lanes: " << dds.lanes
    << "\n  observers: " << dds.observers << "\n";
  y << "  ros2_mirror: " << (dds.ros2_mirror ? "true" : "false")
    << "\n  ros2_robot: " << (dds.ros2_robot ? "true" : "false")
    << "\n  ros2:\n    namespace: " << yaml_quote(dds.ros2.ns) << "\n";
  if (dds.ros2.domain) y << "    domain: " << *dds.ros2.domain << "\n";
  y << "    subscribers: " << dds.ros2.subscribers << "\n";
  if (!dds.security.empty()) y << "  security: " << yaml_quote(dds.security) << "\n";
  const NetworkOptions& n = dds.network;
  y << "  network:\n    interfaces: " << list_text(n.interfaces)
    << "\n    peers: " << list_text(n.peers)
    << "\n    discovery_server: " << yaml_quote(n.discovery_server)
    << "\n    multicast: " << bool_text(n.multicast)
    << "\n    max_participants_per_host: " << n.max_participants_per_host << "\n";
  y << "  external: " << list_text(dds.external) << "\n";
}

void write_optimizer(std::ostream& y, const OptimizerConfig& o) {
  y << "optimizer:\n  algorithm: " << yaml_quote(o.algorithm)
    << "\n  gradient: " << yaml_quote(o.gradient) << "\n  fd_step: " << num(o.fd_step)
    << "\n  max_evals: " << o.max_evals << "\n  ftol_rel: " << num(o.ftol_rel)
    << "\n  xtol_rel: " << num(o.xtol_rel) << "\n  restarts: " << o.restarts << "\n";
  if (o.lower) y << "  lower: " << vec_text(*o.lower, num) << "\n";
  if (o.upper) y << "  upper: " << vec_text(*o.upper, num) << "\n";
  y << "  hold: " << (o.hold == Hold::affine ? "affine" : "zoh") << "\n  h: " << ns_to_s(o.h_ns)
    << "\n  nodes: " << o.nodes << "\n  max_substep: " << num(o.max_substep_s) << "\n";
  y << "  precondition: " << yaml_quote(o.precondition) << "\n";
  y << "  finish: " << yaml_quote(o.finish) << "\n  finish_h: " << ns_to_s(o.finish_h_ns)
    << "\n  finish_nodes: " << o.finish_nodes << "\n";
  y << "  objective: " << yaml_quote(o.objective) << "\n";
}

// uncertainty (only when the scenario has the section).
void write_uncertainty(std::ostream& y, const UncertaintySpec& u) {
  if (!u.enabled) return;
  const auto spread = [&](const char* name, const ParamSpread& p) {
    y << "  " << name << ": {rel: " << num(p.rel)
      << ", dist: " << (p.dist == SpreadKind::normal ? "normal" : "uniform") << "}\n";
  };
  y << "uncertainty:\n";
  spread("k", u.k);
  spread("Mgl", u.Mgl);
  spread("Jm", u.Jm);
  spread("I", u.I);
  y << "  samples: " << u.samples << "\n  seed: " << u.seed
    << "\n  holdout_seed: " << u.holdout_seed << "\n  holdout_samples: " << u.holdout_samples
    << "\n  noise_seeds: " << bool_text(u.noise_seeds) << "\n";
}

void write_pacing(std::ostream& y, const PacingSpec& pc) {
  y << "pacing: {mode: " << (pc.mode == PacingMode::realtime ? "realtime" : "lockstep")
    << ", rtf: " << num(pc.rtf) << ", deadline: " << ns_to_s(pc.deadline_ns)
    << ", on_miss: " << to_string(pc.on_miss);
  if (pc.watchdog_ns > 0) y << ", watchdog: " << ns_to_s(pc.watchdog_ns);
  y << ", safe_torque: " << num(pc.safe_torque);
  if (pc.spin_ns > 0) y << ", spin_us: " << pc.spin_ns / 1000;
  if (pc.scheduling.requested()) {
    y << ", scheduling: {policy: " << to_string(pc.scheduling.policy)
      << ", priority: " << pc.scheduling.priority << ", cpu: [";
    for (std::size_t i = 0; i < pc.scheduling.cpus.size(); ++i)
      y << (i ? ", " : "") << pc.scheduling.cpus[i];
    y << "], lock_memory: " << (pc.scheduling.lock_memory ? "true" : "false") << "}";
  }
  y << "}\n";
}

}  // namespace

std::string resolved_yaml(const Scenario& s) {
  std::ostringstream y;
  y << "# The scenario with every default and override filled in (from " << yaml_quote(s.path)
    << ").\n";
  write_grid(y, s);
  write_problem(y, s.episode);
  write_members(y, s.episode);
  write_disturbances(y, s.episode.disturbances, s.episode.effects.command);
  write_io_effects(y, s.episode.effects);
  write_continuous(y, s.continuous);
  write_dds(y, s.dds);
  write_optimizer(y, s.optimizer);
  write_uncertainty(y, s.uncertainty);
  y << "trace_every: " << s.trace_every << "\n";
  y << "trace_max_bytes: " << s.trace_max_bytes << "\n";
  write_pacing(y, s.episode.pacing);
  return y.str();
}

}  // namespace fjr
