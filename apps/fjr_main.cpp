// fjr: the command line. `fjr run` runs one episode (distributed over DDS by default, or
// --in-process / --continuous), `fjr validate` prints a resolved scenario.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "fjr/config/objective.hpp"
#include "fjr/config/overrides.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/config/validate.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/ros2_namespace.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/core/version.hpp"
#include "fjr/fmi/fmu_plant.hpp"
#include "fjr/optimizer/optimize_job.hpp"
#include "fjr/runtime/cli_help.hpp"
#include "fjr/runtime/network_flags.hpp"
#include "fjr/runtime/output.hpp"
#include "fjr/runtime/robust.hpp"
#include "fjr/runtime/runners.hpp"
#include "fmu_command.hpp"
#include "paper_command.hpp"
#include "sweep_command.hpp"
#ifdef FJR_WITH_DDS
#include "fjr/apps/security_init.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/profile_check.hpp"
#include "fjr/dds/security.hpp"
#include "fjr/lane/ros2_robot.hpp"
#include "fjr/launch/children.hpp"
#include "fjr/launch/launcher.hpp"
#include "fjr/launch/optimize_launcher.hpp"
#include "fjr/ros2/mcap.hpp"
#include "fjr/ros2/ros2.hpp"
#endif

namespace fs = std::filesystem;
using namespace fjr;

namespace {

// The DDS flags of `fjr run`, `fjr optimize` and `fjr profile`, over the scenario's dds section.
struct DdsFlags {
  std::optional<std::string> profile, transport;
  std::vector<std::string> external;
  NetworkFlags network;
};

void add_dds_flags(CLI::App* app, DdsFlags& f, bool with_external) {
  app->add_option("--profile", f.profile,
                  "Fast DDS XML profile FILE[#NAME] instead of the built-in settings");
  app->add_option("--transport", f.transport,
                  names::join(names::kTransports, " | ") + " (built-in settings only)");
  add_network_flags(app, f.network);
  if (with_external)
    app->add_option("--external", f.external,
                    "roles that run elsewhere (plant, reference, controller): attach to them")
        ->delimiter(',');
}

// Applies the flags; a flag that the profile makes meaningless is an error (exit code 2).
void apply_dds_flags(Scenario& s, const DdsFlags& f, Use use) {
  if (f.profile) {
    std::error_code ec;
    const std::string& p = *f.profile;
    const auto hash = p.rfind('#');
    const std::string file = p.substr(0, hash);
    s.dds.profile = file.empty() ? p
                                 : fs::absolute(file, ec).lexically_normal().string() +
                                       (hash == std::string::npos ? "" : p.substr(hash));
    if (!fs::is_regular_file(file, ec))
      throw InputError("command line", "--profile", "an existing Fast DDS XML profile file", p);
#ifdef FJR_WITH_DDS
    if (const std::string why = profile_problem(s.dds.profile); !why.empty())
      throw InputError("command line", "--profile",
                       "a Fast DDS XML profile file that Fast DDS loads", p + ": " + why);
#endif
  }
  const bool profile = !s.dds.profile.empty();
  if (f.transport && profile)
    throw InputError(
        "command line", "--transport",
        "no --transport with a profile (the profile " + s.dds.profile + " sets the transports)",
        *f.transport);
  if (f.network.given() && profile)
    throw InputError(
        "command line", "--interface/--peer/--discovery-server/--no-multicast",
        "no network flags with a profile (the profile " + s.dds.profile + " sets them)");
  if (f.transport) {
    if (!names::contains(names::kTransports, *f.transport))
      throw InputError("command line", "--transport", names::join(names::kTransports, ", ", " or "),
                       *f.transport);
    s.dds.transport = *f.transport;
  }
  apply_network_flags(f.network, s.dds.network);
  if (!f.external.empty()) s.dds.external = f.external;
  for (const auto& r : s.dds.external)
    if (!names::contains(names::kLaneRoles, r))
      throw InputError("command line", "--external",
                       "roles among " + names::join(names::kLaneRoles), r);
  validate(s, use);
}

struct RunArgs {
  std::string scenario, out = default_out("run");
  bool continuous = false, in_process = false, no_plot = false, trace_all = false;
  std::string gains, hold;
  std::optional<double> R, h;
  std::optional<std::string> seed;  // text: CLI11 would wrap "-1" and saturate overflows silently
  std::optional<int> nodes, domain;
  std::optional<int> trace_every;
  bool realtime = false;  // --realtime: pacing.mode realtime
  double rtf = 1.0;       // --rtf: its real-time factor
  std::string lanes;      // --lanes: refused with a pointer to `fjr optimize`
  DdsFlags dds;
  // ROS 2 (docs/ros2.md): --ros2-mirror (dds.ros2_mirror), --record FILE.mcap
  bool ros2_mirror = false;
  std::string record;
  std::optional<std::string> ros2_robot;  // --ros2-robot [NS]: drive a ROS 2 robot
  // ---- issue 24: pacing.scheduling / pacing.spin_us from the command line (docs/realtime.md)
  std::optional<std::string> sched_policy;
  std::optional<int> sched_priority, spin_us;
  std::vector<int> sched_cpu;
  bool lock_memory = false;
};

// The scheduling flags over the scenario's pacing.scheduling, re-validated.
void apply_sched_flags(Scenario& s, const RunArgs& a) {
  PacingSpec& p = s.episode.pacing;
  if (a.sched_policy) {
    const std::string& v = *a.sched_policy;
    if (v != "other" && v != "fifo" && v != "rr")
      throw InputError("command line", "--sched-policy", "other, fifo or rr", "\"" + v + "\"");
    p.scheduling.policy = v == "fifo" ? SchedPolicy::fifo
                          : v == "rr" ? SchedPolicy::rr
                                      : SchedPolicy::other;
    if (!a.sched_priority && v == "other") p.scheduling.priority = 0;
  }
  if (a.sched_priority) p.scheduling.priority = *a.sched_priority;
  if (!a.sched_cpu.empty()) p.scheduling.cpus = a.sched_cpu;
  if (a.lock_memory) p.scheduling.lock_memory = true;
  if (a.spin_us) p.spin_ns = std::int64_t{*a.spin_us} * 1000;
  if (const std::string e = scheduling_problem(p.scheduling); !e.empty())
    throw InputError("command line: --sched-" + e);
  if (a.spin_us && (*a.spin_us < 0 || p.spin_ns >= p.period_ns(s.episode.h_ns)))
    throw InputError("command line", "--spin-us", "0 or more us, less than the step h / rtf",
                     std::to_string(*a.spin_us));
}

// --seed: a decimal integer 0..2^64-1, all of the text.
std::uint64_t parse_seed_flag(const std::string& text) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw InputError("command line", "--seed", "a non-negative integer below 2^64",
                     "\"" + text + "\"");
  return v;
}

