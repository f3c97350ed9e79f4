// fjr-ros2-test-robot: a robot that speaks ROS 2, written for the tests with Eclipse Cyclone DDS
// (C API, types from tests/ros2/ros2_msgs_cyclone.idl) and fjr's plant library: eq. (1) of
// member 0 of a scenario (PlantRole, zero-order hold), paced by its own clock, speaking only
// rt/<NS>/joint_states (sensor_msgs/JointState, reliable, keep last 10, as ros2_control's joint
// state broadcaster) and rt/<NS>/effort_controller/commands (std_msgs/Float64MultiArray,
// reliable, as a forward command controller), loopback only. It owns the clock as a robot
// does: step k at t_0 + k h, JointState(k) stamped k h, then the first command that arrives
// within --deadline-us of it is applied over [t_k, t_k+1]; none: the last one is held.
//
//   fjr-ros2-test-robot --scenario FILE --domain D --namespace NS [--deadline-us D]
//                       [--stop-after K] [--timeout S] [--interface IP] [--rtf R]
//
// --rtf R: step k at t_0 + k h / R of wall clock (the stamps stay k h).
// --interface IP: that interface instead of loopback (the test across a veth between two
// network namespaces).
// --stop-after K: publish JointState(0..K), then go silent (a robot that died). Prints one
// line "robot: steps N, fresh F, held H, stopped_after K" and exits 0; 1 when no controller
// came within --timeout (default 20 s); 2 on bad arguments.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <thread>

#include "cyclone_loopback.h"
#include "dds/dds.h"
#include "fjr/config/parse.hpp"
#include "fjr/plant/plant_role.hpp"
#include "ros2_msgs_cyclone.h"

namespace {

struct Args {
  std::string scenario, ns = "/fjr", interface;
  long domain = -1, stop_after = -1;
  double deadline_us = 500, timeout_s = 20, rtf = 1;
};

int usage(const char* msg) {
  std::fprintf(stderr,
               "fjr-ros2-test-robot: %s\nusage: fjr-ros2-test-robot --scenario FILE --domain D "
               "--namespace NS [--deadline-us D] [--stop-after K] [--timeout S] [--interface IP] "
               "[--rtf R]\n",
               msg);
  return 2;
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string f = argv[i], v = argv[i + 1];
    if (f == "--scenario")
      a.scenario = v;
    else if (f == "--namespace")
      a.ns = v;
    else if (f == "--domain")
      a.domain = std::strtol(v.c_str(), nullptr, 10);
    else if (f == "--stop-after")
      a.stop_after = std::strtol(v.c_str(), nullptr, 10);
    else if (f == "--deadline-us")
      a.deadline_us = std::strtod(v.c_str(), nullptr);
    else if (f == "--timeout")
      a.timeout_s = std::strtod(v.c_str(), nullptr);
    else if (f == "--interface")
      a.interface = v;
    else if (f == "--rtf")
      a.rtf = std::strtod(v.c_str(), nullptr);
    else
      return false;
  }
  return argc % 2 == 1 && !a.scenario.empty() && a.domain >= 0 && a.domain <= 232 && a.rtf > 0;
}

std::string topic(const std::string& ns, const char* name) {
  return "rt" + (ns == "/" ? std::string() : ns) + "/" + name;
}

dds_qos_t* reliable_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  return q;
}

