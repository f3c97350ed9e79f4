// Median wall time of one continuous evaluation and of one sampled in-process episode (paper
// scenario R = 10, h = 1 ms, both holds, B = 1 and B = 9), with ratios to the continuous run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/runtime/runners.hpp"

using namespace fjr;

namespace {
double median_ms(const std::function<void()>& f, int reps) {
  std::vector<double> t;
  f();  // warm-up
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 21;
  const Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml");
  volatile double sink = 0;
  const double tc =
      median_ms([&] { sink = run_continuous(s.episode, s.continuous).members[0].J; }, reps);
  std::printf("bench_episode: paper R=10, T = 7 s, median of %d runs (ms)\n", reps);
  std::printf("%-34s %10s %10s %s\n", "case", "median_ms", "vs_cont", "target");
  std::printf("%-34s %10.3f %10.2f %s\n", "continuous (CVODE, rtol 1e-10)", tc, 1.0, "< 5 ms");
  for (Hold hold : {Hold::zoh, Hold::affine}) {
    for (int B : {1, 9}) {
      EpisodeSpec e = s.episode;
      e.hold = hold;
      e.members.assign(static_cast<std::size_t>(B), e.members[0]);
      const double t = median_ms([&] { sink = run_in_process(e).members[0].J; }, reps);
      const std::string name = std::string("sampled h=1ms ") +
                               (hold == Hold::zoh ? "zoh" : "affine") + " B=" + std::to_string(B);
      std::printf("%-34s %10.3f %10.2f %s\n", name.c_str(), t, t / tc, B == 1 ? "< 10 ms" : "");
    }
  }
  (void)sink;
  return 0;
}
