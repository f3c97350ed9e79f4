// bench_dds_loop: in one run, (1) a raw Fast DDS ping-pong between two processes with the
// loop's message sizes and QoS, for B = 1, 9, 64, best effort and reliable, over each
// loopback-only transport (shm+udp, udp, shm); (2) when the lock-step nodes are built, the
// distributed episode's step time over --transport (median per step, measured by the
// controller, p99 and mean) for B = 1, 9, 64, and its ratios to the same transport's raw round
// trip and to the fastest raw round trip of (1). Loopback only, domain --domain.
//
//   bench_dds_loop [--domain 90] [--round-trips 5000] [--transport shm+udp|udp|shm]
//                  [--data-sharing|--no-data-sharing] [--steps 5000] [--no-loop] [--no-raw]
//                  [--security DIR] [--repeats 3]
//   --repeats N: lock-step episodes per B (their median is printed).
//   --security DIR: also the lock-step loop with DDS-Security on (DIR from `fjr security
//   init`), B = 1 and 9, against the same loop unsecured, episodes interleaved, medians of
//   --repeats episodes each, and the ratio secured / unsecured.
//   bench_dds_loop --pong --domain D [--reliable] ...   (the child side, started by the above)
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "pingpong.hpp"

#if FJR_BENCH_HAS_LAUNCHER
#include "fjr/launch/launcher.hpp"
#include "fjr/runtime/runners.hpp"
#endif

using namespace fjr;

namespace {

struct Args {
  bool pong = false;
  bool no_loop = false;
  DdsOptions dds;
  int round_trips = 5000;
  int steps = 5000;
  bool no_raw = false;
  std::string security;
  int repeats = 3;
};

Args parse(int argc, char** argv) {
  Args a;
  a.dds.domain_id = 90;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + s);
      return argv[++i];
    };
    if (s == "--pong")
      a.pong = true;
    else if (s == "--domain")
      a.dds.domain_id = std::stoi(next());
    else if (s == "--round-trips")
      a.round_trips = std::stoi(next());
    else if (s == "--steps")
      a.steps = std::stoi(next());
    else if (s == "--transport")
      a.dds.transport = parse_transport(next());
    else if (s == "--data-sharing")
      a.dds.data_sharing = true;
    else if (s == "--no-data-sharing")
      a.dds.data_sharing = false;
    else if (s == "--reliable")
      a.dds.loop = LoopReliability::reliable;
    else if (s == "--no-loop")
      a.no_loop = true;
    else if (s == "--no-raw")
      a.no_raw = true;
    else if (s == "--security")
      a.security = next();
    else if (s == "--repeats")
      a.repeats = std::max(1, std::stoi(next()));
    else
      throw std::runtime_error("unknown flag " + s);
  }
  return a;
}

pid_t start_pong(const Args& a, LoopReliability rel) {
  std::vector<std::string> args = {"/proc/self/exe", "--pong",
                                   "--domain",       std::to_string(a.dds.domain_id),
                                   "--transport",    to_string(a.dds.transport)};
  args.push_back(a.dds.data_sharing ? "--data-sharing" : "--no-data-sharing");
  if (rel == LoopReliability::reliable) args.push_back("--reliable");
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  char exe[4096];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) throw std::runtime_error("readlink /proc/self/exe failed");
  exe[n] = 0;
  const pid_t parent = getpid();
  pid_t pid = fork();
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    execv(exe, argv.data());
    _exit(127);
  }
  return pid;
}

