#include "fjr/lane/node_cli.hpp"

#include <unistd.h>

#include <iostream>

#include "fjr/config/parse.hpp"
#include "fjr/config/scenario.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/ros2_namespace.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/core/text.hpp"
#include "fjr/core/version.hpp"
#include "fjr/dds/network.hpp"
#include "fjr/dds/profile_check.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/ros2_plant.hpp"
#include "fjr/ros2/ros2.hpp"
#include "fjr/runtime/cli_help.hpp"
#include "fjr/runtime/network_flags.hpp"

namespace fjr {

namespace {
std::string join_names(const std::array<std::string, 4>& x) {
  return x[0] + "," + x[1] + "," + x[2] + "," + x[3];
}
}  // namespace

namespace {
// Options in no group are left out of --help: test hooks and what only launchers set.
const std::string kHiddenGroup;
}  // namespace

void add_dds_flags(CLI::App& app, DdsOptions& dds, bool with_security) {
  app.add_option("--domain", dds.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profile", dds.profile,
                 "Fast DDS XML profile FILE[#NAME] instead of the built-in loopback profile");
  app.add_option_function<std::string>(
         "--transport", [&dds](const std::string& v) { dds.transport = parse_transport(v); },
         names::join(names::kTransports, " | ") + " (built-in profile)")
      ->check(CLI::IsMember(names::strings(names::kTransports)));
  app.add_flag("--data-sharing,!--no-data-sharing", dds.data_sharing,
               "Fast DDS data-sharing on the local endpoints");
  app.add_flag_callback(
      "--reliable-loop", [&dds] { dds.loop = LoopReliability::reliable; },
      "per-step topics reliable instead of best effort with resends");
  if (with_security)
    app.add_option("--security", dds.security,
                   "DDS-Security DIR of `fjr security init`: authenticated, access-controlled, "
                   "encrypted (this node uses DIR/<role>/)");
  app.add_option("--drop-data-percent", dds.drop_data_percent,
                 "fault injection: lossy UDP test transport dropping P % of DATA")
      ->check(CLI::Range(0.0, 100.0))
      ->group(kHiddenGroup);
  // Network settings (dds/fjr/dds/network.hpp); the default is loopback only. The same
  // declaration as `fjr`'s; dds_flags_problem checks the values.
  declare_network_flags(app, dds.network);
}

std::string dds_flags_problem(const CLI::App& app, const DdsOptions& dds) {
  if (app.count("--transport") > 0 && !dds.profile.empty())
    return "--transport cannot be combined with --profile (the profile sets the transports)";
  if (!dds.profile.empty())
    if (const std::string p = profile_problem(dds.profile); !p.empty())
      return "--profile " + safe_text(dds.profile) + ": " + p;
  return network_options_problem(dds);
}

CLI::Validator guid_prefix_validator() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        return parse_prefix_hex(v) ? std::string() : "expected 24 hex digits, got '" + v + "'";
      },
      "GUIDPREFIX");
}

void add_scope_flag(CLI::App& app, std::string& scope) {
  app.add_option("--scope", scope,
                 "run scope: partitions fjr.lane.<lane>.<scope> (set by launchers)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            return valid_scope(v) ? std::string()
                                  : "expected 1-32 characters of [0-9a-zA-Z_-], got '" + v + "'";
          },
          "ID"))
      ->group(kHiddenGroup);
}

int parse_command_line(CLI::App& app, int argc, char** argv, const std::string& prog) {
  app.set_version_flag("--version", prog + " " + kVersion);
  show_defaults(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << prog << ": command line: " << e.what() << "\n";
    return exit_code::usage;
  }
  return -1;
}

std::vector<std::string> plant_fmu_flags(const PlantFmuSpec& f) {
  if (!f.enabled()) return {};
  return {"--plant-fmu", f.path, "--plant-fmu-input", f.u, "--plant-fmu-outputs", join_names(f.x)};
}

namespace {

void add_ros2_plant_flags(CLI::App& app, std::string& ns, std::string& scenario) {
  app.add_option("--ros2", ns,
                 "be a ROS 2 robot under namespace NS (default /fjr) instead of a lane: "
                 "JointState out, effort commands in, paced in wall-clock time")
      ->expected(0, 1);
  app.add_option("--scenario", scenario, "with --ros2: the scenario whose plant is run");
}

// fjr-plant --ros2: the scenario's plant as a ROS 2 robot (lane/fjr/lane/ros2_plant.hpp).
int ros2_plant_main(const CLI::App& app, const NodeOptions& node, std::string ns,
                    const std::string& scenario) {
  const char* prog = "fjr-plant";
  try {
    if (ns.empty()) ns = "/fjr";
    if (const std::string p = ros2::namespace_problem(ns); !p.empty())
      throw InputError("command line", "--ros2", "a ROS 2 namespace (" + p + ")", ns);
    if (scenario.empty())
      throw InputError("command line", "--scenario", "a scenario file with --ros2 (its plant)");
    if (app.count("--lane") > 0 || app.count("--owner") > 0)
      throw InputError("command line", "--ros2", "no --lane or --owner (a ROS 2 robot is no lane)");
    const Scenario s = load_scenario(scenario, Use::run);
    Ros2PlantOptions o;
    o.dds = node.dds;
    o.dds.domain_id = ros2::domain_id(s.dds.ros2.domain);
    o.ns = ns;
    install_stop_handlers();
    EpisodeSpec spec = s.episode;
    spec.pacing.scheduling = node.scheduling;
    spec.pacing.spin_ns = node.spin_ns;
    return run_ros2_plant(spec, o, std::cerr);
  } catch (const InputError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return exit_code::usage;
  } catch (const DdsError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return exit_code::usage;
  }
}

}  // namespace