Overrides overrides_of(const RunArgs& a) {
  Overrides o;
  if (!a.gains.empty()) o.gains = parse_gains(a.gains);
  if (!a.hold.empty()) o.hold = parse_hold(a.hold, "command line", "--hold");
  o.R = a.R;
  o.h = a.h;
  if (a.seed) o.seed = parse_seed_flag(*a.seed);
  o.nodes = a.nodes;
  o.domain_id = a.domain;
  if (a.realtime) {
    if (!(std::isfinite(a.rtf) && a.rtf > 0 && a.rtf <= 1000))
      throw InputError("command line", "--rtf", "a real-time factor in (0, 1000]",
                       std::to_string(a.rtf));
    if (a.continuous)
      throw InputError("command line", "--realtime", "a sampled mode (not with --continuous)");
    o.realtime_rtf = a.rtf;
  }
  o.trace_every = a.trace_every;
  return o;
}

// ---- ROS 2 (docs/ros2.md): --ros2-robot [NS] ----
// What `fjr run --ros2-robot` cannot do, as input errors; the hold becomes zoh (a ROS 2
// effort command is one value per step, held by the robot).
// The robot's namespace: --ros2-robot NS, else (the flag alone, or dds.ros2_robot: true)
// dds.ros2.namespace (default /fjr); nullopt when neither asks for a robot here.
std::optional<std::string> ros2_robot_ns(const Scenario& s, const RunArgs& a) {
  if (a.ros2_robot) return a.ros2_robot->empty() ? s.dds.ros2.ns : *a.ros2_robot;
  // The key is the scenario's distributed run: --in-process and --continuous run it in process
  // (as they leave every dds: key aside), so the same file gives the comparison run.
  if (s.dds.ros2_robot && !a.in_process && !a.continuous) return s.dds.ros2.ns;
  return std::nullopt;
}