void stop_child(pid_t pid) {
  kill(pid, SIGTERM);
  for (int i = 0; i < 300; ++i) {
    int st = 0;
    if (waitpid(pid, &st, WNOHANG) == pid) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    a = parse(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_dds_loop: " << e.what() << "\n";
    return 2;
  }
  install_stop_handlers();
  if (a.pong) return bench::run_pong(a.dds, 600.0);

  std::printf("bench_dds_loop: loopback, loop transport %s, data-sharing %s, domain %d\n",
              to_string(a.dds.transport), a.dds.data_sharing ? "auto" : "off", a.dds.domain_id);
  const int Bs[3] = {1, 9, 64};
  const Transport kTransports[3] = {Transport::shm_udp, Transport::udp, Transport::shm};
  // One round of raw ping-pongs: every transport, best effort and reliable, every B.
  std::vector<bench::LatencyStats> raw_runs[3][2][3];  // [transport][qos][B], one per round
  // Round r starts with transport r mod 3, so that no transport always comes first (after the
  // previous round's loop episodes).
  auto raw_round = [&](int r) -> int {
    for (int tj = 0; tj < 3; ++tj) {
      const int ti = (tj + r) % 3;
      Args at = a;
      at.dds.transport = kTransports[ti];
      for (int ri = 0; ri < 2; ++ri) {
        const LoopReliability rel =
            ri == 0 ? LoopReliability::best_effort : LoopReliability::reliable;
        pid_t pong = start_pong(at, rel);
        try {
          for (int bi = 0; bi < 3; ++bi) {
            bench::PingPongConfig cfg;
            cfg.dds = at.dds;
            cfg.dds.loop = rel;
            cfg.members = Bs[bi];
            cfg.round_trips = a.round_trips;
            raw_runs[ti][ri][bi].push_back(bench::run_ping(cfg));
          }
        } catch (const std::exception& e) {
          std::fprintf(stderr, "bench_dds_loop: %s\n", e.what());
          stop_child(pong);
          return 3;
        }
        stop_child(pong);
        if (stop_requested()) return 130;
      }
    }
    return 0;
  };
  auto median = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto ratio = [](double x, double y) { return y > 0 ? x / y : 0.0; };

#if FJR_BENCH_HAS_LAUNCHER
  // One lock-step episode of B members: its time per step, the mean (wall / steps) and the
  // controller's per-step median and p99, in microseconds (mean < 0: failed).
  struct StepUs {
    double mean = -1, median = 0, p99 = 0;
  };
  auto loop_step = [&](int B, const std::string& security) {
    Scenario s;
    s.name = "bench";
    s.episode.steps = a.steps;
    s.episode.members.assign(static_cast<std::size_t>(B), MemberSpec{});
    for (int m = 0; m < B; ++m) s.episode.members[m].seed = 1 + static_cast<std::uint64_t>(m);
    s.dds.domain_id = a.dds.domain_id + 1;
    s.dds.transport = to_string(a.dds.transport);
    s.dds.data_sharing = a.dds.data_sharing;
    s.dds.security = security;
    s.dds.ready_timeout_s = 30;
    std::ostringstream progress;
    LaunchStats ls;
    EpisodeOutcome out = run_distributed(s, {}, {}, 0, progress, LaunchOptions{}, &ls);
    StepUs r;
    if (out.members.empty() || out.members[0].status != Status::ok) {
      std::fprintf(stderr, "bench_dds_loop: distributed run (B = %d, %s) failed: %s\n", B,
                   security.empty() ? "unsecured" : "secured",
                   out.members.empty() ? "no result" : out.members[0].reason.c_str());
      return r;
    }
    r.mean = ls.loop_wall_s * 1e6 / static_cast<double>(a.steps + 1);
    r.median = static_cast<double>(ls.step_median_ns) * 1e-3;
    r.p99 = static_cast<double>(ls.step_p99_ns) * 1e-3;
    return r;
  };
  auto loop_step_us = [&](int B, const std::string& security) {
    return loop_step(B, security).mean;
  };
  std::vector<StepUs> loop_runs[3];
#endif

  // Rounds: the raw ping-pongs, then the loop episodes, --repeats times, so that both see the
  // same phases of a noisy machine; every figure below is a median over the rounds.
  for (int r = 0; r < a.repeats; ++r) {
    std::fprintf(stderr, "bench_dds_loop: round %d of %d\n", r + 1, a.repeats);
    if (!a.no_raw)
      if (int rc = raw_round(r); rc != 0) return rc;
#if FJR_BENCH_HAS_LAUNCHER
    if (!a.no_loop)
      for (int bi = 0; bi < 3; ++bi) {
        const StepUs st = loop_step(Bs[bi], "");
        if (st.mean < 0) return 3;
        loop_runs[bi].push_back(st);
        if (stop_requested()) return 130;
      }
#endif
  }

  double raw[3][3] = {};  // [transport][B]: best-effort medians (the loop's QoS)
  if (!a.no_raw) {
    std::printf(
        "raw ping-pong: ControlCommand(B) -> PlantState(B, 2 nodes), reply inside the reader "
        "callback, %d round trips after %d warm-up, each loopback-only transport; medians over "
        "%d rounds of each round's median, p99 and mean\n",
        a.round_trips, 200, a.repeats);
    std::printf("%-9s %-12s %4s %12s %12s %12s\n", "transport", "qos", "B", "median_us", "p99_us",
                "mean_us");
    for (int ti = 0; ti < 3; ++ti)
      for (int ri = 0; ri < 2; ++ri)
        for (int bi = 0; bi < 3; ++bi) {
          std::vector<double> md, p99, mean;
          for (const auto& st : raw_runs[ti][ri][bi]) {
            md.push_back(st.median_us);
            p99.push_back(st.p99_us);
            mean.push_back(st.mean_us);
          }
          if (ri == 0) raw[ti][bi] = median(md);
          std::printf("%-9s %-12s %4d %12.1f %12.1f %12.1f\n", to_string(kTransports[ti]),
                      ri == 0 ? "best_effort" : "reliable", Bs[bi], median(md), median(p99),
                      median(mean));
        }
  }
  // The fastest best-effort raw round trip at each B, and the loop transport's own.
  double fastest[3] = {}, own[3] = {};
  const char* fastest_name[3] = {"-", "-", "-"};
  for (int bi = 0; bi < 3; ++bi)
    for (int ti = 0; ti < 3; ++ti) {
      if (raw[ti][bi] <= 0) continue;
      if (kTransports[ti] == a.dds.transport) own[bi] = raw[ti][bi];
      if (fastest[bi] == 0 || raw[ti][bi] < fastest[bi]) {
        fastest[bi] = raw[ti][bi];
        fastest_name[bi] = to_string(kTransports[ti]);
      }
    }

#if FJR_BENCH_HAS_LAUNCHER
  if (!a.no_loop) {
    std::printf(
        "\nlock-step loop over %s: paper R=10 scenario, zoh, h = 1 ms, %d steps, 3 node "
        "processes (best effort with the loop's own resends); step = PlantState(k-1) to "
        "PlantState(k) at the controller; medians over %d rounds of each episode's median, p99 "
        "and mean; ratios of medians\n",
        to_string(a.dds.transport), a.steps, a.repeats);
    auto median_of = [&](const std::vector<StepUs>& v, double StepUs::*f) {
      std::vector<double> x;
      for (const auto& e : v) x.push_back(e.*f);
      return median(x);
    };
    std::printf("%4s %10s %10s %10s %12s %14s %18s %8s\n", "B", "median_us", "p99_us", "mean_us",
                "raw_own_us", "step/raw_own", "step/fastest_raw", "vs B=1");
    const double step_b1 = median_of(loop_runs[0], &StepUs::median);
    for (int bi = 0; bi < 3; ++bi) {
      const double med = median_of(loop_runs[bi], &StepUs::median);
      std::printf("%4d %10.1f %10.1f %10.1f %12.1f %14.2f %11.2f (%s) %8.2f\n", Bs[bi], med,
                  median_of(loop_runs[bi], &StepUs::p99), median_of(loop_runs[bi], &StepUs::mean),
                  own[bi], ratio(med, own[bi]), ratio(med, fastest[bi]), fastest_name[bi],
                  ratio(med, step_b1));
    }
    std::fflush(stdout);
  }
  if (!a.security.empty()) {
    std::printf(
        "\nsecured lock-step loop (DDS-Security: PKI-DH, Access-Permissions, AES-GCM-GMAC with "
        "RTPS, submessage and payload encryption; %s) against the same loop unsecured, %d "
        "steps, median of %d interleaved episodes each\n",
        a.security.c_str(), a.steps, a.repeats);
    std::printf("%4s %16s %14s %10s\n", "B", "unsecured_us", "secured_us", "ratio");
    for (int B : {1, 9}) {
      std::vector<double> plain, sec;
      for (int r = 0; r < a.repeats; ++r) {
        const double u = loop_step_us(B, "");
        const double q = loop_step_us(B, a.security);
        if (u < 0 || q < 0) return 3;
        plain.push_back(u);
        sec.push_back(q);
        if (stop_requested()) return 130;
      }
      const double mu = median(plain), ms = median(sec);
      std::printf("%4d %16.1f %14.1f %10.2f\n", B, mu, ms, ms / mu);
      std::fflush(stdout);
    }
  }
#endif
  return 0;
}
