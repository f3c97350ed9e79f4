// Scenario files: parsing (YAML text -> Scenario).
//
// Format (YAML; every key is optional and takes the default of the structs in
// core/fjr/core/spec.hpp, plant/fjr/plant/cvode_solver.hpp and config/fjr/config/scenario.hpp; an
// unknown key is an error that names its line, the key and the allowed ones, and the nearest
// allowed key when one is close, "did you mean"):
//
//   name: paper_r10          # default: the file name without its extension
//   T: 7.0                   # s, horizon; a whole number of steps h
//   h: 0.001                 # s, communication step (a whole number of nanoseconds)
//   hold: zoh                # zoh | affine
//   nodes: 2                 # Gauss-Legendre nodes per step, 1..8
//   max_substep: 2.5e-4      # s, the fixed integrator substep inside a step is at most this
//   x0: [0, 0, 0, 0]         # initial state x1..x4
//   plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}   # the truth
//   model: {...}             # the controller's copy; keys default to the values of `plant`
//   reference: {type: paper}
//              # or {type: sines, offset: 1, terms: [{amplitude: 0.5, omega: 1, phase: 0}]}
//              # or {type: rest_to_rest, from: 0, to: 1, start: 0.5, duration: 2}  (times in s)
//   cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}      # Q is the diagonal
//   metrics: {tube_radius: 0.01, settle_time: 3.0}  # max |e_i| is reported for t >= settle_time
//   gains: [3.28, -703.66, 1416.4, 25.2]   # one member with these gains, or the default gains
//                                          # of the members that give none
//   members:                 # 1..64 members; every key optional
//     - {gains: [...], seed: 1, plant: {...}, model: {...}}
//                            # a member's plant keys default to `plant`, its model keys to `model`
//   seed: 1                  # member m's seed defaults to seed + m
//   disturbances:
//     motor_noise: {sigma: 0.1, hold: 0.001}   # N m; hold in s, a whole number of steps
//     link_noise: {sigma: 0.0, hold: 0.001}
//     sensor_noise: [0, 0, 0, 0]               # sigma per measured state component
//     step_torque: {channel: motor, value: 0.5, time: 2.0}   # motor | link; time in s, a whole
//                                              # number of steps; `enabled` defaults to true
//                                              # when the key is present
//     delay: {steps: 0}                        # network effects (docs/studies.md): steps of h
//     jitter: {max_steps: 0, p: 0}
//     command_loss: {p: 0}
//   actuator: {saturation: 0, rate_limit: 0, deadzone: 0}   # N m, N m/s, N m; 0: off
//   sensor: {quantization: [0, 0, 0, 0], delay_steps: 0}
//   continuous: {rtol: 1.0e-10, atol: 1.0e-12, max_steps: 1000000}
//   dds: {domain: 42, profile: "", transport: shm+udp, data_sharing: false, ready_timeout: 10,
//         step_timeout: 3, lanes: 1, observers: 0}
//        # profile: a Fast DDS XML file; a relative path is taken relative to the scenario file
//        # security: DIR of `fjr security init` (DDS-Security on), relative like profile
//        # (stored absolute)
//   dds.network: {interfaces: [10.77.0.2], peers: [10.77.0.1], discovery_server: "10.77.0.1:11811",
//                 multicast: true, max_participants_per_host: 0}   # default: loopback only
//   dds.external: [plant]    # roles that run elsewhere: the launchers attach to them
//   dds.ros2_mirror: false   # publish member 0's steps on ROS 2 topics (docs/ros2.md)
//   dds.ros2_robot: false    # fjr run drives a ROS 2 robot under dds.ros2.namespace (docs/ros2.md)
//   dds.ros2: {namespace: /fjr, domain: 0, subscribers: 0}
//        # domain: default $ROS_DOMAIN_ID, else 0; subscribers: the mirror waits for them
//   optimizer: {algorithm: LD_LBFGS, gradient: central, fd_step: 1e-6, max_evals: 2000,
//               ftol_rel: 1e-12, xtol_rel: 1e-10, restarts: 8, lower: [...], upper: [...],
//               finish: polish}   # polish | none
//        # checked only when the scenario is loaded for `fjr optimize` (or `fjr validate`)
//   trace_every: 1           # write every n-th step to trace.csv
//   trace_max_bytes: 1000000000   # refuse a run whose trace would be larger (estimated)
//   pacing: {mode: lockstep, rtf: 1.0, deadline: 0.0005, on_miss: hold, watchdog: 0.01,
//            safe_torque: 0,   # realtime: the plant paces steps at h / rtf (pacing.hpp);
//                              # watchdog defaults to 10 h
//            spin_us: 0, scheduling: {policy: other, priority: 0, cpu: [], lock_memory: false}}
//                              # realtime: the paced threads' policy, CPU, memory lock
//
// Times are converted to integer nanoseconds with llround; a time that is not a whole number of
#include "fjr/config/parse.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "detail.hpp"
#include "effects_read.hpp"
#include "fjr/config/validate.hpp"
#include "fjr/core/ros2_namespace.hpp"
#include "fjr/core/text.hpp"
#include "fjr/core/time_grid.hpp"
#include "yaml_read.hpp"