void check_ros2_robot(Scenario& s, const RunArgs& a, const std::string& ns) {
  // The flag, or the scenario's key, is named in every refusal.
  const std::string where = a.ros2_robot ? "command line" : s.path;
  const std::string key = a.ros2_robot ? "--ros2-robot" : "dds.ros2_robot";
  if (const std::string p = ros2::namespace_problem(ns); !p.empty())
    throw InputError(where, key, "a ROS 2 namespace (" + p + ")", ns);
  if (a.continuous || a.in_process || s.dds.ros2_mirror || !a.record.empty())
    throw InputError(where, key,
                     "no --continuous, --in-process, --ros2-mirror or --record with it (the "
                     "robot is the plant; its topics are ROS 2 topics already)");
  if (s.episode.members.size() != 1 || s.uncertainty.enabled || a.trace_all)
    throw InputError(where, key, "a scenario with one member and no uncertainty (one robot)");
  if (!s.dds.security.empty())
    throw InputError(where, key, "no dds.security (ROS 2 topics are plain)");
  if (s.episode.hold != Hold::zoh)
    std::cerr << "fjr: --ros2-robot: hold zoh (the robot holds one effort value per step)\n";
  s.episode.hold = Hold::zoh;
}

#ifdef FJR_WITH_DDS
Ros2RobotOptions ros2_robot_options(const Scenario& s, const std::string& ns) {
  Ros2RobotOptions o;
  o.dds = dds_options_of(s);
  o.dds.domain_id = ros2::domain_id(s.dds.ros2.domain);
  o.ns = ns.empty() ? "/fjr" : ns;
  return o;
}
#endif

int cmd_run(const RunArgs& a) {
  // `fjr run` runs its episode (all members) on one lane; lanes are for `fjr optimize`.
  if (!a.lanes.empty())
    throw InputError("command line", "--lanes",
                     "no --lanes with `fjr run`, which runs its episode on one lane (--lanes N "
                     "is a flag of `fjr optimize`)",
                     a.lanes);
  Scenario s = load_scenario(a.scenario, Use::run);
  apply_overrides(s, overrides_of(a), Use::run);
  apply_sched_flags(s, a);
  if (a.trace_all) check_trace_size(s, s.episode.members.size(), "command line", "--trace-all");
  apply_dds_flags(s, a.dds, Use::run);
  // ---- ROS 2 (docs/ros2.md) ----
  if (a.ros2_mirror) {
    if (!s.dds.security.empty())
      throw InputError("command line", "--ros2-mirror",
                       "no ROS 2 mirror with dds.security (the mirror is unsecured)");
    s.dds.ros2_mirror = true;
  }
  if (s.dds.ros2_mirror && (a.continuous || a.in_process))
    throw InputError(a.ros2_mirror ? "command line" : s.path,
                     a.ros2_mirror ? "--ros2-mirror" : "dds.ros2_mirror",
                     "the distributed mode (the mirror is of the lanes' run; --record writes an "
                     "MCAP file in every mode)");
  const std::optional<std::string> robot_ns = ros2_robot_ns(s, a);
  if (robot_ns) check_ros2_robot(s, a, *robot_ns);
  // ---- end ROS 2 ----
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec || !fs::is_directory(a.out))
    throw InputError("command line", "--out", "a directory that can be created", a.out);

  // A scenario with `uncertainty:` runs its gains on every sampled plant (one member each, the
  // nominal model in the controller); the resolved scenario keeps the one member it had.
  const Scenario given = s;
  if (s.uncertainty.enabled)
    s.episode = sampled_episode(s, s.uncertainty.seed, s.uncertainty.samples);
  const std::size_t B = s.episode.members.size();
  std::vector<std::uint32_t> traced{0};
  if (a.trace_all)
    for (std::uint32_t m = 1; m < B; ++m) traced.push_back(m);
  std::map<std::uint32_t, std::unique_ptr<TraceCsvWriter>> writers;
  for (auto m : traced)
    writers[m] = std::make_unique<TraceCsvWriter>(
        (fs::path(a.out) / (m == 0 ? "trace.csv" : "trace_member_" + std::to_string(m) + ".csv"))
            .string());

    // ---- ROS 2: --record FILE.mcap, member 0's rows as they reach trace.csv ----
