#include "fjr/lane/ros2_robot.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "fjr/controller/controller_role.hpp"
#include "fjr/core/pacing.hpp"
#include "fjr/core/scheduling.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/reference/reference.hpp"
#include "fjr/ros2/ros2.hpp"

namespace fjr {

MeasuredCost::MeasuredCost(const EpisodeSpec& spec)
    : Q_(spec.Q), acc_(spec.R, spec.tube_radius, static_cast<double>(spec.settle_ns) * 1e-9) {}

void MeasuredCost::add(double t, const Vec4& e, double u, double uss) {
  const double eQe = cost_sample(Q_, e, u, uss).eQe;
  if (have_) {
    const double w = (t - t_) / 2;  // trapezoid over [t_a, t_b]; u_a held across it
    const CostSample a{eQe_, cost_sample(Q_, e, u_, prev_uss_).du2};
    const CostSample b{eQe, cost_sample(Q_, e, u_, uss).du2};
    acc_.add_integral(w, a);
    acc_.add_integral(w, b);
  } else {
    acc_.set_u0(u);
  }
  acc_.observe(t, e);
  have_ = true;
  t_ = t;
  eQe_ = eQe;
  u_ = u;
  prev_uss_ = uss;
}

namespace {

// The latest JointState of the robot, handed from the reader's callback to the loop.
class LatestJointState {
 public:
  struct Sample {
    Vec4 x{};
    std::int64_t stamp_ns = 0, arrival_ns = 0;
    std::uint64_t seq = 0;  // 1, 2, ... per usable message
  };
  void on_message(const ros2::JointState& m) {
    const std::int64_t now = monotonic_now_ns();
    std::string why;
    const auto x = ros2::flexible_joint_state(m, &why);
    std::lock_guard<std::mutex> g(mu_);
    if (!x) {
      ++unusable_;
      last_problem_ = why;
      return;
    }
    s_ = Sample{*x, ros2::ns_of(m.header().stamp()), now, s_.seq + 1};
    cv_.notify_all();
  }
  // The first sample newer than `seq`, waiting until `until_ns` (CLOCK_MONOTONIC).
  std::optional<Sample> wait_newer(std::uint64_t seq, std::int64_t until_ns) {
    std::unique_lock<std::mutex> lk(mu_);
    const std::chrono::steady_clock::time_point tp{std::chrono::nanoseconds(until_ns)};
    cv_.wait_until(lk, tp, [&] { return s_.seq > seq || stop_requested(); });
    if (s_.seq > seq) return s_;
    return std::nullopt;
  }
  std::uint64_t unusable() const {
    std::lock_guard<std::mutex> g(mu_);
    return unusable_;
  }
  std::string last_problem() const {
    std::lock_guard<std::mutex> g(mu_);
    return last_problem_;
  }

 private:
  mutable std::mutex mu_;
  std::condition_variable cv_;
  Sample s_;
  std::uint64_t unusable_ = 0;
  std::string last_problem_;
};

// The participant, the robot's two topics and fjr's own two.
struct RobotLink {
  Participant p;
  LatestJointState latest;
  // The receive thread's scheduling (pacing.scheduling, once per thread, as the lanes' nodes
  // do: Fast DDS 2.9 has no thread settings); its first refusal, for the log.
  SchedulingSpec sched;
  std::mutex sched_mu;
  std::string sched_warning;
  Reader<ros2::JointStateType> states;
  Writer<ros2::Float64MultiArrayType> commands;
  Writer<ros2::JointStateType> reference;
  Writer<ros2::Float64MultiArrayType> errors;
  std::string state_topic;

