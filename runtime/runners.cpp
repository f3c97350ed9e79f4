#include "fjr/runtime/runners.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <set>

#include "fjr/controller/controller_role.hpp"
#include "fjr/core/command_hold.hpp"
#include "fjr/core/input_error.hpp"
#include "fjr/core/pacing.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/reference/reference.hpp"
#include "fjr/runtime/episode_observer.hpp"

namespace fjr {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

EpisodeOutcome failed_outcome(std::size_t B, Status status, const std::string& reason) {
  EpisodeOutcome o;
  o.members.assign(B, MemberResult::never_ran(status, reason));
  return o;
}

namespace {

// One sampled step: ControlCommand(k) from PlantState(k) and ReferenceSample(k), observed.
using ObservedStep = std::function<const CommandData&(const PlantStateData&, std::int64_t k)>;

bool is_hold_step(const std::vector<std::int64_t>& hold_steps, std::int64_t k) {
  return std::binary_search(hold_steps.begin(), hold_steps.end(), k);
}

// The real-time loop in one process: the plant side is run_realtime_loop; "waiting" for
// ControlCommand(k) runs the controller, so a command is late only when the law takes longer
// than the deadline (or at the test hook's hold steps).
EpisodeOutcome run_paced_in_process(const EpisodeSpec& spec, const ObservedStep& step,
                                    PlantStepper& plant, EpisodeObserver& observer,
                                    const std::vector<std::int64_t>& hold_steps,
                                    std::chrono::steady_clock::time_point t0) {
  const PlantStateData* state = &plant.initial();
  CommandData fresh;
  CommandHold hold;
  RealTimeHooks hooks;
  hooks.send_state = [&](std::int64_t k) {
    if (k == spec.steps) step(*state, k);  // closes J
  };
  hooks.wait_command = [&](std::int64_t k, std::int64_t,
                           const std::function<void(std::int64_t, std::int64_t)>&) {
    fresh = step(*state, k);
    return monotonic_now_ns();
  };
  hooks.apply = [&](std::int64_t, Applied a) {
    state = &plant.advance(hold.choose(a, &fresh, spec.members.size(), spec.pacing.safe_torque));
  };
  hooks.stopped = [] { return stop_requested(); };
  hooks.forced_holds = hold_steps;
  // The caller's thread paces: the requested scheduling while it does, put back afterwards.
  const ScopedScheduling sched(spec.pacing.scheduling);
  if (!sched.report().warning.empty())
    std::cerr << "fjr: scheduling of the paced thread: " << sched.report().warning << "\n";
  LoopResult r = run_realtime_loop(spec.pacing, spec.h_ns, spec.steps, hooks);
  r.timing.scheduling = sched.report();
  EpisodeOutcome out;
  if (r.end == LoopEnd::done) {
    out.members = observer.results();
  } else if (r.end == LoopEnd::stopped) {
    out = failed_outcome(spec.members.size(), Status::timeout,
                         "interrupted by signal " + std::to_string(stop_signal()) + " at step " +
                             std::to_string(r.step));
  } else {
    out = failed_outcome(spec.members.size(), Status::deadline_missed, r.reason);
  }
  out.timing = r.timing;
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace

EpisodeOutcome run_in_process(const EpisodeSpec& spec, const TraceSink& sink,
                              const std::vector<std::uint32_t>& trace_members, int trace_every,
                              const std::vector<std::int64_t>& hold_steps,
                              const PlantFactory& plant_factory) {
  const auto t0 = std::chrono::steady_clock::now();
  ReferenceRole reference(spec);
  const std::unique_ptr<PlantStepper> plant_ptr = make_plant(plant_factory, spec);
  PlantStepper& plant = *plant_ptr;
  ControllerRole controller(spec);
  EpisodeObserver observer(spec);
  if (sink) observer.set_trace(sink, trace_members, trace_every);
  const ObservedStep step = [&](const PlantStateData& state, std::int64_t k) -> const CommandData& {
    const ReferenceData ref = reference.sample(k);
    const CommandData& cmd = controller.on_state(state, ref);
    observer.on_step(state, ref, cmd, controller.errors());
    return cmd;
  };
  if (spec.pacing.mode == PacingMode::realtime)
    return run_paced_in_process(spec, step, plant, observer, hold_steps, t0);
  // The lock-step loop: PlantState(k) + ReferenceSample(k) -> ControlCommand(k) -> PlantState(k+1)
  const PlantStateData* state = &plant.initial();
  CommandHold hold;
  for (std::int64_t k = 0;; ++k) {
    if (stop_requested()) {  // SIGINT/SIGTERM (when the caller installed the stop handlers)
      EpisodeOutcome out = failed_outcome(spec.members.size(), Status::timeout,
                                          "interrupted by signal " + std::to_string(stop_signal()) +
                                              " at step " + std::to_string(k));
      out.wall_s = seconds_since(t0);
      return out;
    }
    const CommandData& cmd = step(*state, k);
    if (controller.done()) break;
    if (hold_steps.empty()) {
      state = &plant.advance(cmd);
    } else {  // test hook: the previous command again at the hold steps
      const bool h = k > 0 && is_hold_step(hold_steps, k);
      state = &plant.advance(
          hold.choose(h ? Applied::previous : Applied::fresh, &cmd, spec.members.size(), 0.0));
    }
  }
  EpisodeOutcome out;
  out.members = observer.results();
  out.wall_s = seconds_since(t0);
  return out;
}

namespace {

// Times [ns] at which the torque disturbances jump: noise interval boundaries, the step-torque
// time, and T itself (the last entry), in increasing order.
std::vector<std::int64_t> disturbance_breaks_ns(const EpisodeSpec& spec) {
  std::set<std::int64_t> b;
  const std::int64_t T = spec.steps * spec.h_ns;
  for (const NoiseSpec* n : {&spec.disturbances.motor, &spec.disturbances.link})
    if (n->sigma > 0.0 && n->hold_ns > 0)
      for (std::int64_t t = n->hold_ns; t < T; t += n->hold_ns) b.insert(t);
  if (spec.disturbances.step.enabled && spec.disturbances.step.start_ns > 0 &&
      spec.disturbances.step.start_ns < T)
    b.insert(spec.disturbances.step.start_ns);
  b.insert(T);
  return {b.begin(), b.end()};
}

// Member m of the continuous mode into `obs`: the instants t_k and, at T, the integrals.
void run_continuous_member(const EpisodeSpec& spec, std::size_t m, const CvodeOptions& opt,
                           const Trajectory& traj, EpisodeObserver& obs, long& integrator_steps) {
  const PlantModel truth(spec.plant_of(m));
  const Nu model = Nu::of(spec.model_of(m));
  const Gains l = spec.members[m].gains;
  const DisturbanceModel dist(spec.disturbances, spec.members[m].seed);  // as PlantRole
  const TimeGrid grid(spec.h_ns, spec.nodes);
  ExtraTorque w = dist.torque_at(0);
  // y = (x1..x4, J_e, int (u-u_ss)^2):  x' = eq. (1) with u = law (7) at (t, x),
  // J_e' = e^T Q e,  (int du2)' = (u - u_ss)^2.
  auto rhs = [&](double t, const double* y, double* dy) {
    const RefPoint d = traj.eval(t);
    const Vec4 x{y[0], y[1], y[2], y[3]};
    const auto L = law(model, l, x, d);
    const Vec4 dx = plant_rhs(truth, x, L.u, w);
    const CostSample c = cost_sample(spec.Q, {L.e1, L.e2, L.e3, L.e4}, L.u, u_ss(model, d));
    for (int i = 0; i < 4; ++i) dy[i] = dx[static_cast<std::size_t>(i)];
    dy[4] = c.eQe;
    dy[5] = c.du2;
  };
  std::vector<double> y0{spec.x0[0], spec.x0[1], spec.x0[2], spec.x0[3], 0.0, 0.0};
  CvodeSolver solver(6, rhs, 0.0, y0, opt);

  auto observe = [&](std::int64_t k, const std::vector<double>& y) {
    const RefPoint d = traj.eval(grid.t(k));
    const Vec4 x{y[0], y[1], y[2], y[3]};
    const auto L = law(model, l, x, d);
    obs.at_instant(m, k, x, d, {L.e1, L.e2, L.e3, L.e4}, L.u);
  };
  observe(0, y0);

  const auto breaks = disturbance_breaks_ns(spec);
  std::size_t bi = 0;
  for (std::int64_t k = 1; k <= spec.steps; ++k) {
    if (stop_requested()) {
      obs.fail(m, Status::timeout,
               "interrupted by signal " + std::to_string(stop_signal()) + " at step " +
                   std::to_string(k),
               -1);
      return;
    }
    const std::int64_t tk_ns = k * spec.h_ns;
    while (breaks[bi] < tk_ns) ++bi;  // the next jump at or after t_k
    const bool ok = solver.advance(grid.t(k), static_cast<double>(breaks[bi]) * 1e-9);
    const auto& y = solver.y();
    if (!ok || diverged(Vec4{y[0], y[1], y[2], y[3]})) {
      obs.fail(m, Status::diverged,
               ok ? "state diverged at t = " + std::to_string(grid.t(k)) + " s" : solver.failure(),
               k);
      integrator_steps += solver.steps();
      return;
    }
    observe(k, y);
    if (breaks[bi] == tk_ns && k < spec.steps) {  // a disturbance jumps here: restart CVODE
      w = dist.torque_at(tk_ns);
      solver.restart();
    }
  }
  obs.add_integrals(m, solver.y()[4], solver.y()[5]);
  integrator_steps += solver.steps();
}

}  // namespace

EpisodeOutcome run_continuous(const EpisodeSpec& spec, const CvodeOptions& opt,
                              const TraceSink& sink,
                              const std::vector<std::uint32_t>& trace_members, int trace_every) {
  // The modelled effects are sampled-data effects of the plant's steps (core/fjr/core/effects.hpp).
  if (spec.effects.any())
    throw InputError(
        "--continuous: the law inside CVODE has no sampled steps for the modelled "
        "delay, loss, actuator and sensor effects (disturbances.delay, jitter, "
        "command_loss, actuator:, sensor:); run it sampled (--in-process or over DDS)");
  const auto t0 = std::chrono::steady_clock::now();
  const auto traj = make_trajectory(spec.reference);
  EpisodeObserver observer(spec);
  if (sink) observer.set_trace(sink, trace_members, trace_every);
  EpisodeOutcome out;
  for (std::size_t m = 0; m < spec.members.size(); ++m)
    run_continuous_member(spec, m, opt, *traj, observer, out.integrator_steps);
  out.members = observer.results();
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace fjr
