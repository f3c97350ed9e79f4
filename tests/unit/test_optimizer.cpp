// The optimiser finds the true optimum of J (paper_values.json "optimum"), never simulates a
// non-Hurwitz candidate, handles diverged members, and resumes to the same answer.
#include <gtest/gtest.h>

#include <cstring>

#include "../support/paper_values.hpp"
#include "fjr/controller/backstepping.hpp"
#include "fjr/optimizer/gain_optimizer.hpp"

using namespace fjr;

namespace {
Scenario paper(const std::string& file) {
  return load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/" + file);
}

// Counts episodes and checks that every simulated candidate passes the Hurwitz test.
class CheckingEvaluator final : public EpisodeEvaluator {
 public:
  std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& eps) override {
    for (const auto& e : eps) {
      ++episodes;
      for (const auto& m : e.members) {
        ++members;
        if (!is_hurwitz(Nu::of(e.model).nu3, m.gains)) ++non_hurwitz;
      }
    }
    return inner.run(eps);
  }
  std::string mode() const override { return "checking"; }
  InProcessEvaluator inner;
  int episodes = 0, members = 0, non_hurwitz = 0;
};

double rel(double a, double b) {
  return std::abs(a - b) / std::abs(b);
}
}  // namespace

TEST(Optimizer, LbfgsFindsTheTrueR10OptimumFromThePapersGains) {
  const Scenario s = paper("paper_r10.yaml");
  CheckingEvaluator ev;
  GainOptimizer opt(s, ev);
  const OptimizeOutcome r = opt.run();
  const double J_true = fjr::testing::paper_values()["optimum"]["R10"]["J"].get<double>();
  std::printf("R10: best continuous J %.10f (true %.10f, rel %.2e), %d episodes\n",
              r.best_J_continuous, J_true, rel(r.best_J_continuous, J_true), r.episodes);
  EXPECT_EQ(r.status, Status::ok);
  EXPECT_LT(rel(r.best_J_continuous, J_true), 1e-5);
  EXPECT_EQ(ev.non_hurwitz, 0);
  // optimizer.finish = polish (the default): the Newton polish on the 2 ms grid ends closer to
  // the continuous optimum than the 10 ms grid's optimum (measured: 2.8e-8 against 4.2e-7 above
  // J_true = 5.2220668861).
  ASSERT_TRUE(r.polished);
  EpisodeSpec c = s.episode;
  c.members[0].gains = r.search_gains;
  const double J_search = run_continuous(c, s.continuous).members[0].J;
  std::printf("R10: continuous J at the 10 ms optimum %.10f, after the polish %.10f\n", J_search,
              r.best_J_continuous);
  EXPECT_LT(r.best_J_continuous, J_search);
  EXPECT_LT(std::abs(r.best_J_continuous - J_true), 3e-7);
  // central differences: the point and its 8 perturbations form one episode
  EXPECT_GE(ev.members, 8 * ev.episodes);
}

TEST(Optimizer, LbfgsFindsTheTrueR01Optimum) {
  const Scenario s = paper("paper_r0.1.yaml");
  InProcessEvaluator ev;
  GainOptimizer opt(s, ev);
  const OptimizeOutcome r = opt.run();
  const double J_true = fjr::testing::paper_values()["optimum"]["R0.1"]["J"].get<double>();
  EXPECT_LT(rel(r.best_J_continuous, J_true), 1e-5) << r.best_J_continuous;
}

TEST(Optimizer, SlsqpWithRouthHurwitzConstraintsNeverSimulatesUnstableGains) {
  Scenario s = paper("paper_r10.yaml");
  s.optimizer.algorithm = "LD_SLSQP";
  s.optimizer.max_evals = 60;
  CheckingEvaluator ev;
  GainOptimizer opt(s, ev);
  const OptimizeOutcome r = opt.run();
  EXPECT_EQ(ev.non_hurwitz, 0);
  EXPECT_LT(r.best_J, r.start_J);
}