namespace fjr {

using namespace config_detail;

namespace {

constexpr const char* kHoldWords = "one of zoh, affine";
const std::vector<std::string> kSpreads{"uniform", "normal"};

PlantParams read_plant(const Ctx& c, const YAML::Node& n, const std::string& prefix,
                       PlantParams p) {
  MapReader m(c, n, prefix, {"k", "Mgl", "Jm", "I", "gravity_sign"});
  if (m.has("k")) p.k = read_number(c, m.get("k"), m.key("k"));
  if (m.has("Mgl")) p.Mgl = read_number(c, m.get("Mgl"), m.key("Mgl"));
  if (m.has("Jm")) p.Jm = read_number(c, m.get("Jm"), m.key("Jm"));
  if (m.has("I")) p.I = read_number(c, m.get("I"), m.key("I"));
  if (m.has("gravity_sign"))
    p.gravity_sign = read_number(c, m.get("gravity_sign"), m.key("gravity_sign"));
  return p;
}

NoiseSpec read_noise(const Ctx& c, const YAML::Node& n, const std::string& prefix) {
  NoiseSpec s;
  MapReader m(c, n, prefix, {"sigma", "hold"});
  if (m.has("sigma")) s.sigma = read_number(c, m.get("sigma"), m.key("sigma"));
  if (m.has("hold")) s.hold_ns = read_time_ns(c, m.get("hold"), m.key("hold"));
  return s;
}

ReferenceSpec read_reference(const Ctx& c, const YAML::Node& n) {
  ReferenceSpec r;
  const std::vector<std::string> types{"paper", "sines", "rest_to_rest"};
  std::size_t type = 0;
  if (n.IsMap() && n["type"]) type = read_choice(c, n["type"], "reference.type", types);
  r.kind = static_cast<ReferenceKind>(type);
  std::vector<std::string> allowed{"type"};
  if (r.kind == ReferenceKind::sines) allowed.insert(allowed.end(), {"offset", "terms"});
  if (r.kind == ReferenceKind::rest_to_rest)
    allowed.insert(allowed.end(), {"from", "to", "start", "duration"});
  MapReader m(c, n, "reference", allowed);
  if (r.kind == ReferenceKind::sines) {
    if (m.has("offset")) r.offset = read_number(c, m.get("offset"), m.key("offset"));
    if (m.has("terms")) {
      const YAML::Node& t = m.get("terms");
      if (!t.IsSequence()) c.fail("reference.terms", "a list of sine terms", describe(t));
      for (std::size_t i = 0; i < t.size(); ++i) {
        const std::string p = "reference.terms[" + std::to_string(i) + "]";
        MapReader tm(c, t[i], p, {"amplitude", "omega", "phase"});
        SineTerm s;
        if (tm.has("amplitude"))
          s.amplitude = read_number(c, tm.get("amplitude"), tm.key("amplitude"));
        if (tm.has("omega")) s.omega = read_number(c, tm.get("omega"), tm.key("omega"));
        if (tm.has("phase")) s.phase = read_number(c, tm.get("phase"), tm.key("phase"));
        r.terms.push_back(s);
      }
    }
  } else if (r.kind == ReferenceKind::rest_to_rest) {
    if (m.has("from")) r.from = read_number(c, m.get("from"), m.key("from"));
    if (m.has("to")) r.to = read_number(c, m.get("to"), m.key("to"));
    if (m.has("start")) r.start_ns = read_time_ns(c, m.get("start"), m.key("start"));
    if (m.has("duration")) r.duration_ns = read_time_ns(c, m.get("duration"), m.key("duration"));
  }
  return r;
}

MemberSpec read_member(const Ctx& c, const YAML::Node& n, std::size_t i, const Gains& gains,
                       std::uint64_t seed, const PlantParams& plant, const PlantParams& model) {
  const std::string p = "members[" + std::to_string(i) + "]";
  MapReader m(c, n, p, {"gains", "seed", "plant", "model"});
  MemberSpec s;
  s.gains = m.has("gains") ? read_vec4(c, m.get("gains"), m.key("gains")) : gains;
  s.seed = m.has("seed") ? read_seed(c, m.get("seed"), m.key("seed")) : seed + i;
  if (m.has("plant")) s.plant = read_plant(c, m.get("plant"), m.key("plant"), plant);
  if (m.has("model")) s.model = read_plant(c, m.get("model"), m.key("model"), model);
  return s;
}

// The largest step h' <= target that the episode can be re-gridded to (regrid_problem): the
// target itself, else the largest multiple m h of the episode's own h below it (m = 1 fits
// whenever the episode is valid); the episode's h when it is above the target.
std::int64_t fitting_step(const EpisodeSpec& ep, std::int64_t target_ns) {
  if (ep.h_ns <= 0 || regrid_problem(ep, target_ns).empty()) return target_ns;
  for (std::int64_t m = target_ns / ep.h_ns; m > 1; --m)
    if (regrid_problem(ep, m * ep.h_ns).empty()) return m * ep.h_ns;
  return ep.h_ns;
}

// The time grid (T, h: seconds -> integer ns), the hold, the nodes, the substep, x0.
void read_grid(const Ctx& c, const MapReader& m, EpisodeSpec& ep) {
  const std::string& where = c.where;
  // Time grid: T and h in seconds -> integer ns; T = steps * h exactly.
  if (m.has("h")) ep.h_ns = read_time_ns(c, m.get("h"), "h");
  if (ep.h_ns <= 0)
    c.fail("h", "a positive step in seconds", m.has("h") ? describe(m.get("h")) : "");
  std::int64_t T_ns = 7'000'000'000;
  if (m.has("T")) T_ns = read_time_ns(c, m.get("T"), "T");
  if (T_ns <= 0)
    c.fail("T", "a positive horizon in seconds", m.has("T") ? describe(m.get("T")) : "");
  if (T_ns % ep.h_ns != 0)
    c.fail("T", "a whole number of steps h = " + ns_to_s(ep.h_ns) + " s",
           m.has("T") ? describe(m.get("T")) : "the default T = " + ns_to_s(T_ns) + " s");
  ep.steps = T_ns / ep.h_ns;

  if (m.has("hold")) ep.hold = parse_hold(read_string(c, m.get("hold"), "hold"), where, "hold");
  if (m.has("nodes")) ep.nodes = static_cast<int>(read_integer(c, m.get("nodes"), "nodes"));
  if (m.has("max_substep")) ep.max_substep_s = read_number(c, m.get("max_substep"), "max_substep");
  if (m.has("x0")) ep.x0 = read_vec4(c, m.get("x0"), "x0");
}

bool is_fmu_plant(const YAML::Node& n) {
  return n.IsMap() && n["fmu"];
}

// plant: {fmu: FILE.fmu, inputs: {u: NAME}, outputs: {x1: NAME, ..., x4: NAME}}; the file
// must exist (its variables are checked when it is loaded: fmi/fjr/fmi/fmu_plant.hpp).
PlantFmuSpec read_plant_fmu(const Ctx& c, const YAML::Node& n) {
  PlantFmuSpec f;
  MapReader m(c, n, "plant", {"fmu", "inputs", "outputs"});
  const std::string given = read_string(c, m.get("fmu"), "plant.fmu");
  f.path = path_of_scenario(c.where, given);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(f.path, ec))
    throw InputError(where_at(c.where, m.get("fmu")), "plant.fmu", "an FMU file",
                     "\"" + given + "\", no such file");
  if (m.has("inputs")) {
    MapReader im(c, m.get("inputs"), "plant.inputs", {"u"});
    if (im.has("u")) f.u = read_string(c, im.get("u"), "plant.inputs.u");
  }
  if (m.has("outputs")) {
    MapReader om(c, m.get("outputs"), "plant.outputs", {"x1", "x2", "x3", "x4"});
    for (std::size_t i = 0; i < 4; ++i) {
      const std::string k = "x" + std::to_string(i + 1);
      if (om.has(k)) f.x[i] = read_string(c, om.get(k), om.key(k));
    }
  }
  return f;
}

// The sections plant, model, reference, cost and metrics.
void read_problem(const Ctx& c, const MapReader& m, EpisodeSpec& ep) {
  if (m.has("plant") && !is_fmu_plant(m.get("plant")))
    ep.plant = read_plant(c, m.get("plant"), "plant", ep.plant);
  ep.model = m.has("model") ? read_plant(c, m.get("model"), "model", ep.plant) : ep.plant;

  if (m.has("reference")) ep.reference = read_reference(c, m.get("reference"));

  if (m.has("cost")) {
    MapReader cm(c, m.get("cost"), "cost", {"Q", "R"});
    if (cm.has("Q")) ep.Q = read_vec4(c, cm.get("Q"), "cost.Q");
    if (cm.has("R")) ep.R = read_number(c, cm.get("R"), "cost.R");
  }
  if (m.has("metrics")) {
    MapReader mm(c, m.get("metrics"), "metrics", {"tube_radius", "settle_time"});
    if (mm.has("tube_radius"))
      ep.tube_radius = read_number(c, mm.get("tube_radius"), "metrics.tube_radius");
    if (mm.has("settle_time"))
      ep.settle_ns = read_time_ns(c, mm.get("settle_time"), "metrics.settle_time");
  }
}

// The members: gains, seed, members.
void read_members(const Ctx& c, const MapReader& m, EpisodeSpec& ep) {
  // Members: `gains` is one member, or the default gains of listed members.
  Gains gains = MemberSpec{}.gains;
  if (m.has("gains")) gains = read_vec4(c, m.get("gains"), "gains");
  std::uint64_t seed = 1;
  if (m.has("seed")) seed = read_seed(c, m.get("seed"), "seed");
  ep.members.clear();
  if (m.has("members")) {
    const YAML::Node& mn = m.get("members");
    if (!mn.IsSequence()) c.fail("members", "a list of members", describe(mn));
    for (std::size_t i = 0; i < mn.size(); ++i)
      ep.members.push_back(read_member(c, mn[i], i, gains, seed, ep.plant, ep.model));
  } else {
    MemberSpec one;
    one.gains = gains;
    one.seed = seed;
    ep.members.push_back(one);
  }
}

// The disturbances: section.
void read_disturbances(const Ctx& c, const MapReader& m, EpisodeSpec& ep) {
  if (m.has("disturbances")) {
    std::vector<std::string> keys{"motor_noise", "link_noise", "sensor_noise", "step_torque"};
    keys.insert(keys.end(), kCommandEffectKeys.begin(), kCommandEffectKeys.end());
    MapReader dm(c, m.get("disturbances"), "disturbances", keys);
    read_command_effects(c, dm, ep.effects.command);
    Disturbances& d = ep.disturbances;
    if (dm.has("motor_noise"))
      d.motor = read_noise(c, dm.get("motor_noise"), "disturbances.motor_noise");
    if (dm.has("link_noise"))
      d.link = read_noise(c, dm.get("link_noise"), "disturbances.link_noise");
    if (dm.has("sensor_noise"))
      d.sensor_sigma = read_vec4(c, dm.get("sensor_noise"), "disturbances.sensor_noise");
    if (dm.has("step_torque")) {
      MapReader st(c, dm.get("step_torque"), "disturbances.step_torque",
                   {"enabled", "channel", "value", "time"});
      d.step.enabled =
          st.has("enabled") ? read_bool(c, st.get("enabled"), st.key("enabled")) : true;
      if (st.has("channel"))
        d.step.channel = static_cast<TorqueChannel>(
            read_choice(c, st.get("channel"), st.key("channel"), {"motor", "link"}));
      if (st.has("value")) d.step.value = read_number(c, st.get("value"), st.key("value"));
      if (st.has("time")) d.step.start_ns = read_time_ns(c, st.get("time"), st.key("time"));
    }
  }
}

// The continuous: section.
void read_continuous(const Ctx& c, const MapReader& m, Scenario& s) {
  if (m.has("continuous")) {
    MapReader cm(c, m.get("continuous"), "continuous", {"rtol", "atol", "max_steps"});
    if (cm.has("rtol")) s.continuous.rtol = read_number(c, cm.get("rtol"), cm.key("rtol"));
    if (cm.has("atol")) s.continuous.atol = read_number(c, cm.get("atol"), cm.key("atol"));
    if (cm.has("max_steps"))
      s.continuous.max_steps = static_cast<long>(read_integer(
          c, cm.get("max_steps"), cm.key("max_steps"), 1, std::numeric_limits<long>::max()));
  }
}

// The dds: section (with dds.network and dds.external).
// dds.ros2_mirror, dds.ros2 {namespace, domain, subscribers} (docs/ros2.md).
void read_dds_ros2(const Ctx& c, const MapReader& dm, DdsConfig& d) {
  if (dm.has("ros2_mirror")) d.ros2_mirror = read_bool(c, dm.get("ros2_mirror"), "dds.ros2_mirror");
  if (dm.has("ros2_robot")) d.ros2_robot = read_bool(c, dm.get("ros2_robot"), "dds.ros2_robot");
  if (dm.has("ros2")) {
    MapReader rm(c, dm.get("ros2"), "dds.ros2", {"namespace", "domain", "subscribers"});
    if (rm.has("namespace")) {
      d.ros2.ns = read_string(c, rm.get("namespace"), rm.key("namespace"));
      if (!ros2::namespace_problem(d.ros2.ns).empty())
        c.fail(rm.key("namespace"),
               "a ROS 2 namespace such as /fjr (\"/\" or /a/b: letters, digits and '_', no "
               "token starting with a digit, no empty token, no '/' at the end)",
               describe(rm.get("namespace")));
    }
    if (rm.has("domain"))
      d.ros2.domain = static_cast<int>(read_integer(c, rm.get("domain"), rm.key("domain"), 0, 232));
    if (rm.has("subscribers"))
      d.ros2.subscribers =
          static_cast<int>(read_integer(c, rm.get("subscribers"), rm.key("subscribers"), 0, 16));
  }
  if (d.ros2_mirror && !d.security.empty())
    c.fail("dds.ros2_mirror", "no ROS 2 mirror with dds.security (the mirror is unsecured)",
           "true");
  if (d.ros2_robot && (d.ros2_mirror || !d.security.empty()))
    c.fail("dds.ros2_robot",
           "no dds.ros2_mirror or dds.security with it (the robot is the plant; its topics are "
           "plain ROS 2 topics already)",
           "true");
}

void read_dds(const Ctx& c, const MapReader& m, Scenario& s) {
  const std::string& where = c.where;
  if (m.has("dds")) {
    MapReader dm(
        c, m.get("dds"), "dds",
        {"domain", "profile", "transport", "data_sharing", "ready_timeout", "step_timeout", "lanes",
         "security", "network", "external", "observers", "ros2_mirror", "ros2_robot", "ros2"});
    DdsConfig& d = s.dds;
    if (dm.has("domain"))
      d.domain_id = static_cast<int>(read_integer(c, dm.get("domain"), "dds.domain"));
    if (dm.has("profile"))
      d.profile = path_of_scenario(where, read_string(c, dm.get("profile"), "dds.profile"));
    if (dm.has("security"))
      d.security = path_of_scenario(where, read_string(c, dm.get("security"), "dds.security"));
    if (dm.has("network")) {
      MapReader nm(
          c, dm.get("network"), "dds.network",
          {"interfaces", "peers", "discovery_server", "multicast", "max_participants_per_host"});
      NetworkOptions& n = d.network;
      if (nm.has("interfaces"))
        n.interfaces = read_string_list(c, nm.get("interfaces"), nm.key("interfaces"));
      if (nm.has("peers")) n.peers = read_string_list(c, nm.get("peers"), nm.key("peers"));
      if (nm.has("discovery_server"))
        n.discovery_server = read_string(c, nm.get("discovery_server"), nm.key("discovery_server"));
      if (nm.has("multicast")) n.multicast = read_bool(c, nm.get("multicast"), nm.key("multicast"));
      if (nm.has("max_participants_per_host"))
        n.max_participants_per_host = static_cast<int>(read_integer(
            c, nm.get("max_participants_per_host"), nm.key("max_participants_per_host"), 0, 120));
    }
    if (dm.has("external")) d.external = read_string_list(c, dm.get("external"), "dds.external");
    if (dm.has("transport")) d.transport = read_string(c, dm.get("transport"), "dds.transport");
    if (dm.has("data_sharing"))
      d.data_sharing = read_bool(c, dm.get("data_sharing"), "dds.data_sharing");
    if (dm.has("ready_timeout"))
      d.ready_timeout_s = read_number(c, dm.get("ready_timeout"), "dds.ready_timeout");
    if (dm.has("step_timeout"))
      d.step_timeout_s = read_number(c, dm.get("step_timeout"), "dds.step_timeout");
    if (dm.has("lanes")) d.lanes = static_cast<int>(read_integer(c, dm.get("lanes"), "dds.lanes"));
    if (dm.has("observers"))
      d.observers =
          static_cast<int>(read_integer(c, dm.get("observers"), "dds.observers", 0, kMaxObservers));
    read_dds_ros2(c, dm, d);
  }
}

// The pacing: section.
// pacing.scheduling: {policy, priority, cpu, lock_memory} (core/fjr/core/scheduling.hpp).
void read_scheduling(const Ctx& c, const MapReader& pm, SchedulingSpec& sc) {
  MapReader sm(c, pm.get("scheduling"), "pacing.scheduling",
               {"policy", "priority", "cpu", "lock_memory"});
  if (sm.has("policy")) {
    const std::string v = read_string(c, sm.get("policy"), sm.key("policy"));
    check_choice(c, v, std::vector<std::string>{"other", "fifo", "rr"}, sm.key("policy"));
    sc.policy = v == "fifo" ? SchedPolicy::fifo : v == "rr" ? SchedPolicy::rr : SchedPolicy::other;
  }
  if (sm.has("priority"))
    sc.priority = static_cast<int>(
        read_integer(c, sm.get("priority"), sm.key("priority"), 0, kMaxRtPriority));
  if (sm.has("cpu")) {
    const YAML::Node& n = sm.get("cpu");
    if (n.IsScalar()) {
      sc.cpus = {static_cast<int>(read_integer(c, n, sm.key("cpu"), 0, kMaxCpuIndex))};
    } else if (n.IsSequence() && n.size() <= kMaxSchedCpus) {
      sc.cpus.clear();
      for (std::size_t i = 0; i < n.size(); ++i)
        sc.cpus.push_back(static_cast<int>(read_integer(c, n[i], sm.key("cpu"), 0, kMaxCpuIndex)));
    } else if (!n.IsNull()) {
      c.fail(sm.key("cpu"), "a list of at most 64 CPU indices", describe(n));
    }
  }
  if (sm.has("lock_memory"))
    sc.lock_memory = read_bool(c, sm.get("lock_memory"), sm.key("lock_memory"));
}

void read_pacing(const Ctx& c, const MapReader& m, EpisodeSpec& ep) {
  if (m.has("pacing")) {
    MapReader pm(
        c, m.get("pacing"), "pacing",
        {"mode", "rtf", "deadline", "on_miss", "watchdog", "safe_torque", "scheduling", "spin_us"});
    PacingSpec& p = ep.pacing;
    if (pm.has("mode")) {
      const std::string v = read_string(c, pm.get("mode"), "pacing.mode");
      check_choice(c, v, std::vector<std::string>{"lockstep", "realtime"}, "pacing.mode");
      p.mode = v == "realtime" ? PacingMode::realtime : PacingMode::lockstep;
    }
    if (pm.has("rtf")) p.rtf = read_number(c, pm.get("rtf"), "pacing.rtf");
    if (pm.has("deadline")) p.deadline_ns = read_time_ns(c, pm.get("deadline"), "pacing.deadline");
    if (pm.has("on_miss")) {
      const std::string v = read_string(c, pm.get("on_miss"), "pacing.on_miss");
      check_choice(c, v, std::vector<std::string>{"hold", "fail"}, "pacing.on_miss");
      p.on_miss = v == "fail" ? OnMiss::fail : OnMiss::hold;
    }
    if (pm.has("watchdog")) {
      p.watchdog_ns = read_time_ns(c, pm.get("watchdog"), "pacing.watchdog");
      if (p.watchdog_ns <= 0)
        c.fail("pacing.watchdog", "a positive time in seconds", describe(pm.get("watchdog")));
    }
    if (pm.has("safe_torque"))
      p.safe_torque = read_number(c, pm.get("safe_torque"), "pacing.safe_torque");
    if (pm.has("scheduling")) read_scheduling(c, pm, p.scheduling);
    if (pm.has("spin_us"))
      p.spin_ns = 1000 * read_integer(c, pm.get("spin_us"), "pacing.spin_us", 0, 100'000);
  }
}

// The optimizer: section, and the defaults of optimizer.h and optimizer.finish_h.
void read_optimizer(const Ctx& c, const MapReader& m, Scenario& s) {
  const std::string& where = c.where;
  bool optimizer_h_given = false, finish_h_given = false;
  if (m.has("optimizer")) {
    MapReader om(c, m.get("optimizer"), "optimizer",
                 {"algorithm", "gradient", "fd_step", "max_evals", "ftol_rel", "xtol_rel",
                  "restarts", "lower", "upper", "precondition", "finish", "finish_h",
                  "finish_nodes", "hold", "h", "nodes", "max_substep", "objective"});
    OptimizerConfig& o = s.optimizer;
    auto k = [&](const char* name) { return om.key(name); };
    if (om.has("algorithm")) o.algorithm = read_string(c, om.get("algorithm"), k("algorithm"));
    if (om.has("gradient")) o.gradient = read_string(c, om.get("gradient"), k("gradient"));
    if (om.has("fd_step")) o.fd_step = read_number(c, om.get("fd_step"), k("fd_step"));
    if (om.has("max_evals"))
      o.max_evals = static_cast<int>(read_integer(c, om.get("max_evals"), k("max_evals")));
    if (om.has("ftol_rel")) o.ftol_rel = read_number(c, om.get("ftol_rel"), k("ftol_rel"));
    if (om.has("xtol_rel")) o.xtol_rel = read_number(c, om.get("xtol_rel"), k("xtol_rel"));
    if (om.has("restarts"))
      o.restarts = static_cast<int>(read_integer(c, om.get("restarts"), k("restarts")));
    if (om.has("lower")) o.lower = read_vec4(c, om.get("lower"), k("lower"));
    if (om.has("upper")) o.upper = read_vec4(c, om.get("upper"), k("upper"));
    if (om.has("finish")) o.finish = read_string(c, om.get("finish"), k("finish"));
    if (om.has("precondition"))
      o.precondition = read_string(c, om.get("precondition"), k("precondition"));
    if (om.has("hold"))
      o.hold = parse_hold(read_string(c, om.get("hold"), k("hold")), where, k("hold"));
    if (om.has("h")) {
      const double h = read_number(c, om.get("h"), k("h"));
      if (!(std::isfinite(h) && h > 0 && h < 1e3))
        c.fail(k("h"), "a positive number of seconds", num(h));
      o.h_ns = std::llround(h * 1e9);
    }
    if (om.has("nodes")) o.nodes = static_cast<int>(read_integer(c, om.get("nodes"), k("nodes")));
    if (om.has("max_substep"))
      o.max_substep_s = read_number(c, om.get("max_substep"), k("max_substep"));
    if (om.has("finish_h")) {
      const double h = read_number(c, om.get("finish_h"), k("finish_h"));
      if (!(std::isfinite(h) && h > 0 && h < 1e3))
        c.fail(k("finish_h"), "a positive number of seconds", num(h));
      o.finish_h_ns = std::llround(h * 1e9);
    }
    if (om.has("finish_nodes"))
      o.finish_nodes = static_cast<int>(read_integer(c, om.get("finish_nodes"), k("finish_nodes")));
    if (om.has("objective")) o.objective = read_string(c, om.get("objective"), k("objective"));
    optimizer_h_given = om.has("h");
    finish_h_given = om.has("finish_h");
  }
  // The documented defaults of optimizer.h and optimizer.finish_h: the target step when the
  // episode can be re-gridded to it, else the largest multiple of h below it that can.
  if (!optimizer_h_given) s.optimizer.h_ns = fitting_step(s.episode, s.optimizer.h_ns);
  if (!finish_h_given) s.optimizer.finish_h_ns = fitting_step(s.episode, s.optimizer.finish_h_ns);
}

// The uncertainty: section.
void read_uncertainty(const Ctx& c, const MapReader& m, Scenario& s) {
  if (m.has("uncertainty")) {
    UncertaintySpec& u = s.uncertainty;
    u.enabled = true;
    MapReader um(c, m.get("uncertainty"), "uncertainty",
                 {"k", "Mgl", "Jm", "I", "samples", "seed", "holdout_seed", "holdout_samples",
                  "noise_seeds"});
    const auto spread = [&](const char* name, ParamSpread& p) {
      if (!um.has(name)) return;
      MapReader pm(c, um.get(name), um.key(name), {"rel", "dist"});
      if (pm.has("rel")) p.rel = read_number(c, pm.get("rel"), pm.key("rel"));
      if (pm.has("dist"))
        p.dist = static_cast<SpreadKind>(read_choice(c, pm.get("dist"), pm.key("dist"), kSpreads));
    };
    spread("k", u.k);
    spread("Mgl", u.Mgl);
    spread("Jm", u.Jm);
    spread("I", u.I);
    if (um.has("samples"))
      u.samples = static_cast<int>(read_integer(c, um.get("samples"), um.key("samples")));
    if (um.has("seed")) u.seed = read_seed(c, um.get("seed"), um.key("seed"));
    u.holdout_seed = um.has("holdout_seed")
                         ? read_seed(c, um.get("holdout_seed"), um.key("holdout_seed"))
                         : u.seed + 1;
    if (um.has("holdout_samples"))
      u.holdout_samples =
          static_cast<int>(read_integer(c, um.get("holdout_samples"), um.key("holdout_samples")));
    if (um.has("noise_seeds"))
      u.noise_seeds = read_bool(c, um.get("noise_seeds"), um.key("noise_seeds"));
  }
}

}  // namespace

// -------------------------------------------------------------------------------------------------

Scenario parse_scenario(const std::string& yaml_text, const std::string& where, Use use) {
  const Ctx c{where};
  YAML::Node root;
  try {
    // One document: YAML::Load would silently drop everything after a second `---` (and
    // reads a lone "," as an empty document).
    if (more_than_one_document(yaml_text))
      throw InputError(where, "(top level)", "one YAML document",
                       "a second document (after ---, or a stray ',' ']' or '}')");
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(one_line(where + ":" + std::to_string(e.mark.line + 1) + ":" +
                              std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(one_line(where + ": cannot parse YAML: " + e.msg));
  }

  Scenario s;
  s.path = where;
  EpisodeSpec& ep = s.episode;
  try {
    MapReader m(c, root, "", {"name",        "T",
                              "h",           "hold",
                              "nodes",       "max_substep",
                              "x0",          "plant",
                              "model",       "reference",
                              "cost",        "metrics",
                              "gains",       "members",
                              "seed",        "disturbances",
                              "continuous",  "dds",
                              "optimizer",   "trace_every",
                              "pacing",      "trace_max_bytes",
                              "uncertainty", "actuator",
                              "sensor"});

    // Without `name:`, the file's name, made safe text (validate() checks a given name).
    s.name = m.has("name") ? read_string(c, m.get("name"), "name")
                           : safe_text(std::filesystem::path(where).stem().string(), kMaxNameBytes);

    read_grid(c, m, ep);
    read_problem(c, m, ep);
    if (m.has("plant") && is_fmu_plant(m.get("plant")))
      s.plant_fmu = read_plant_fmu(c, m.get("plant"));
    read_members(c, m, ep);
    read_disturbances(c, m, ep);
    read_io_effects(c, m, ep.effects);
    read_continuous(c, m, s);
    read_dds(c, m, s);
    read_pacing(c, m, ep);
    read_optimizer(c, m, s);
    read_uncertainty(c, m, s);

    if (m.has("trace_every"))
      s.trace_every = static_cast<int>(read_integer(c, m.get("trace_every"), "trace_every"));
    if (m.has("trace_max_bytes"))
      s.trace_max_bytes = read_integer(c, m.get("trace_max_bytes"), "trace_max_bytes");
  } catch (const YAML::Exception& e) {
    // Should not happen (every node is type-checked first); keep the one-line contract.
    throw InputError(one_line(where + ": cannot read the scenario: " + e.msg));
  }

  validate(s, use);
  return s;
}

Scenario load_scenario(const std::string& path, Use use) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(one_line(path + ": cannot read the scenario file: no such file"));
  if (fs::is_directory(path, ec))
    throw InputError(one_line(path + ": cannot read the scenario file: it is a directory"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(one_line(path + ": cannot read the scenario file: cannot open it"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(one_line(path + ": cannot read the scenario file: read error"));
  return parse_scenario(text.str(), path, use);
}

Hold parse_hold(const std::string& text, const std::string& where, const std::string& key) {
  if (text == "zoh") return Hold::zoh;
  if (text == "affine") return Hold::affine;
  throw InputError(where, key, kHoldWords, "\"" + text + "\"");
}

}  // namespace fjr
