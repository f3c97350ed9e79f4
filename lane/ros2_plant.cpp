#include "fjr/lane/ros2_plant.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <thread>

#include "fjr/core/exit_codes.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/lane/realtime_plant.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/ros2/ros2.hpp"

namespace fjr {

namespace {

// The ROS 2 side of the plant: JointState out, effort commands in.
struct PlantLink {
  Participant p;
  Writer<ros2::JointStateType> states;
  std::atomic<std::int64_t> sent{-1};  // the step of the last JointState
  std::atomic<std::uint64_t> commands{0}, unusable{0};
  RealTimePlant* rt = nullptr;
  Reader<ros2::Float64MultiArrayType> cmd;

  PlantLink(const Ros2PlantOptions& o, RealTimePlant* plant)
      : p(o.dds, "fjr-plant-ros2", true),
        states(p, ros2::dds_topic(o.ns, ros2::kJointStates).c_str(), "",
               ros2::default_writer_qos()),
        rt(plant),
        // best effort, keep last 5: matches a controller's reliable writer and a best-effort one
        cmd(p, ros2::dds_topic(o.ns, ros2::kCommands).c_str(), "", ros2::sensor_data_reader_qos(),
            [this](const ros2::Float64MultiArray& m, const dds::SampleInfo&) { on_command(m); }) {
    p.enable();
  }
  void on_command(const ros2::Float64MultiArray& m) {
    const std::int64_t now = monotonic_now_ns();
    const auto off = m.layout().data_offset();
    if (m.data().size() <= off || !std::isfinite(m.data()[off])) {
      ++unusable;
      return;
    }
    ++commands;
    CommandData c;
    c.step = sent.load();
    c.members.assign(1, MemberCommand{});
    c.members[0].u = m.data()[off];
    rt->on_command(c.step, c, now);  // the answer to the last JointState
  }
  // Both topics matched, at most until `until_ns`.
  bool wait_matched(std::int64_t until_ns) const {
    while (monotonic_now_ns() < until_ns && !stop_requested()) {
      if (states.matched() > 0 && cmd.matched() > 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
};

std::string report(const LoopResult& r, std::uint64_t commands) {
  const TimingSummary& t = r.timing;
  char line[400];
  std::snprintf(
      line, sizeof line,
      "%lld steps, %llu commands, %llu missed deadlines (%.0f us), %llu held; latency "
      "median %.1f us, p99 %.1f us, max %.1f us; rtf %.4g",
      static_cast<long long>(t.steps), static_cast<unsigned long long>(commands),
      static_cast<unsigned long long>(t.misses), static_cast<double>(t.deadline_ns) * 1e-3,
      static_cast<unsigned long long>(t.held_steps),
      static_cast<double>(t.latency_median_ns) * 1e-3, static_cast<double>(t.latency_p99_ns) * 1e-3,
      static_cast<double>(t.latency_max_ns) * 1e-3, t.rtf_achieved);
  return line;
}

}  // namespace

int run_ros2_plant(const EpisodeSpec& spec_in, const Ros2PlantOptions& o, std::ostream& log) {
  EpisodeSpec spec = spec_in;
  spec.members.resize(1);
  spec.hold = Hold::zoh;  // a ROS 2 effort command is one value per step
  spec.pacing.mode = PacingMode::realtime;
  PlantRole plant(spec);
  const PlantStateData* state = &plant.initial();
  RealTimePlant rt;
  PlantLink link(o, &rt);
  const std::string topic = ros2::dds_topic(o.ns, ros2::kJointStates);
  log << "fjr-plant: ROS 2 robot: " << topic << " out, " << ros2::dds_topic(o.ns, ros2::kCommands)
      << " in, on ROS 2 domain " << o.dds.domain_id << "; h = " << spec.h() * 1e3 << " ms, "
      << spec.steps << " steps\n";
  if (!link.wait_matched(monotonic_now_ns() + o.start_timeout_ns)) {
    if (stop_requested()) return exit_code::interrupted_by(stop_signal());
    log << "fjr-plant: ROS 2 robot: peer_lost: no controller matched " << topic << " and the "
        << "commands within " << o.start_timeout_ns / 1'000'000'000 << " s\n";
    return exit_code::peer_lost;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the match both ways
  double applied = std::nan("");
  std::mutex done_mu;
  std::optional<LoopResult> result;
  RealTimePlant::Io io;
  io.send_state = [&](std::int64_t k) {
    link.sent.store(k);
    TraceRow r;
    r.x = state->members[0].y;  // the measured state
    r.u = applied;
    auto m = ros2::joint_state_of(r, k * spec.h_ns);
    link.states.write(m);
  };
  io.advance = [&](const CommandData& c) {
    applied = c.members.empty() ? applied : c.members[0].u;
    state = &plant.advance(c);
  };
  io.finished = [&](const LoopResult& r) {
    std::lock_guard<std::mutex> g(done_mu);
    result = r;
  };
  rt.start(spec, std::move(io), o.start_timeout_ns);
  while (rt.running() && !stop_requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  rt.stop();
  if (stop_requested()) return exit_code::interrupted_by(stop_signal());
  std::lock_guard<std::mutex> g(done_mu);
  if (!result) return exit_code::internal_error;
  const std::string what = report(*result, link.commands.load());
  if (result->end == LoopEnd::done) {
    log << "fjr-plant: ROS 2 robot: done: " << what << "\n";
    return exit_code::ok;
  }
  log << "fjr-plant: ROS 2 robot: deadline_missed: " << result->reason << "; " << what << "\n";
  return exit_code::deadline_missed;
}

}  // namespace fjr