  RobotLink(const Ros2RobotOptions& o, const SchedulingSpec& s)
      : p(o.dds, "fjr-ros2-controller", true),
        sched(s),
        // best effort, keep last 5: matches a robot's reliable writer and a best-effort one
        states(p, ros2::dds_topic(o.ns, ros2::kJointStates).c_str(), "",
               ros2::sensor_data_reader_qos(),
               [this](const ros2::JointState& m, const dds::SampleInfo&) {
                 if (sched.requested() && !sched_paced_only()) {
                   std::string w;
                   if (apply_scheduling_once_per_thread(sched, &w) && !w.empty()) {
                     std::lock_guard<std::mutex> g(sched_mu);
                     if (sched_warning.empty()) sched_warning = w;
                   }
                 }
                 latest.on_message(m);
               }),
        commands(p, ros2::dds_topic(o.ns, ros2::kCommands).c_str(), "", ros2::default_writer_qos()),
        reference(p, ros2::dds_topic(o.ns, ros2::kReference).c_str(), "",
                  ros2::default_writer_qos()),
        errors(p, ros2::dds_topic(o.ns, ros2::kErrors).c_str(), "", ros2::default_writer_qos()),
        state_topic(ros2::dds_topic(o.ns, ros2::kJointStates)) {
    p.enable();
  }
  void command(double u) {
    TraceRow r;
    r.u = u;
    auto m = ros2::command_of(r);
    commands.write(m);
  }
};

// Step of a stamp: round((stamp - stamp0) / h), for stamp >= stamp0; -1 before it.
std::int64_t step_of(std::int64_t stamp, std::int64_t stamp0, std::int64_t h_ns) {
  const std::int64_t d = stamp - stamp0;
  return d < 0 ? -1 : (d + h_ns / 2) / h_ns;
}

EpisodeOutcome ended(Status s, const std::string& reason, DeadlineMonitor& mon, std::int64_t steps,
                     std::int64_t wall_ns) {
  EpisodeOutcome out = failed_outcome(1, s, reason);
  out.timing = mon.finish(steps, wall_ns);
  out.wall_s = static_cast<double>(wall_ns) * 1e-9;
  return out;
}

// The answer to the JointState of step k: the law at its measured state, the command, fjr's
// own two topics, the cost, the timing and the trace row.
class RobotStepper {
 public:
  RobotStepper(const EpisodeSpec& spec, RobotLink& link, DeadlineMonitor& mon)
      : spec_(spec),
        link_(link),
        mon_(mon),
        reference_(spec),
        controller_(spec),
        cost_(spec),
        nu_(Nu::of(spec.model_of(0))),
        grid_(spec.h_ns, spec.nodes) {
    ps_.members.resize(1);
  }
  // False when the run is over (step N answered, or the law failed).
  bool answer(std::int64_t k, const LatestJointState::Sample& s, const TraceSink& sink, int every) {
    const std::int64_t N = spec_.steps;
    ps_.step = k;
    ps_.members[0].x = ps_.members[0].y = s.x;
    const ReferenceData ref = reference_.sample(k);
    const CommandData& cmd = controller_.on_state(ps_, ref);
    const double u = cmd.members[0].u;
    link_.command(k == N ? spec_.pacing.safe_torque : u);  // after the last step: safe torque
    const std::int64_t lat = monotonic_now_ns() - s.arrival_ns;
    if (k == 0) {
      mon_.on_start(lat);
    } else {
      mon_.on_time(k, lat);
      if (lat > spec_.pacing.deadline_ns) mon_.on_miss(k);
    }
    const Vec4 e = controller_.errors()[0];
    const double uss = u_ss(nu_, ref.at_step);
    cost_.add(grid_.t(k), e, u, uss);
    const TraceRow row{k, grid_.t(k), s.x, ref.at_step[0], e, u, uss};
    auto rm = ros2::reference_of(row, k * spec_.h_ns);
    auto em = ros2::errors_of(row);
    link_.reference.write(rm);
    link_.errors.write(em);
    if (sink && k % std::max(every, 1) == 0) sink(0, row);
    return k < N && cmd.members[0].status == Status::ok;
  }
  MemberResult result() const { return cost_.result(); }

