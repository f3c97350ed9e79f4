/* fjr-ros2-pd-controller: a ROS 2-style controller written for the tests with Eclipse Cyclone
 * DDS (C API, types from tests/ros2/ros2_msgs_cyclone.idl), as a ROS 2 node would drive
 * `fjr-plant --ros2` (docs/ros2.md): it reads sensor_msgs/JointState on rt/<NS>/joint_states
 * and answers each one at once with std_msgs/Float64MultiArray [u] on
 * rt/<NS>/effort_controller/commands (both reliable, volatile, keep last 10), loopback only.
 * The law: a PD on the motor with gravity compensation for a link set point q,
 *   u = -Mgl sin q + kp (x3* - x3) - kd x4,   x3* = q - Mgl sin(q) / k,
 * whose equilibrium is x1 = q, x3 = x3* (eq. (1) at rest, the link angle from upright as
 * in plant/plant.cpp with gravity_sign 1: k (x1 - x3) = Mgl sin x1 = -u).
 *
 *   fjr-ros2-pd-controller --domain D --namespace NS --target Q --mgl MGL --k K --kp KP --kd KD
 *                          --expect N [--timeout S]
 *
 * Stops after N JointStates (or --timeout, default 30 s) and prints
 * "pd: states S, commands C, stamps_ok O, final x1 X1, x3 X3"; exit 0 when S = N, else 1;
 * 2 on bad arguments. stamps_ok: how many stamps were k h after the first one's (h from the
 * first two). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cyclone_loopback.h"
#include "dds/dds.h"
#include "ros2_msgs_cyclone.h"

static int usage(const char* msg) {
  fprintf(stderr,
          "fjr-ros2-pd-controller: %s\nusage: fjr-ros2-pd-controller --domain D --namespace NS "
          "--target Q --mgl MGL --k K --kp KP --kd KD --expect N [--timeout S]\n",
          msg);
  return 2;
}

static dds_qos_t* reliable_qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  return q;
}

static int joint(const sensor_msgs_msg_dds__JointState_* m, const char* name) {
  for (uint32_t i = 0; i < m->name._length; ++i)
    if (!strcmp(m->name._buffer[i], name) && i < m->position._length && i < m->velocity._length)
      return (int)i;
  return -1;
}

struct args {
  long domain, expect;
  double q, mgl, k, kp, kd, timeout_s;
  const char* ns;
};

static int parse(int argc, char** argv, struct args* a) {
  *a = (struct args){-1, -1, NAN, NAN, NAN, NAN, NAN, 30, "/fjr"};
  for (int i = 1; i + 1 < argc; i += 2) {
    const char *f = argv[i], *v = argv[i + 1];
    if (!strcmp(f, "--domain"))
      a->domain = strtol(v, NULL, 10);
    else if (!strcmp(f, "--namespace"))
      a->ns = v;
    else if (!strcmp(f, "--target"))
      a->q = strtod(v, NULL);
    else if (!strcmp(f, "--mgl"))
      a->mgl = strtod(v, NULL);
    else if (!strcmp(f, "--k"))
      a->k = strtod(v, NULL);
    else if (!strcmp(f, "--kp"))
      a->kp = strtod(v, NULL);
    else if (!strcmp(f, "--kd"))
      a->kd = strtod(v, NULL);
    else if (!strcmp(f, "--expect"))
      a->expect = strtol(v, NULL, 10);
    else if (!strcmp(f, "--timeout"))
      a->timeout_s = strtod(v, NULL);
    else
      return 0;
  }
  return argc % 2 == 1 && a->domain >= 0 && a->domain <= 232 && a->expect >= 1 && !isnan(a->q) &&
         !isnan(a->mgl) && !isnan(a->k) && !isnan(a->kp) && !isnan(a->kd);
}

int main(int argc, char** argv) {
  struct args a;
  if (!parse(argc, argv, &a)) return usage("bad arguments");
  const long domain = a.domain, expect = a.expect;
  const double q = a.q, mgl = a.mgl, k = a.k, kp = a.kp, kd = a.kd, timeout_s = a.timeout_s;
  const char* ns = a.ns;
  char t_js[512], t_cmd[512];
  const char* pre = strcmp(ns, "/") == 0 ? "" : ns;
  snprintf(t_js, sizeof t_js, "rt%s/joint_states", pre);
  snprintf(t_cmd, sizeof t_cmd, "rt%s/effort_controller/commands", pre);
  if (dds_create_domain((dds_domainid_t)domain, kLoopbackConfig) < 0) return usage("domain");
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  dds_qos_t* qos = reliable_qos();
  dds_entity_t r = dds_create_reader(
      pp, dds_create_topic(pp, &sensor_msgs_msg_dds__JointState__desc, t_js, NULL, NULL), qos,
      NULL);
  dds_entity_t w = dds_create_writer(
      pp, dds_create_topic(pp, &std_msgs_msg_dds__Float64MultiArray__desc, t_cmd, NULL, NULL), qos,
      NULL);
  dds_delete_qos(qos);
  dds_entity_t ws = dds_create_waitset(pp);
  if (pp < 0 || r < 0 || w < 0 || ws < 0) return usage("cannot create the Cyclone DDS entities");
  dds_waitset_attach(ws, dds_create_readcondition(r, DDS_ANY_STATE), 0);
  const double x3_star = q - mgl * sin(q) / k;
  long states = 0, commands = 0, stamps_ok = 0;
  int64_t stamp0 = 0, h = 0;
  double x1 = NAN, x3 = NAN;
  const int64_t t_end = now_ns() + (int64_t)(timeout_s * 1e9);
  while (states < expect && now_ns() < t_end) {
    void* buf[16] = {0};
    dds_sample_info_t info[16];
    int n = dds_take(r, buf, info, 16, 16);
    if (n <= 0) {
      dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
      continue;
    }
    for (int i = 0; i < n; ++i) {
      const sensor_msgs_msg_dds__JointState_* m = buf[i];
      const int il = joint(m, "link"), im = joint(m, "motor");
      if (!info[i].valid_data || il < 0 || im < 0) continue;
      const int64_t st = (int64_t)m->header.stamp.sec * 1000000000LL + m->header.stamp.nanosec;
      if (states == 0) stamp0 = st;
      if (states == 1) h = st - stamp0;
      if (h > 0 && (st - stamp0) % h == 0) ++stamps_ok;
      ++states;
      x1 = m->position._buffer[il];
      x3 = m->position._buffer[im];
      double u = -mgl * sin(q) + kp * (x3_star - x3) - kd * m->velocity._buffer[im];
      std_msgs_msg_dds__Float64MultiArray_ c;
      memset(&c, 0, sizeof c);
      c.data._length = c.data._maximum = 1;
      c.data._buffer = &u;
      c.data._release = false;
      if (dds_write(w, &c) == 0) ++commands;
    }
    dds_return_loan(r, buf, n);
  }
  printf("pd: states %ld, commands %ld, stamps_ok %ld, final x1 %.17g, x3 %.17g\n", states,
         commands, stamps_ok, x1, x3);
  dds_delete(pp);
  return states == expect ? 0 : 1;
}