void sleep_until(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000), static_cast<long>(t % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

// The robot's two topics.
struct Link {
  dds_entity_t pp = -1, w = -1, r = -1, ws = -1;
  bool open(const Args& a) {
    std::string config = kLoopbackConfig;
    if (!a.interface.empty())  // the same configuration on that interface
      config.replace(config.find("127.0.0.1"), 9, a.interface);
    if (dds_create_domain(static_cast<dds_domainid_t>(a.domain), config.c_str()) < 0) return false;
    pp = dds_create_participant(static_cast<dds_domainid_t>(a.domain), nullptr, nullptr);
    if (pp < 0) return false;
    dds_qos_t* q = reliable_qos();
    const dds_entity_t tj = dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc,
                                             topic(a.ns, "joint_states").c_str(), nullptr, nullptr);
    const dds_entity_t tc =
        dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc,
                         topic(a.ns, "effort_controller/commands").c_str(), nullptr, nullptr);
    w = dds_create_writer(pp, tj, q, nullptr);
    r = dds_create_reader(pp, tc, q, nullptr);
    dds_delete_qos(q);
    ws = dds_create_waitset(pp);
    if (w < 0 || r < 0 || ws < 0) return false;
    return dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0) == 0;
  }
  bool matched() const {
    dds_publication_matched_status_t p{};
    dds_subscription_matched_status_t s{};
    dds_get_publication_matched_status(w, &p);
    dds_get_subscription_matched_status(r, &s);
    return p.current_count > 0 && s.current_count > 0;
  }
  void publish(std::int64_t stamp_ns, const fjr::Vec4& x, double u) {
    static char link[] = "link", motor[] = "motor", frame[] = "";
    char* names[2] = {link, motor};
    double pos[2] = {x[0], x[2]}, vel[2] = {x[1], x[3]}, eff[2] = {std::nan(""), u};
    sensor_msgs_msg_dds__JointState_ m{};
    m.header.stamp.sec = static_cast<int32_t>(stamp_ns / 1000000000);
    m.header.stamp.nanosec = static_cast<uint32_t>(stamp_ns % 1000000000);
    m.header.frame_id = frame;
    m.name = {2, 2, names, false};
    m.position = {2, 2, pos, false};
    m.velocity = {2, 2, vel, false};
    m.effort = {2, 2, eff, false};
    dds_write(w, &m);
  }
  // Every command waiting (true if any), the last one's data[data_offset] into u.
  bool take(double& u) {
    void* buf[16] = {};
    dds_sample_info_t info[16];
    bool got = false;
    for (int n; (n = dds_take(r, buf, info, 16, 16)) > 0;) {
      for (int i = 0; i < n; ++i) {
        const auto* c = static_cast<const std_msgs_msg_dds__Float64MultiArray_*>(buf[i]);
        if (!info[i].valid_data || c->data._length <= c->layout.data_offset) continue;
        u = c->data._buffer[c->layout.data_offset];
        got = true;
      }
      dds_return_loan(r, buf, n);
    }
    return got;
  }
  // The first command until `until` (CLOCK_MONOTONIC).
  bool wait(double& u, std::int64_t until) {
    for (;;) {
      if (take(u)) return true;
      const std::int64_t left = until - now_ns();
      if (left <= 0) return false;
      dds_waitset_wait(ws, nullptr, 0, left);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) return usage("bad arguments");
  fjr::EpisodeSpec spec;
  try {
    spec = fjr::load_scenario(a.scenario, fjr::Use::run).episode;
  } catch (const std::exception& e) {
    return usage(e.what());
  }
  spec.members.resize(1);
  spec.hold = fjr::Hold::zoh;
  fjr::PlantRole plant(spec);
  const fjr::PlantStateData* s = &plant.initial();
  Link link;
  if (!link.open(a)) return usage("cannot create the Cyclone DDS entities");
  const std::int64_t give_up = now_ns() + static_cast<std::int64_t>(a.timeout_s * 1e9);
  while (!link.matched() && now_ns() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  fjr::CommandData cmd;
  cmd.members.assign(1, fjr::MemberCommand{});
  double u = 0, ignored = 0;
  link.take(ignored);  // nothing before JointState(0) counts
  link.publish(0, s->members[0].y, std::nan(""));
  if (!link.wait(u, give_up)) {
    std::printf("robot: no command within %.0f s\n", a.timeout_s);
    return 1;
  }
  const std::int64_t t0 = now_ns(), h = spec.h_ns;
  const auto period = static_cast<std::int64_t>(static_cast<double>(h) / a.rtf);  // wall clock
  const auto deadline = static_cast<std::int64_t>(a.deadline_us * 1e3);
  long fresh = 1, held = 0, k = 0;
  for (;; ++k) {
    cmd.step = k;
    cmd.members[0].u = u;
    s = &plant.advance(cmd);
    if (k + 1 > spec.steps || (a.stop_after >= 0 && k + 1 > a.stop_after)) break;
    sleep_until(t0 + (k + 1) * period);
    link.take(ignored);  // late answers to earlier states are not this step's
    link.publish((k + 1) * h, s->members[0].y, u);
    if (k + 1 == spec.steps) break;
    if (link.wait(u, now_ns() + deadline))
      ++fresh;
    else
      ++held;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last state's delivery
  std::printf("robot: steps %lld, fresh %ld, held %ld, stopped_after %ld\n",
              static_cast<long long>(spec.steps), fresh, held, a.stop_after);
  dds_delete(link.pp);
  return 0;
}