#ifdef FJR_WITH_DDS
  std::unique_ptr<ros2::McapEpisodeRecorder> recorder;
  if (!a.record.empty()) {
    try {
      recorder =
          std::make_unique<ros2::McapEpisodeRecorder>(a.record, s.dds.ros2.ns, s.episode.h_ns);
    } catch (const std::runtime_error& e) {
      throw InputError("command line", "--record", "a file that can be created", e.what());
    }
  }
#else
  if (!a.record.empty())
    throw InputError("command line", "--record", "an fjr built with Fast DDS (FJR_WITH_DDS)");
#endif
  // ---- end ROS 2 ----
  const TraceSink sink = [&](std::uint32_t m, const TraceRow& r) {
    writers.at(m)->write(r);
#ifdef FJR_WITH_DDS
    if (recorder && m == 0) recorder->add(r);
#endif
  };

  // plant: {fmu: ...}: the FMU is loaded and its variables checked before anything runs (exit 2).
  PlantFactory plant_factory;
  if (s.plant_fmu.enabled()) {
    if (a.continuous)
      throw InputError("command line", "--continuous",
                       "a sampled mode with plant: {fmu: ...} (CVODE integrates eq. (1) only)");
    plant_factory = fmi::fmu_plant_factory(s.plant_fmu);
  }
  std::string mode;
  EpisodeOutcome out;
  // SIGINT/SIGTERM end the run with a summary (status timeout, exit 128 + the signal), in
  // every mode.
  install_stop_handlers();
  std::optional<nlohmann::json> transport;
  if (a.continuous) {
    mode = "continuous";
    out = run_continuous(s.episode, s.continuous, sink, traced, s.trace_every);
  } else if (a.in_process) {
    mode = "in-process";
    out = run_in_process(s.episode, sink, traced, s.trace_every, {}, plant_factory);
#ifdef FJR_WITH_DDS
  } else if (robot_ns) {  // ROS 2 (docs/ros2.md): member 0 against a ROS 2 robot
    mode = "ros2-robot";
    out =
        run_ros2_robot(s.episode, ros2_robot_options(s, *robot_ns), sink, s.trace_every, std::cerr);
#endif
  } else {
    mode = "distributed";
#ifdef FJR_WITH_DDS
    LaunchStats stats;
    out = run_distributed(s, sink, traced, s.trace_every, std::cerr, {}, &stats);
    transport = nlohmann::json{{"lanes", nlohmann::json::array({stats.transport})}};
#else
    throw InputError("command line", "mode",
                     "--in-process or --continuous (this fjr was built without Fast DDS)");
#endif
  }
  for (auto& [m, w] : writers) w->close();

  SummaryInfo info;
  info.mode = mode;
  info.h_s = s.episode.h();
  info.steps = s.episode.steps;
  info.hold = s.episode.hold;
  info.status = overall_status(out.members);
  info.wall_s = out.wall_s;
  info.scenario = s.name;
  info.specs = s.episode.members;
  info.results = out.members;
  if (mode == "ros2-robot")
    info.about =
        "member 0 driven against a ROS 2 robot (zoh hold at h_s, the robot's clock); J, the tube "
        "times and max |e| from the measured JointState samples by the trapezoid rule";
  if (out.timing && !a.continuous) {
    info.timing = out.timing;
    write_latency_csv((fs::path(a.out) / "latency.csv").string(), *out.timing);
  }
  // A sampled run is an approximation of the paper's continuous-time loop: say by how much
  // (when the scenario has a continuous mode: not with modelled effects or an FMU plant).
  std::vector<double> J_cont;
  if (!a.continuous && has_continuous_mode(s)) {
    const EpisodeOutcome c = run_continuous(s.episode, s.continuous);
    nlohmann::json jc = nlohmann::json::array(), rd = nlohmann::json::array();
    for (std::size_t m = 0; m < B; ++m) {
      const double jcm = c.members[m].status == Status::ok ? c.members[m].J : NAN;
      const double js = out.members[m].status == Status::ok ? out.members[m].J : NAN;
      J_cont.push_back(jcm);
      jc.push_back(std::isfinite(jcm) ? nlohmann::json(jcm) : nlohmann::json(nullptr));
      rd.push_back(std::isfinite(jcm) && std::isfinite(js) && jcm != 0
                       ? nlohmann::json((js - jcm) / std::abs(jcm))
                       : nlohmann::json(nullptr));
    }
    info.continuous_reference = nlohmann::json{
        {"about", "the same scenario with the law inside CVODE (fjr run --continuous)"},
        {"J", jc},
        {"J_rel_diff", rd}};
  }
  info.transport = transport;
  if (s.uncertainty.enabled) {
    nlohmann::json u = sample_stats_json(out.members);
    u["seed"] = s.uncertainty.seed;
    info.uncertainty = u;
  }
  write_text_file((fs::path(a.out) / "scenario.resolved.yaml").string(), resolved_yaml(given));

  std::cout << "fjr run " << s.name << " (" << mode << ", ";
  if (a.continuous)
    std::cout << "CVODE BDF rtol " << s.continuous.rtol << ", output every " << s.episode.h() * 1e3
              << " ms";
  else
    std::cout << "h = " << s.episode.h() * 1e3 << " ms, " << hold_word(s.episode.hold);
  std::cout << ", B = " << B << "): " << to_string(info.status) << " in " << out.wall_s << " s\n";
  print_summary_table(std::cout, info.specs, info.results);
  for (std::size_t m = 0; m < J_cont.size() && m < 8; ++m) {
    const double js = out.members[m].J;
    if (out.members[m].status != Status::ok || !std::isfinite(J_cont[m])) continue;
    char line[160];
    std::snprintf(line, sizeof line,
                  "member %zu: continuous J = %.10g; this %s run is %+.2e relative to it\n", m,
                  J_cont[m], mode.c_str(), (js - J_cont[m]) / std::abs(J_cont[m]));
    std::cout << line;
  }
  if (J_cont.size() > 8) std::cout << "(continuous J of every member: summary.json)\n";
  if (info.timing) {
    const TimingSummary& t = *info.timing;
    char line[320];
    std::snprintf(
        line, sizeof line,
        "real time: rtf %.3g requested, %.4g achieved; latency median %.1f us, p99 "
        "%.1f us, p99.9 %.1f us, max %.1f us; %llu of %lld deadlines (%.0f us) "
        "missed%s\n",
        t.rtf_requested, t.rtf_achieved, static_cast<double>(t.latency_median_ns) * 1e-3,
        static_cast<double>(t.latency_p99_ns) * 1e-3, static_cast<double>(t.latency_p999_ns) * 1e-3,
        static_cast<double>(t.latency_max_ns) * 1e-3, static_cast<unsigned long long>(t.misses),
        static_cast<long long>(t.steps), static_cast<double>(t.deadline_ns) * 1e-3,
        t.lockstep_identical() ? "" : " (the result is not lock-step-identical)");
    std::cout << line;
  }
  if (s.uncertainty.enabled)
    print_sample_stats(std::cout,
                       "over the " + std::to_string(B) + " sampled plants (uncertainty.seed " +
                           std::to_string(s.uncertainty.seed) + ")",
                       out.members);
  const bool plotted = plot_and_record(a.out, !a.no_plot, info);
