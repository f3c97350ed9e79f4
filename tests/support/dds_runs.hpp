#pragma once
// Shared helpers of the DDS integration tests: run a scenario in-process or distributed and
// keep the outcome with the whole trace, compare doubles bit for bit.
#include <chrono>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fjr/launcher.hpp"
#include "fjr/runners.hpp"
#include "fjr/scenario.hpp"

namespace fjr::testing {

using Trace = std::map<std::uint32_t, std::vector<TraceRow>>;

// scenarios/paper_r10.yaml on its own DDS domain.
inline Scenario paper(int domain) {
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  s.dds.domain_id = domain;
  return s;
}

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
inline bool same_bits(const Vec4& a, const Vec4& b) {
  return std::memcmp(a.data(), b.data(), sizeof a) == 0;
}

struct RunResult {
  EpisodeOutcome out;
  Trace trace;
  LaunchStats stats;
  double wall_s = 0;
};

inline std::vector<std::uint32_t> all_members(const EpisodeSpec& e) {
  std::vector<std::uint32_t> m;
  for (std::uint32_t i = 0; i < e.members.size(); ++i) m.push_back(i);
  return m;
}

inline RunResult in_process(const EpisodeSpec& e) {
  RunResult r;
  r.out = run_in_process(
      e, [&](std::uint32_t m, const TraceRow& row) { r.trace[m].push_back(row); }, all_members(e), 1);
  return r;
}
inline RunResult in_process(const Scenario& s) { return in_process(s.episode); }

inline RunResult distributed(const Scenario& s, LaunchOptions opt = {}) {
  RunResult r;
  std::ostringstream progress;
  const auto t0 = std::chrono::steady_clock::now();
  r.out = run_distributed(
      s, [&](std::uint32_t m, const TraceRow& row) { r.trace[m].push_back(row); },
      all_members(s.episode), 1, progress, opt, &r.stats);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace fjr::testing