TEST(Optimizer, DerivativeFreeAlgorithmsImproveJ) {
  for (const char* alg : {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD"}) {
    Scenario s = paper("paper_r10.yaml");
    s.optimizer.algorithm = alg;
    s.optimizer.max_evals = 80;
    CheckingEvaluator ev;
    GainOptimizer opt(s, ev);
    const OptimizeOutcome r = opt.run();
    EXPECT_LT(r.best_J, r.start_J) << alg;
    EXPECT_EQ(ev.non_hurwitz, 0) << alg;
    EXPECT_LE(r.evaluations, 80) << alg;
  }
}

// The zero-order hold at 5 ms diverges at the paper's gains: a failed point, not a crash.
TEST(Optimizer, DivergedStartIsReportedNotACrash) {
  Scenario s = paper("paper_r10.yaml");
  s.optimizer.hold = Hold::zoh;
  s.optimizer.h_ns = 5'000'000;
  InProcessEvaluator ev;
  GainOptimizer opt(s, ev);
  const OptimizeOutcome r = opt.run();
  EXPECT_EQ(r.status, Status::diverged);
  EXPECT_FALSE(r.reason.empty());
}

// The finite-difference gradient is that of a smooth J: two step sizes agree, and it agrees
// with the gradient of the continuous J (the affine hold at 10 ms is 9e-5 off in J).
TEST(Optimizer, FiniteDifferenceGradientIsConsistent) {
  const Scenario s = paper("paper_r10.yaml");
  InProcessEvaluator ev;
  auto grad_at = [&](double step, bool continuous) {
    Scenario t = s;
    t.optimizer.fd_step = step;
    std::vector<double> g(4);
    if (!continuous) {
      GainOptimizer opt(t, ev);
      std::vector<double> z(4);
      for (std::size_t i = 0; i < 4; ++i)
        z[i] =
            s.episode.members[0].gains[i] / std::max(1.0, std::abs(s.episode.members[0].gains[i]));
      opt.objective(z, g);
    } else {
      for (std::size_t i = 0; i < 4; ++i) {
        EpisodeSpec e = s.episode;
        const double sc = std::max(1.0, std::abs(e.members[0].gains[i]));
        e.members[0].gains[i] += step * sc;
        const double Jp = run_continuous(e, s.continuous).members[0].J;
        e.members[0].gains[i] -= 2 * step * sc;
        const double Jm = run_continuous(e, s.continuous).members[0].J;
        g[i] = (Jp - Jm) / (2 * step);
      }
    }
    return g;
  };
  const auto g6 = grad_at(1e-6, false), g5 = grad_at(1e-5, false), gc = grad_at(1e-5, true);
  double norm = 0;
  for (double v : gc) norm = std::max(norm, std::abs(v));
  for (std::size_t i = 0; i < 4; ++i) {
    std::printf("dJ/dz%zu: fd 1e-6 %.8g, fd 1e-5 %.8g, continuous %.8g\n", i + 1, g6[i], g5[i],
                gc[i]);
    // central differences: the truncation error O(delta^2) is about 1.3e-5 |grad| at 1e-5
    EXPECT_NEAR(g6[i], g5[i], 3e-5 * norm) << i;
    EXPECT_NEAR(g6[i], gc[i], 2e-3 * norm) << i;
  }
}

TEST(Optimizer, ResumedRunEndsWithTheSameAnswer) {
  Scenario s = paper("paper_r0.1.yaml");
  InProcessEvaluator ev;
  GainOptimizer full(s, ev);
  const OptimizeOutcome a = full.run();
  // An interrupted run: the first 25 evaluations, with its history.
  Scenario cut = s;
  cut.optimizer.max_evals = 25;
  std::vector<HistoryRow> hist;
  GainOptimizer first(cut, ev);
  first.on_history([&](const HistoryRow& r) { hist.push_back(r); });
  first.run();
  // Round-trip the history through its CSV form, then resume.
  std::vector<HistoryRow> parsed;
  {
    const std::string path = ::testing::TempDir() + "/history.csv";
    FILE* f = std::fopen(path.c_str(), "w");
    std::fprintf(f, "%s\n", history_header());
    for (const auto& r : hist) std::fprintf(f, "%s\n", history_line(r).c_str());
    std::fclose(f);
    parsed = read_history(path);
  }
  ASSERT_EQ(parsed.size(), hist.size());
  GainOptimizer resumed(s, ev);
  resumed.preload(parsed);
  const OptimizeOutcome b = resumed.run();
  EXPECT_EQ(std::memcmp(a.best_gains.data(), b.best_gains.data(), sizeof(Gains)), 0);
  EXPECT_EQ(a.best_J, b.best_J);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_LT(b.episodes, a.episodes);  // the replayed part ran no episodes
  EXPECT_GT(b.cached, 0);
}

TEST(Optimizer, FinishNoneStopsAtTheOptimumOfTheSearchGrid) {
  Scenario s = paper("paper_r0.1.yaml");
  s.optimizer.finish = "none";
  InProcessEvaluator ev;
  const OptimizeOutcome r = GainOptimizer(s, ev).run();
  EXPECT_FALSE(r.polished);
  EXPECT_EQ(std::memcmp(r.best_gains.data(), r.search_gains.data(), sizeof(Gains)), 0);
  EXPECT_EQ(r.best_J, r.search_J);
}

// The optimiser's episodes of the noise scenario are the scenario's disturbance (noise held
// 1 ms) on the optimiser's grid (1 ms there, see Regrid.*): the optimised J at the start gains
// is the continuous J of the same noise, not that of another disturbance (6.268 against 5.842
// when the grid was 10 ms).
TEST(Optimizer, EpisodesOfTheNoiseScenarioKeepItsDisturbance) {
  const Scenario s = paper("paper_r10_noise.yaml");
  InProcessEvaluator ev;
  GainOptimizer opt(s, ev);
  const EpisodeSpec e = opt.episode_for({s.episode.members[0].gains});
  EXPECT_EQ(e.h_ns, 1'000'000);
  EXPECT_EQ(e.steps * e.h_ns, s.episode.steps * s.episode.h_ns);
  EXPECT_EQ(e.disturbances, s.episode.disturbances);
  const double J = run_in_process(e).members[0].J;
  const double Jc = run_continuous(s.episode, s.continuous).members[0].J;
  std::printf("noise scenario at the start gains: optimised J %.10f, continuous J %.10f\n", J, Jc);
  EXPECT_LT(rel(J, Jc), 1e-4);
}