#ifdef FJR_WITH_DDS
  if (recorder) {  // ROS 2: the summary as the recording's metadata
    recorder->finish(
        {{"summary.json",
          summary_json(info).dump(2, ' ', false, nlohmann::json::error_handler_t::replace)},
         {"scenario", s.name}});
    std::cout << "wrote " << a.record << " (MCAP, " << recorder->messages() << " messages, "
              << recorder->bytes() << " bytes)\n";
  }
#endif
  std::cout << "wrote " << a.out << "/summary.json, scenario.resolved.yaml, trace.csv"
            << (info.timing ? ", latency.csv" : "")
            << (plotted ? ", states.png, errors.png, input.png" : "")
            << (plotted && info.timing ? ", latency.png" : "") << "\n";
  if (stop_requested()) return exit_code::interrupted_by(stop_signal());
  return exit_code::of(info.status);
}

struct OptArgs {
  std::string scenario, out = default_out("optimize"), resume, algorithm, gains;
  bool in_process = false, no_plot = false, split = false;
  int max_members = 0;
  std::optional<int> lanes, max_evals, domain;
  std::optional<double> R;
  DdsFlags dds;
};

int cmd_optimize(const OptArgs& a) {
  Scenario s = load_scenario(a.scenario, Use::optimize);
  refuse_realtime_pacing(s);  // before any lane or file
  Overrides o;
  if (!a.gains.empty()) o.gains = parse_gains(a.gains);
  o.R = a.R;
  o.lanes = a.lanes;
  o.domain_id = a.domain;
  apply_overrides(s, o, Use::optimize);
  apply_dds_flags(s, a.dds, Use::optimize);
  if (!a.algorithm.empty()) {
    s.optimizer.algorithm = a.algorithm;
    try {
      validate(s, Use::optimize);
    } catch (const InputError&) {
      throw InputError("command line", "--algorithm",
                       "one of " + names::join(names::kAlgorithmNames), a.algorithm);
    }
  }
  if (a.max_evals) {
    if (*a.max_evals < 1)
      throw InputError("command line", "--max-evals", "a positive integer",
                       std::to_string(*a.max_evals));
    s.optimizer.max_evals = *a.max_evals;
  }
  OptimizeJob job;
  job.dir = a.resume.empty() ? a.out : a.resume;
  job.resume = !a.resume.empty();
  job.plots = !a.no_plot;
  job.progress_tty = isatty(STDERR_FILENO) != 0;
  // --resume DIR is checked before any lane or thread starts (exit 2 naming the differing key).
  if (job.resume) check_resume_dir(s, job.dir);
  // plant: {fmu: ...}: tuned in process against the FMU (loaded and checked first, exit 2).
  if (s.plant_fmu.enabled()) {
    if (!a.in_process)
      throw InputError("command line", "--in-process",
                       "--in-process with plant: {fmu: ...} (fjr optimize tunes against an FMU "
                       "plant in this process; over DDS the lanes' plant is built in)");
    job.plant_factory = fmi::fmu_plant_factory(s.plant_fmu);
  }
  if (a.in_process) {
    // --lanes N: N in-process lanes (threads); one with an FMU plant.
    InProcessEvaluator ev(s.dds.lanes, job.plant_factory);
    const int code = run_optimize_job(s, ev, job, std::cerr);
    return stop_requested() ? exit_code::interrupted_by(stop_signal()) : code;
  }
#ifdef FJR_WITH_DDS
  OptimizeLaunchOptions lo;
  lo.split = a.split;
  lo.max_members = a.max_members;
  return run_optimize_distributed(s, job, std::cerr, lo);
#else
  throw InputError("command line", "mode", "--in-process (this fjr was built without Fast DDS)");
#endif
}

