/* fjr-ros2-reader: a ROS 2-style subscriber written with Eclipse Cyclone DDS (C API, types from
 * tests/ros2/ros2_msgs_cyclone.idl by idlc), as a ROS 2 tool sees fjr's mirror (docs/ros2.md):
 * DDS topics rt/<namespace>/joint_states, rt/<namespace>/effort_controller/commands,
 * rt/<namespace>/reference and rt/<namespace>/errors, the ROS 2 type names, no partition,
 * readers reliable and volatile (ROS 2's default profile; keep all, as a recorder keeps every
 * sample), loopback only (127.0.0.1, multicast on lo).
 *
 *   fjr-ros2-reader --domain D --namespace NS --out DIR --expect N [--timeout S]
 *
 * Records until each topic has N samples (or --timeout), then writes with 17 significant digits:
 *   DIR/joint_states.csv  sec,nanosec,frame_id,name0,name1,p0,p1,v0,v1,e0,e1
 *   DIR/commands.csv      dims,data_offset,u
 *   DIR/reference.csv     sec,nanosec,name0,p0,velocities,efforts
 *   DIR/errors.csv        label,size,stride,data_offset,e1,e2,e3,e4
 * Exit codes: 0 every topic has N samples, 1 fewer (timeout), 2 bad arguments. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cyclone_loopback.h"
#include "dds/dds.h"
#include "ros2_msgs_cyclone.h"

#define TAKE_N 64

static int usage(const char* msg) {
  fprintf(stderr,
          "fjr-ros2-reader: %s\nusage: fjr-ros2-reader --domain D --namespace NS --out DIR "
          "--expect N [--timeout S]\n",
          msg);
  return 2;
}

static FILE* open_csv(const char* dir, const char* name, const char* header) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE* f = fopen(path, "w");
  if (f) fprintf(f, "%s\n", header);
  return f;
}

static dds_entity_t reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* ns,
                           const char* name) {
  char topic[512];
  snprintf(topic, sizeof topic, "rt%s/%s", strcmp(ns, "/") == 0 ? "" : ns, name);
  dds_entity_t t = dds_create_topic(pp, desc, topic, NULL, NULL);
  if (t < 0) return t;
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_entity_t r = dds_create_reader(pp, t, q, NULL);
  dds_delete_qos(q);
  return r;
}

static void put_doubles(FILE* f, const dds_sequence_double* s, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    if (i < s->_length)
      fprintf(f, ",%.17g", s->_buffer[i]);
    else
      fprintf(f, ",");
  }
}

int main(int argc, char** argv) {
  long domain = -1, expect = -1;
  double timeout_s = 120;
  const char *out = NULL, *ns = NULL;
  for (int i = 1; i < argc; ++i) {
    if (i + 1 >= argc) return usage("every flag takes a value");
    char* end = NULL;
    errno = 0;
    if (!strcmp(argv[i], "--domain")) {
      domain = strtol(argv[++i], &end, 10);
      if (*end || domain < 0 || domain > 232) return usage("--domain: expected 0..232");
    } else if (!strcmp(argv[i], "--expect")) {
      expect = strtol(argv[++i], &end, 10);
      if (*end || expect < 1) return usage("--expect: expected a positive integer");
    } else if (!strcmp(argv[i], "--timeout")) {
      timeout_s = strtod(argv[++i], &end);
      if (*end || !(timeout_s > 0)) return usage("--timeout: expected seconds > 0");
    } else if (!strcmp(argv[i], "--out")) {
      out = argv[++i];
    } else if (!strcmp(argv[i], "--namespace")) {
      ns = argv[++i];
    } else {
      return usage("unknown flag");
    }
  }
  if (domain < 0 || !out || !ns || expect < 1)
    return usage("--domain, --namespace, --out and --expect are required");

  dds_entity_t dom = dds_create_domain((dds_domainid_t)domain, kLoopbackConfig);
  if (dom < 0) return usage("cannot create the Cyclone DDS domain");
  dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (pp < 0) return usage("cannot create the participant");
  dds_entity_t r_js = reader(pp, &sensor_msgs_msg_dds__JointState__desc, ns, "joint_states");
  dds_entity_t r_cmd =
      reader(pp, &std_msgs_msg_dds__Float64MultiArray__desc, ns, "effort_controller/commands");
  dds_entity_t r_ref = reader(pp, &sensor_msgs_msg_dds__JointState__desc, ns, "reference");
  dds_entity_t r_err = reader(pp, &std_msgs_msg_dds__Float64MultiArray__desc, ns, "errors");
  if (r_js < 0 || r_cmd < 0 || r_ref < 0 || r_err < 0) return usage("cannot create the readers");

  FILE* f_js = open_csv(out, "joint_states.csv", "sec,nanosec,frame_id,name0,name1,p0,p1,v0,v1,e0,e1");
  FILE* f_cmd = open_csv(out, "commands.csv", "dims,data_offset,u");
  FILE* f_ref = open_csv(out, "reference.csv", "sec,nanosec,name0,p0,velocities,efforts");
  FILE* f_err = open_csv(out, "errors.csv", "label,size,stride,data_offset,e1,e2,e3,e4");
  if (!f_js || !f_cmd || !f_ref || !f_err) return usage("cannot write into --out");

  long n_js = 0, n_cmd = 0, n_ref = 0, n_err = 0;
  void* buf[TAKE_N];
  dds_sample_info_t info[TAKE_N];
  const int64_t t_end = now_ns() + (int64_t)(timeout_s * 1e9);
  while (now_ns() < t_end && (n_js < expect || n_cmd < expect || n_ref < expect || n_err < expect)) {
    int any = 0;
    memset(buf, 0, sizeof buf);
    int n = dds_take(r_js, buf, info, TAKE_N, TAKE_N);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const sensor_msgs_msg_dds__JointState_* m = buf[i];
      fprintf(f_js, "%d,%u,%s,%s,%s", m->header.stamp.sec, m->header.stamp.nanosec,
              m->header.frame_id, m->name._length > 0 ? m->name._buffer[0] : "",
              m->name._length > 1 ? m->name._buffer[1] : "");
      put_doubles(f_js, &m->position, 2);
      put_doubles(f_js, &m->velocity, 2);
      put_doubles(f_js, &m->effort, 2);
      fprintf(f_js, "\n");
      ++n_js;
      any = 1;
    }
    if (n > 0) dds_return_loan(r_js, buf, n);

    memset(buf, 0, sizeof buf);
    n = dds_take(r_cmd, buf, info, TAKE_N, TAKE_N);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const std_msgs_msg_dds__Float64MultiArray_* m = buf[i];
      fprintf(f_cmd, "%u,%u", m->layout.dim._length, m->layout.data_offset);
      put_doubles(f_cmd, &m->data, m->data._length);
      fprintf(f_cmd, "\n");
      ++n_cmd;
      any = 1;
    }
    if (n > 0) dds_return_loan(r_cmd, buf, n);

    memset(buf, 0, sizeof buf);
    n = dds_take(r_ref, buf, info, TAKE_N, TAKE_N);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const sensor_msgs_msg_dds__JointState_* m = buf[i];
      fprintf(f_ref, "%d,%u,%s", m->header.stamp.sec, m->header.stamp.nanosec,
              m->name._length > 0 ? m->name._buffer[0] : "");
      put_doubles(f_ref, &m->position, 1);
      fprintf(f_ref, ",%u,%u\n", m->velocity._length, m->effort._length);
      ++n_ref;
      any = 1;
    }
    if (n > 0) dds_return_loan(r_ref, buf, n);

    memset(buf, 0, sizeof buf);
    n = dds_take(r_err, buf, info, TAKE_N, TAKE_N);
    for (int i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const std_msgs_msg_dds__Float64MultiArray_* m = buf[i];
      if (m->layout.dim._length > 0)
        fprintf(f_err, "%s,%u,%u", m->layout.dim._buffer[0].label, m->layout.dim._buffer[0].size,
                m->layout.dim._buffer[0].stride);
      else
        fprintf(f_err, ",,");
      fprintf(f_err, ",%u", m->layout.data_offset);
      put_doubles(f_err, &m->data, 4);
      fprintf(f_err, "\n");
      ++n_err;
      any = 1;
    }
    if (n > 0) dds_return_loan(r_err, buf, n);
    if (!any) dds_sleepfor(DDS_MSECS(1));
  }
  fclose(f_js);
  fclose(f_cmd);
  fclose(f_ref);
  fclose(f_err);
  printf("fjr-ros2-reader: joint_states %ld, commands %ld, reference %ld, errors %ld of %ld\n",
         n_js, n_cmd, n_ref, n_err, expect);
  dds_delete(dom);
  return (n_js >= expect && n_cmd >= expect && n_ref >= expect && n_err >= expect) ? 0 : 1;
}
