// The optimiser finds the true optimum of J (paper_values.json "optimum"), never simulates a
// non-Hurwitz candidate, handles diverged members, and resumes to the same answer.
#include <gtest/gtest.h>

#include <cstring>

#include "../support/paper_values.hpp"
#include "fjr/config/objective.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/config/validate.hpp"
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

// ---- Robust tuning over sampled plants (`uncertainty:`, optimizer.objective) ----

namespace {
Scenario robust(const std::string& objective, int samples, double rel_k, double rel_I) {
  Scenario s = paper("paper_r10.yaml");
  s.uncertainty.enabled = true;
  s.uncertainty.k = ParamSpread{rel_k, SpreadKind::uniform};
  s.uncertainty.I = ParamSpread{rel_I, SpreadKind::normal};
  s.uncertainty.samples = samples;
  s.uncertainty.seed = 1;
  s.uncertainty.holdout_seed = 2;
  s.optimizer.objective = objective;
  validate(s);
  return s;
}
}  // namespace

TEST(Robust, TheSameSeedGivesTheSamePlantsAndAnotherSeedOthers) {
  const Scenario s = robust("mean", 16, 0.10, 0.05);
  const auto a = sample_plants(s.uncertainty, s.episode.plant, 1, 16);
  const auto b = sample_plants(s.uncertainty, s.episode.plant, 1, 16);
  const auto c = sample_plants(s.uncertainty, s.episode.plant, 2, 16);
  ASSERT_EQ(a.size(), 16u);
  for (std::size_t j = 0; j < a.size(); ++j) {
    EXPECT_EQ(std::memcmp(&a[j].k, &b[j].k, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(&a[j].I, &b[j].I, sizeof(double)), 0);
    EXPECT_NE(a[j].k, c[j].k);
    EXPECT_LE(std::abs(a[j].k / 31.0 - 1.0), 0.10);       // uniform within +-10 %
    EXPECT_LE(std::abs(a[j].I / 0.031 - 1.0), 3 * 0.05);  // normal truncated at 3 sigma
    EXPECT_EQ(a[j].Jm, s.episode.plant.Jm);               // no spread: nominal
  }
  // The controller keeps the nominal model; each member's truth is its sampled plant.
  const EpisodeSpec e = sampled_episode(s, 1, 16);
  for (std::size_t j = 0; j < 16; ++j) {
    EXPECT_EQ(e.plant_of(j), a[j]);
    EXPECT_EQ(e.model_of(j), s.episode.model);
  }
}

// The objective over one plant equal to the nominal one is the nominal objective: the same
// optimisation, bit for bit (a budget of 30 evaluations keeps the test short).
TEST(Robust, MeanOverOneNominalPlantGivesTheNominalOptimum) {
  Scenario n = paper("paper_r10.yaml");
  n.optimizer.max_evals = 30;
  Scenario r = robust("mean", 1, 0.0, 0.0);
  r.optimizer.max_evals = 30;
  InProcessEvaluator ev;
  const OptimizeOutcome a = GainOptimizer(n, ev).run();
  const OptimizeOutcome b = GainOptimizer(r, ev).run();
  EXPECT_EQ(std::memcmp(a.best_gains.data(), b.best_gains.data(), sizeof(Gains)), 0);
  EXPECT_EQ(a.best_J, b.best_J);
  EXPECT_EQ(a.episodes, b.episodes);
}

// 16 plants x 9 members = 144 members per evaluation: 3 episodes, spread over the lanes. Two
// in-process lanes (threads) end with the same bits as one.
TEST(Robust, SplitEpisodesOverTwoLanesEndWithTheSameBitsAsOneLane) {
  Scenario s = robust("worst", 16, 0.10, 0.05);
  s.optimizer.max_evals = 12;
  CheckingEvaluator one;
  InProcessEvaluator two(2);
  const OptimizeOutcome a = GainOptimizer(s, one).run();
  const OptimizeOutcome b = GainOptimizer(s, two).run();
  EXPECT_LE(one.members, 64 * one.episodes);  // no episode over 64 members
  EXPECT_EQ(std::memcmp(a.best_gains.data(), b.best_gains.data(), sizeof(Gains)), 0);
  EXPECT_EQ(a.best_J, b.best_J);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

// +-10 % on k (uniform), 5 % on I (normal), N = 16: the optimum of the worst J over the sample
// has a lower worst-case J on 64 held-out plants (another seed) than the nominal optimum.
TEST(Robust, WorstCaseOptimumHasALowerHeldOutWorstJThanTheNominalOptimum) {
  const Scenario s = robust("worst", 16, 0.10, 0.05);
  InProcessEvaluator ev(2);
  Scenario sn = s;
  sn.optimizer.objective = "nominal";
  const OptimizeOutcome nominal = GainOptimizer(sn, ev).run();
  ASSERT_EQ(nominal.status, Status::ok);
  Scenario sr = s;
  sr.episode.members[0].gains = nominal.best_gains;  // as fjr optimize does
  const OptimizeOutcome rob = GainOptimizer(sr, ev).run();
  ASSERT_EQ(rob.status, Status::ok);
  EpisodeSpec h = sampled_episode(s, s.uncertainty.holdout_seed, 64);
  auto worst_on = [&](const Gains& g, double& mean) {
    for (auto& m : h.members) m.gains = g;
    const auto res = run_continuous(h, s.continuous).members;
    double w = 0, sum = 0;
    for (const auto& r : res) {
      EXPECT_EQ(r.status, Status::ok);
      w = std::max(w, r.J);
      sum += r.J;
    }
    mean = sum / static_cast<double>(res.size());
    return w;
  };
  double mean_n = 0, mean_r = 0;
  const double worst_n = worst_on(nominal.best_gains, mean_n);
  const double worst_r = worst_on(rob.best_gains, mean_r);
  std::printf(
      "held-out (64 plants): nominal optimum worst %.10f mean %.10f; robust optimum worst "
      "%.10f mean %.10f (%d + %d episodes)\n",
      worst_n, mean_n, worst_r, mean_r, nominal.episodes, rob.episodes);
  EXPECT_LT(worst_r, worst_n);
}