#ifdef FJR_WITH_DDS
struct ProfileArgs {
  std::string scenario, out;
  std::optional<int> domain, lanes;
  DdsFlags dds;
};

// `fjr profile`: the Fast DDS XML equivalent to the built-in participant settings.
int cmd_profile(const ProfileArgs& a) {
  Scenario s;
  if (!a.scenario.empty()) s = load_scenario(a.scenario);
  Overrides o;
  o.domain_id = a.domain;
  o.lanes = a.lanes;
  apply_overrides(s, o);
  apply_dds_flags(s, a.dds, Use::all);
  if (!s.dds.profile.empty())
    throw InputError(a.scenario.empty() ? "command line" : a.scenario, "dds.profile",
                     "the built-in settings (a profile is what this command writes)",
                     s.dds.profile);
  DdsOptions d = dds_options_of(s);
  if (a.lanes && d.network.any() && d.network.max_participants_per_host == 0)
    d.network.max_participants_per_host =
        std::max(kDefaultParticipantsPerHost, participants_for_lanes(s.dds.lanes));
  const std::string xml = profile_xml(d, "fjr");
  std::cerr << "fjr profile: " << describe_network(d) << "\n";
  if (a.out.empty()) {
    std::cout << xml;
  } else {
    std::ofstream f(a.out, std::ios::trunc);
    f << xml;
    if (!f.flush()) throw InputError("command line", "--out", "a writable file", a.out);
    std::cerr << "fjr profile: wrote " << a.out
              << " (use it with FASTRTPS_DEFAULT_PROFILES_FILE=" << a.out << ")\n";
  }
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjr: design and tune flexible-joint robot controllers by co-simulation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion));
  RunArgs ra;
  auto* run = app.add_subcommand("run", "run one episode of a scenario");
  run->add_option("scenario", ra.scenario, "scenario YAML file")->required();
  run->add_option("--out", ra.out, "output directory");
  auto* c = run->add_flag("--continuous", ra.continuous, "the law inside CVODE (no sampling)");
  auto* ip = run->add_flag("--in-process", ra.in_process, "the sampled loop in one process");
  c->excludes(ip);
  run->add_option("--gains", ra.gains, "l1,l2,l3,l4 for every member");
  run->add_option("--R", ra.R, "input weight R");
  run->add_option("--h", ra.h, "communication step [s]");
  run->add_option("--hold", ra.hold, "zoh | affine");
  run->add_option("--seed", ra.seed, "noise seed (member m gets seed + m)")->type_name("UINT64");
  run->add_option("--nodes", ra.nodes, "Gauss-Legendre nodes per step (1..8)");
  run->add_option("--domain", ra.domain, "DDS domain id");
  run->add_option("--trace-every", ra.trace_every, "write every n-th step to the trace");
  run->add_flag("--trace-all", ra.trace_all, "also write trace_member_<m>.csv for members m > 0");
  run->add_flag("--no-plot", ra.no_plot, "do not write PNG plots");
  auto* rt = run->add_flag("--realtime", ra.realtime,
                           "pace the loop in real time (pacing.mode realtime) at --rtf");
  run->add_option("--rtf", ra.rtf,
                  "real-time factor of --realtime: simulated seconds per wall-clock second")
      ->needs(rt);
  run->add_option("--lanes", ra.lanes)->group("");  // hidden: only to refuse it in one line
  // ---- issue 24: real-time scheduling (pacing.scheduling, pacing.spin_us)
  run->add_option("--sched-policy", ra.sched_policy,
                  "real time: policy of the paced threads: other | fifo | rr");
  run->add_option("--sched-priority", ra.sched_priority,
                  "real time: its priority (fifo, rr: 1..99)");
  run->add_option("--sched-cpu", ra.sched_cpu, "real time: CPU(s) of the paced threads")
      ->delimiter(',');
  run->add_flag("--lock-memory", ra.lock_memory, "real time: mlockall and pre-fault");
  run->add_option("--spin-us", ra.spin_us, "real time: spin this long before each step");
  add_dds_flags(run, ra.dds, true);
  // ROS 2 (docs/ros2.md)
  run->add_flag("--ros2-mirror", ra.ros2_mirror,
                "publish every step of member 0 on ROS 2 topics (dds.ros2_mirror)");
  run->add_option("--record", ra.record, "also write the episode as an MCAP file (ROS 2)");
  run->add_option("--ros2-robot", ra.ros2_robot,
                  "drive a ROS 2 robot under namespace NS (default /fjr) in real time: "
                  "JointState in, effort commands out")
      ->expected(0, 1);

  OptArgs oa;
  auto* optc = app.add_subcommand("optimize", "tune the gains by minimising J (NLopt)");
  optc->add_option("scenario", oa.scenario, "scenario YAML file")->required();
  optc->add_option("--out", oa.out, "output directory");
  optc->add_flag("--in-process", oa.in_process, "episodes in this process, without DDS");
  optc->add_option("--lanes", oa.lanes, "number of lanes (plant+reference+controller trios)");
  optc->add_option("--algorithm", oa.algorithm, "NLopt algorithm, e.g. LD_LBFGS, LN_BOBYQA");
  optc->add_option("--max-evals", oa.max_evals, "objective evaluations at most");
  optc->add_option("--gains", oa.gains, "starting gains l1,l2,l3,l4");
  optc->add_option("--R", oa.R, "input weight R");
  optc->add_option("--domain", oa.domain, "DDS domain id");
  optc->add_option("--resume", oa.resume, "continue the interrupted run in this directory");
  optc->add_flag("--no-plot", oa.no_plot, "do not write PNG plots");
  optc->add_flag("--split", oa.split, "spread one ensemble's members over several idle lanes");
  optc->add_option("--max-members", oa.max_members,
                   "at most N members per episode (1: B = 1, for benchmarks)")
      ->check(CLI::Range(0, 64));
  add_dds_flags(optc, oa.dds, true);

