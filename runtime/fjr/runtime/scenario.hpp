#pragma once
// Scenario files (YAML, scenarios/*.yaml): an episode plus how to run it. Every error a user
// can make is an InputError whose message names the file, the key and what was expected; the
// command line turns it into one line on stderr and exit code 2.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "fjr/core/input_error.hpp"
#include "fjr/core/network_options.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/uncertainty.hpp"
#include "fjr/plant/cvode_solver.hpp"

namespace fjr {

// The longest wait a scenario may ask for (dds.ready_timeout, dds.step_timeout,
// pacing.watchdog): one day. The processes turn waits into int64 nanoseconds (a deadline on
// CLOCK_MONOTONIC, a std::chrono wait), which overflow at 292 years; 1e10 s made the plant's
// first-command wait negative.
inline constexpr double kMaxWaitS = 86400;
// The longest wall-clock time of a real-time episode, T / pacing.rtf (about 116 days).
inline constexpr double kMaxRealtimeWallS = 1e7;

// Settings of the distributed mode (lanes of processes over Fast DDS).
struct DdsConfig {
  int domain_id = 42;
  std::string profile;                // Fast DDS XML profile file; empty = built-in loopback-only
  std::string transport = "shm+udp";  // shm+udp | udp | shm
  // Fast DDS 2.9 data-sharing lost a reliable sample now and then on this machine (the lane
  // stalled until its timeout in about 1 of 8 episodes); off, no stall in 48. Opt in per scenario.
  bool data_sharing = false;
  double ready_timeout_s = 10.0;  // barrier before steps
  double step_timeout_s = 3.0;    // no progress for this long ends the episode (peer_lost)
  int lanes = 1;
  // DDS-Security directory made by `fjr security init` (absolute; a relative path in the file
  // is taken relative to the scenario file); empty: unsecured.
  std::string security;
  // Interfaces, peers, Discovery Server (`dds.network`); default loopback only.
  NetworkOptions network;
  // Roles (plant, reference, controller) that run elsewhere: the launchers start only the
  // others and attach to these (`dds.external`, `--external`).
  std::vector<std::string> external;
  // Foreign recorders the ready barrier waits for: each answers the spec with an Ack(ready) of
  // role ROLE_OBSERVER (docs/wire.md), so it gets every step from 0.
  int observers = 0;
  // Fault injection: > 0 runs every node over Fast DDS's lossy test transport (UDP only,
  // loopback), dropping this percentage of DATA messages (DdsOptions::drop_data_percent).
  // Not read from YAML; set by tests and benches.
  double drop_data_percent = 0;
  // ---- ROS 2 (docs/ros2.md): dds.ros2_mirror, dds.ros2 ----
  // Mirror every lock-step step of member 0 to ROS 2 topics (`--ros2-mirror`).
  bool ros2_mirror = false;
  struct Ros2 {
    std::string ns = "/fjr";    // dds.ros2.namespace: the topics' ROS 2 namespace
    std::optional<int> domain;  // dds.ros2.domain; unset: $ROS_DOMAIN_ID, else 0
    int subscribers = 0;  // dds.ros2.subscribers: the mirror waits for these (dds.ready_timeout)
  } ros2;
  // ---- end ROS 2 ----
};

// Settings of `fjr optimize`.
struct OptimizerConfig {
  std::string algorithm = "LD_LBFGS";  // NLopt name
  std::string gradient = "central";    // forward | central (finite differences)
  double fd_step = 1e-6;               // relative step
  int max_evals = 2000;
  double ftol_rel = 1e-12;
  double xtol_rel = 1e-10;
  int restarts = 8;
  std::optional<Gains> lower, upper;  // bounds on the gains
  // The episodes the optimiser runs: the sampled loop with this hold, step and node count (the
  // affine hold at 10 ms is within 1e-4 of the continuous J with ten times fewer round trips).
  // Without `optimizer.h` in the file, h is 10 ms when the episode can be re-gridded to it
  // (regrid_problem), else the largest multiple of the scenario's h below 10 ms that can.
  Hold hold = Hold::affine;
  std::int64_t h_ns = 10'000'000;
  int nodes = 6;
  // The plant's RK4 substep in the search's episodes is at most this, and never finer than the
  // scenario's max_substep: 1 ms cuts the search's substeps 3x (15 instead of 44 per 10 ms
  // step at 6 nodes) and moves its J by ~1e-9; the polish and every reported J use the
  // scenario's max_substep.
  double max_substep_s = 1e-3;
  // The finish: "polish" runs the local search once more from the best gains on the finer grid
  // finish_h / finish_nodes (same hold), so the answer is the optimum of a J closer to the
  // continuous one; "none" stops at the optimum of the grid h. finish_h defaults like h, from
  // 2 ms down.
  // What is minimised over the plants of `uncertainty:` (the controller keeps the nominal model):
  // nominal (the scenario's plant only) | mean | worst | cvar:ALPHA, the mean of the worst
  // ceil(ALPHA N) of the N sampled J (cvar:1 = mean).
  std::string objective = "nominal";
  std::string finish = "polish";
  // "hessian": the search runs in coordinates where the Hessian at the start (one stencil
  // batch) is the identity up to sign, which halves the episodes of L-BFGS here; "none": in
  // the scaled gains z_i = lambda_i / max(|lambda_i(0)|, 1). Without effect with lower/upper.
  std::string precondition = "hessian";
  std::int64_t finish_h_ns = 2'000'000;
  int finish_nodes = 4;
};

struct Scenario {
  std::string path;  // the file it came from (for messages)
  std::string name;
  EpisodeSpec episode;  // members, plant, model, reference, cost, disturbances, h, T, hold
  CvodeOptions continuous;
  DdsConfig dds;
  OptimizerConfig optimizer;
  int trace_every = 1;  // write every n-th step to the trace
  // Refuse (at validation) a run whose trace would be larger than this, estimated from the
  // number of rows (steps / trace_every + 1 per traced member) times kTraceRowBytes.
  std::int64_t trace_max_bytes = 1'000'000'000;
  UncertaintySpec uncertainty;  // `uncertainty:`: fjr run runs the gains on every sampled plant
};

// The size estimate of one trace.csv row: 12 doubles printed with "%.17g" (at most 24
// characters each, typically 20-23) and their separators.
inline constexpr std::int64_t kTraceRowBytes = 280;

// Which command a scenario is loaded for. Validation checks only the keys that command reads:
// `run` does not check the optimizer section; `all` (what `fjr validate` checks) checks both.
enum class Use { run, optimize, all };
// optimizer.objective parsed: kind nominal | mean | worst | cvar, alpha for cvar.
struct ObjectiveKind {
  enum Kind { nominal, mean, worst, cvar } kind = nominal;
  double alpha = 1.0;
};
std::optional<ObjectiveKind> objective_of(const std::string& text);
// The aggregate of the sampled J: mean, max, or the mean of the ceil(alpha N) largest (a sum in
// ascending order of the sorted values, so the bits do not depend on the input order for cvar
// and worst; mean sums in sample order).
double aggregate_J(const ObjectiveKind& k, const std::vector<double>& J);
// The scenario's episode with one member per sampled plant (seed `seed`, n plants): the gains
// and seed of member 0, the sampled plant as the member's truth, the nominal model.
EpisodeSpec sampled_episode(const Scenario& s, std::uint64_t seed, int n);

// Reads and validates a scenario file; throws InputError.
Scenario load_scenario(const std::string& path, Use use = Use::all);
// Parses YAML text (`where` names the source in messages); throws InputError.
Scenario parse_scenario(const std::string& yaml_text, const std::string& where, Use use = Use::all);

// Command-line overrides of scenario entries.
struct Overrides {
  std::optional<Gains> gains;          // --gains a,b,c,d (all members)
  std::optional<double> R;             // --R
  std::optional<double> h;             // --h [s]
  std::optional<Hold> hold;            // --hold zoh|affine
  std::optional<std::uint64_t> seed;   // --seed (member m gets seed + m)
  std::optional<int> nodes;            // --nodes
  std::optional<int> domain_id;        // --domain
  std::optional<int> lanes;            // --lanes
  std::optional<double> realtime_rtf;  // --realtime [RTF]: pacing.mode realtime at this rtf
  std::optional<int> trace_every;      // --trace-every
};
// Applies and re-validates; a bad value throws InputError naming the flag as the key.
void apply_overrides(Scenario& s, const Overrides& o, Use use = Use::all);
// Parses "a,b,c,d" for --gains; throws InputError("--gains", ...).
Gains parse_gains(const std::string& text);
Hold parse_hold(const std::string& text, const std::string& where, const std::string& key);
// Checks physical sanity: positive inertias and stiffness, h > 0, T a whole number of steps,
// finite gains, 1..64 members, nodes 1..8, noise holds a whole number of steps, the trace
// within trace_max_bytes, ...; the optimizer section only when `use` is optimize or all.
void validate(const Scenario& s, Use use = Use::all);
// rows * kTraceRowBytes for `traced_members` trace files, rows = steps / trace_every + 1.
std::int64_t estimated_trace_bytes(const Scenario& s, std::size_t traced_members);
// Throws InputError(where, key, ...) with the estimate and how to lower it (trace_every) when
// estimated_trace_bytes(s, traced_members) > s.trace_max_bytes.
void check_trace_size(const Scenario& s, std::size_t traced_members, const std::string& where,
                      const std::string& key);

// The scenario with every default and override filled in; load_scenario of it gives back the
// same Scenario (doubles printed with 17 significant digits).
std::string resolved_yaml(const Scenario& s);

// The first value that differs between two YAML documents (maps compared key by key, sequences
// element by element): its dotted key ("cost.R", "members[0].gains[1]") and both values, numbers
// in their shortest form; nothing when the documents are equal. Throws InputError(where_a, ...)
// when `a` is not YAML.
struct YamlDifference {
  std::string key, a, b;
};
std::optional<YamlDifference> first_yaml_difference(const std::string& a, const std::string& b,
                                                    const std::string& where_a);

}  // namespace fjr
