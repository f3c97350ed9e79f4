#pragma once
// Raw Fast DDS ping-pong with the loop's messages and QoS: the ping side writes a
// ControlCommand of B members, the pong side answers with a PlantState of B members (with
// `nodes` node states each), both from inside their reader callbacks, exactly as the
// lock-step plant and controller do. No role code, no checks: the floor of one step.
#include <cstdint>
#include <string>
#include <vector>

#include "fjr/dds/dds.hpp"

namespace fjr::bench {

struct PingPongConfig {
  DdsOptions dds;
  int members = 1;
  int nodes = 2;
  int round_trips = 5000;
  int warmup = 200;
};

struct LatencyStats {
  double median_us = 0, p99_us = 0, mean_us = 0;
  std::size_t n = 0;
};
LatencyStats stats_of(std::vector<double> us);

// Runs the pong side until stop_requested() or `max_seconds`; returns 0 on success.
int run_pong(const DdsOptions& dds, double max_seconds);
// Runs the ping side against a running pong; throws DdsError on timeout.
LatencyStats run_ping(const PingPongConfig& cfg);

}  // namespace fjr::bench