#ifdef FJR_WITH_DDS
  ProfileArgs pfa;
  auto* prof = app.add_subcommand(
      "profile", "write the Fast DDS XML profile equivalent to the built-in DDS settings");
  prof->add_option("scenario", pfa.scenario, "scenario YAML file (its dds section)");
  prof->add_option("--out", pfa.out, "write to this file (none: standard output)");
  prof->add_option("--domain", pfa.domain, "DDS domain id");
  prof->add_option("--lanes", pfa.lanes, "lanes per host (sizes the initial peers)");
  add_dds_flags(prof, pfa.dds, false);

  DiscoveryServerOptions dso;
  auto* dsc = app.add_subcommand("discovery-server",
                                 "run a Fast DDS Discovery Server until SIGINT/SIGTERM");
  dsc->add_option("--listen", dso.listen, "IP:PORT to listen on, e.g. 10.77.0.1:11811")->required();
  dsc->add_option("--domain", dso.domain_id, "DDS domain id");
  dsc->add_option("--id", dso.server_id, "server id 0..255 (GUID prefix; clients use 0)");
#endif

  PaperArgs pa;
  auto* paper = add_paper_command(app, pa);
  FmuArgs fa;
  const auto [fmu_export, fmu_run] = add_fmu_command(app, fa);
  SweepArgs swa;
  auto* sweep = add_sweep_command(app, swa);