 private:
  const EpisodeSpec& spec_;
  RobotLink& link_;
  DeadlineMonitor& mon_;
  ReferenceRole reference_;
  ControllerRole controller_;
  MeasuredCost cost_;
  Nu nu_;
  TimeGrid grid_;
  PlantStateData ps_;
};

}  // namespace

EpisodeOutcome run_ros2_robot(const EpisodeSpec& spec_in, const Ros2RobotOptions& o,
                              const TraceSink& sink, int trace_every, std::ostream& log) {
  const auto wall0 = std::chrono::steady_clock::now();
  EpisodeSpec spec = spec_in;
  spec.members.resize(1);
  spec.pacing.mode = PacingMode::realtime;  // paced by the robot's clock
  const std::int64_t N = spec.steps, h = spec.h_ns;
  const double safe = spec.pacing.safe_torque;
  const std::int64_t watchdog = spec.pacing.watchdog_or_default(h);
  // The law's thread (this one) and the receive thread get pacing.scheduling (realtime.md).
  const ScopedScheduling sched(spec.pacing.scheduling);
  if (!sched.report().warning.empty())
    log << "fjr: ROS 2 robot: scheduling of the control thread: " << sched.report().warning << "\n";
  RobotLink link(o, spec.pacing.scheduling);
  log << "fjr: ROS 2 robot: waiting for sensor_msgs/JointState on " << link.state_topic
      << " (ROS 2 domain " << o.dds.domain_id << ")\n";
  DeadlineMonitor mon(spec.pacing, h, N);
  auto s = link.latest.wait_newer(0, monotonic_now_ns() + o.start_timeout_ns);
  if (!s) {
    const std::string why =
        stop_requested()
            ? "interrupted before the first JointState"
            : "no JointState on " + link.state_topic + " within " +
                  std::to_string(o.start_timeout_ns / 1'000'000'000) + " s" +
                  (link.latest.unusable() ? " (unusable: " + link.latest.last_problem() + ")" : "");
    return ended(stop_requested() ? Status::timeout : Status::peer_lost, why, mon, 0, 0);
  }
  const std::int64_t stamp0 = s->stamp_ns, t0 = s->arrival_ns;
  RobotStepper stepper(spec, link, mon);
  std::int64_t last = -1, ignored = 0;
  for (;;) {
    const std::int64_t k = std::min(step_of(s->stamp_ns, stamp0, h), N);
    if (k <= last) {
      ++ignored;  // a stamp of a step already answered (or before the first)
    } else {
      for (std::int64_t j = last + 1; j < k; ++j) mon.on_miss(j);  // never came: the robot held
      const bool more = stepper.answer(k, *s, sink, trace_every);
      last = k;
      if (!more) break;
    }
    const std::uint64_t seq = s->seq;
    s = link.latest.wait_newer(seq, monotonic_now_ns() + watchdog);
    if (!s) {
      link.command(safe);
      const std::int64_t wall = monotonic_now_ns() - t0;
      if (stop_requested())
        return ended(Status::timeout,
                     "interrupted by signal " + std::to_string(stop_signal()) + " at step " +
                         std::to_string(last),
                     mon, last, wall);
      mon.on_watchdog(last + 1, safe);
      return ended(Status::peer_lost,
                   "watchdog: no JointState on " + link.state_topic + " for " +
                       std::to_string(watchdog / 1000) + " us after step " + std::to_string(last) +
                       "; safe torque " + std::to_string(safe) + " N m published",
                   mon, last, wall);
    }
  }
  if (ignored > 0)
    log << "fjr: ROS 2 robot: " << ignored << " JointState(s) of a step already answered\n";
  EpisodeOutcome out;
  MemberResult r = stepper.result();
  if (last < N) r.fail(Status::diverged, "control law not finite at step " + std::to_string(last));
  out.members = {r};
  out.timing = mon.finish(last, monotonic_now_ns() - t0);
  out.timing->scheduling = sched.report();
  {
    std::lock_guard<std::mutex> g(link.sched_mu);
    if (!link.sched_warning.empty())
      log << "fjr: ROS 2 robot: scheduling of the receive thread: " << link.sched_warning << "\n";
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace fjr