int node_main(NodeRole role, int argc, char** argv) {
  const std::string prog = std::string("fjr-") + to_string(role);
  NodeOptions o;
  CLI::App app{prog + ": the " + to_string(role) + " of one lane as a DDS node", prog};
  app.add_option("--lane", o.lane, "lane id")->check(CLI::Range(0, 1'000'000));
  add_dds_flags(app, o.dds);
  app.add_flag("--verbose", o.verbose, "log episodes and matching on stderr");
  if (role == NodeRole::controller) {
    app.add_option("--test-delay-steps", o.test_delay_steps,
                   "test hook: steps K1,K2,... whose ControlCommand is sent late")
        ->delimiter(',')
        ->check(CLI::NonNegativeNumber)
        ->group(kHiddenGroup);
    app.add_option("--test-delay-us", o.test_delay_us, "test hook: how late, in microseconds")
        ->check(CLI::Range(0, 10'000'000))
        ->group(kHiddenGroup);
    app.add_option("--trace-history", o.trace_history_chunks,
                   "trace chunks (256 rows) kept for a recorder that joins late")
        ->check(CLI::Range(1, 1'000'000));
  }
  {  // real time: the paced threads (docs/realtime.md)
    app.add_option_function<std::string>(
           "--sched-policy",
           [&o](const std::string& v) {
             o.scheduling.policy = v == "fifo" ? SchedPolicy::fifo
                                   : v == "rr" ? SchedPolicy::rr
                                               : SchedPolicy::other;
           },
           "real time: policy of the paced thread(s): other | fifo | rr")
        ->check(CLI::IsMember({"other", "fifo", "rr"}));
    app.add_option("--sched-priority", o.scheduling.priority,
                   "real time: priority with --sched-policy fifo|rr, 1..99")
        ->check(CLI::Range(0, 99));
    app.add_option("--sched-cpu", o.scheduling.cpus,
                   "real time: CPU(s) the paced thread(s) run on (C1,C2,...)")
        ->delimiter(',')
        ->check(CLI::Range(0, kMaxCpuIndex));
    app.add_flag("--lock-memory", o.scheduling.lock_memory,
                 "real time: mlockall and pre-fault before the first step");
    if (role == NodeRole::plant)
      app.add_option_function<std::int64_t>(
             "--spin-us", [&o](std::int64_t v) { o.spin_ns = v * 1000; },
             "real time: sleep until S us before each step, then spin")
          ->check(CLI::Range(0, 100'000));
  }
  if (role == NodeRole::plant) {  // an FMU as the plant (docs/fmi.md)
    app.add_option("--plant-fmu", o.plant_fmu.path, "a co-simulation FMU is the plant")
        ->check(CLI::ExistingFile);
    app.add_option("--plant-fmu-input", o.plant_fmu.u, "the FMU's input for u (default u)");
    app.add_option_function<std::vector<std::string>>(
           "--plant-fmu-outputs",
           [&o](const std::vector<std::string>& v) {
             for (std::size_t i = 0; i < 4 && i < v.size(); ++i) o.plant_fmu.x[i] = v[i];
           },
           "the FMU's outputs for x1..x4 (default x1,x2,x3,x4)")
        ->delimiter(',')
        ->expected(4);
  }
  // fjr's plant as a ROS 2 robot (docs/ros2.md): --ros2 [NS] --scenario FILE
  std::string ros2_ns, scenario;
  if (role == NodeRole::plant) add_ros2_plant_flags(app, ros2_ns, scenario);
  add_scope_flag(app, o.scope);
  app.add_option(
         "--owner", o.owner,
         "obey only the participant with this GUID prefix (24 hex digits; set by launchers)")
      ->check(guid_prefix_validator())
      ->group(kHiddenGroup);
  if (const int code = parse_command_line(app, argc, argv, prog); code >= 0) return code;
  if (const std::string p = dds_flags_problem(app, o.dds); !p.empty()) {
    std::cerr << prog << ": command line: " << p << "\n";
    return exit_code::usage;
  }
  if (const std::string p = scheduling_problem(o.scheduling); !p.empty()) {
    std::cerr << prog << ": command line: --sched-" << p << "\n";
    return exit_code::usage;
  }
  if (role == NodeRole::plant && app.count("--ros2") > 0)
    return ros2_plant_main(app, o, ros2_ns, scenario);
  if (o.verbose || o.dds.network.any())
    std::cerr << prog << "[lane " << o.lane << "]: pid " << getpid() << " on host " << host_name()
              << ": " << describe_network(o.dds) << "\n";
  try {
    return run_node(role, o);
  } catch (const DdsError& e) {
    std::cerr << prog << ": " << e.what() << "\n";
    return exit_code::usage;
  } catch (const InputError& e) {  // a bad security file among them
    std::cerr << prog << ": " << e.what() << "\n";
    return exit_code::usage;
  } catch (const std::exception& e) {
    std::cerr << prog << ": internal error: " << e.what() << "\n";
    return exit_code::internal_error;
  }
}

}  // namespace fjr