#ifdef FJR_WITH_DDS
  SecurityInitOptions sec;
  std::string sec_roles;
  auto* secc = app.add_subcommand("security", "DDS-Security files for secured lanes");
  secc->require_subcommand(1);
  auto* sec_init = secc->add_subcommand(
      "init", "create the CAs, every role's certificate, key and permissions, the governance");
  sec_init->add_option("DIR", sec.dir, "directory to create or complete")->required();
  sec_init->add_option("--roles", sec_roles,
                       "comma-separated roles (default: plant,reference,controller,optimizer,"
                       "launcher)");
  sec_init->add_option("--lanes", sec.lanes, "grant lanes 0..N-1 only (default: any lane)");
  sec_init->add_option("--days", sec.days, "validity of certificates and grants");
  sec_init->add_flag("--force", sec.force, "replace existing keys and everything signed with them");
#endif

  std::string vpath, vfor;
  auto* val = app.add_subcommand("validate", "check a scenario and print it resolved");
  val->add_option("scenario", vpath, "scenario YAML file")->required();
  val->add_option("--for", vfor, "run | optimize: check only the keys that command reads")
      ->check(CLI::IsMember({"run", "optimize"}));

  show_defaults(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    if (app.get_subcommands().empty()) {  // no or an unknown subcommand: say which exist
      std::string names;
      for (const CLI::App* sub : app.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      std::cerr << "fjr: command line: expected a subcommand (" << names << ")"
                << (argc > 1 ? std::string(", got '") + argv[1] + "'" : std::string())
                << "; see fjr --help\n";
      return exit_code::usage;
    }
    std::cerr << "fjr: command line: " << e.what() << "\n";
    return exit_code::usage;
  }
  try {
    if (*run) return cmd_run(ra);
    if (*optc) return cmd_optimize(oa);
    if (*paper) return cmd_paper(pa);
    if (*fmu_export) return cmd_fmu_export(fa);
    if (*fmu_run) return cmd_fmu_run(fa);
    if (*sweep) return cmd_sweep(swa);
#ifdef FJR_WITH_DDS
    if (*sec_init) {
      if (!sec_roles.empty()) {
        sec.roles.clear();
        std::stringstream rs(sec_roles);
        for (std::string r; std::getline(rs, r, ',');) sec.roles.push_back(r);
      }
      security_init(sec, std::cout);
      return 0;
    }
    if (*prof) return cmd_profile(pfa);
    if (*dsc) return run_discovery_server(dso, std::cerr);
#endif
    if (*val) {
      const Use use = vfor == "run" ? Use::run : vfor == "optimize" ? Use::optimize : Use::all;
      const Scenario s = load_scenario(vpath, use);
#ifdef FJR_WITH_DDS
      (void)dds_options_of(s);  // what the launchers check before they start anything
#endif
      std::cout << resolved_yaml(s);
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "fjr: " << e.what() << "\n";
    return exit_code::usage;
  } catch (const std::exception& e) {
    std::cerr << "fjr: internal error: " << e.what() << "\n";
    return exit_code::internal_error;
  }
  return 0;
}
