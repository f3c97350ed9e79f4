#pragma once
// The scenario aggregate (scenarios/*.yaml): an episode plus how to run it, plain structs with
// their defaults. Reading one is fjr/config/parse.hpp, checking it fjr/config/validate.hpp;
// every error a user can make is an InputError whose message names the file, the key and what
// was expected; the command line turns it into one line on stderr and exit code 2.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fjr/core/input_error.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/network_options.hpp"
#include "fjr/core/plant_fmu.hpp"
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
// The most foreign recorders a lane waits for (dds.observers): the parser refuses more, and a
// node caps the count an EpisodeSpec asks for (lane/node.cpp) at this.
inline constexpr int kMaxObservers = 16;

// Settings of the distributed mode (lanes of processes over Fast DDS).
struct DdsConfig {
  int domain_id = 42;
  std::string profile;  // Fast DDS XML profile file; empty = built-in loopback-only
  std::string transport{names::kDefaultTransport};  // names::kTransports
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
  // Drive a ROS 2 robot under dds.ros2.namespace (`--ros2-robot`): fjr run's member 0 against it.
  bool ros2_robot = false;
  struct Ros2 {
    std::string ns = "/fjr";    // dds.ros2.namespace: the topics' ROS 2 namespace
    std::optional<int> domain;  // dds.ros2.domain; unset: $ROS_DOMAIN_ID, else 0
    int subscribers = 0;  // dds.ros2.subscribers: the mirror waits for these (dds.ready_timeout)
  } ros2;
  // ---- end ROS 2 ----
};

// Settings of `fjr optimize`.
struct OptimizerConfig {
  std::string algorithm{names::kDefaultAlgorithm};  // NLopt name (names::kAlgorithms)
  std::string gradient = "central";                 // forward | central (finite differences)
  double fd_step = 1e-6;                            // relative step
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
  EpisodeSpec episode;     // members, plant, model, reference, cost, disturbances, h, T, hold
  PlantFmuSpec plant_fmu;  // `plant: {fmu: ...}`: an FMU is the plant (episode.plant unused)
  CvodeOptions continuous;
  DdsConfig dds;
  OptimizerConfig optimizer;
  int trace_every = 1;  // write every n-th step to the trace
  // Refuse (at validation) a run whose trace would be larger than this, estimated from the
  // number of rows (steps / trace_every + 1 per traced member) times kTraceRowBytes.
  std::int64_t trace_max_bytes = 1'000'000'000;
  UncertaintySpec uncertainty;  // `uncertainty:`: fjr run runs the gains on every sampled plant
};

// Whether the law inside CVODE (run_continuous) can run the scenario: not with modelled effects,
// which exist only in the sampled loop (docs/studies.md), nor with an FMU plant, whose equations
// CVODE does not have (docs/fmi.md). Without it a continuous J is not computed (null).
inline bool has_continuous_mode(const Scenario& s) {
  return !s.episode.effects.any() && !s.plant_fmu.enabled();
}

// The size estimate of one trace.csv row: 12 doubles printed with "%.17g" (at most 24
// characters each, typically 20-23) and their separators.
inline constexpr std::int64_t kTraceRowBytes = 280;

// Which command a scenario is loaded for. Validation checks only the keys that command reads:
// `run` does not check the optimizer section; `all` (what `fjr validate` checks) checks both.
enum class Use { run, optimize, all };

}  // namespace fjr
