#pragma once
// Tunes the gains lambda_1..lambda_4 by minimising J over episodes with NLopt.
//
// * Gradient-based algorithms (LD_*) get the finite-difference gradient from ONE ensemble
//   episode: the point and its 4 (forward) or 8 (central) perturbations are its members.
// * Candidates that fail the Hurwitz test of eq. (8) are never simulated. SLSQP/MMA/COBYLA get
//   the Routh-Hurwitz conditions as inequality constraints; the others see a smooth barrier
//   that is zero inside the stable region and grows without bound at its boundary, and a
//   large finite value outside it (an infinite J would break a quasi-Newton line search).
// * A diverged member is a failed point, never a crash.
// * A stalled local search restarts from its best point until a restart gains nothing.
// * Every evaluated member is cached by the exact bits of its gains and the stage (search or
//   polish: the grid), so that `--resume` replays an interrupted run through the cache and ends
//   identically.
// * optimizer.finish = polish: the restarted search runs once more from the best gains on the
//   finer grid finish_h / finish_nodes; its history rows have kinds prefixed "finish-".
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fjr/config/objective.hpp"
#include "fjr/optimizer/evaluator.hpp"

namespace fjr {

struct OptimizeProgress {
  int evaluation = 0;  // objective calls so far
  int iteration = 0;   // evaluations that improved the best J
  double J = 0.0, best_J = 0.0;
  int episodes = 0;
  double elapsed_s = 0.0;
  double eta_s = -1.0;  // < 0: unknown
  int restart = 0;
};

// One member evaluated (a row of history.csv).
struct HistoryRow {
  int evaluation = 0;
  std::string kind;  // start | point | fd+<i> | fd-<i>, prefixed "finish-" in the polish
  Gains gains{};
  double J = 0.0;
  Status status = Status::ok;
  bool cached = false;
};

struct OptimizeOutcome {
  Status status = Status::ok;
  std::string reason;
  std::string algorithm;
  std::string objective;  // which J was minimised, in words
  Gains start{}, best_gains{};
  double start_J = 0.0, best_J = 0.0;  // the optimised (sampled) J; after a polish, on its grid
  double search_J = 0.0;               // best J of the search grid (before the polish)
  Gains search_gains{};                // and its gains
  bool polished = false;
  bool preconditioned = false;     // the search ran in Hessian-preconditioned coordinates
  double best_J_continuous = 0.0;  // the paper's J at best_gains (continuous mode)
  double start_J_continuous = 0.0;
  int evaluations = 0, episodes = 0, cached = 0, restarts = 0;
  double wall_s = 0.0;
};

class GainOptimizer {
 public:
  GainOptimizer(const Scenario& s, EpisodeEvaluator& eval);
  void on_progress(std::function<void(const OptimizeProgress&)> f) { progress_ = std::move(f); }
  void on_history(std::function<void(const HistoryRow&)> f) { history_ = std::move(f); }
  // Pre-loads the cache (from an interrupted run's history.csv): the rows whose kind starts
  // with the kind prefix.
  void preload(const std::vector<HistoryRow>& rows);
  // A prefix for the kinds of this optimiser's history rows ("nominal-" for the nominal search
  // that precedes a robust one in the same history.csv).
  void set_kind_prefix(std::string p) { kind_prefix_ = std::move(p); }
  OptimizeOutcome run();

  // The episode the optimiser runs for these candidates (exposed for tests): the scenario's
  // episode re-gridded (regridded()) to optimizer.h / optimizer.nodes / optimizer.hold, or to
  // finish_h / finish_nodes during the polish.
  EpisodeSpec episode_for(const std::vector<Gains>& members) const;
  // The objective in scaled coordinates z (lambda_i = z_i s_i); fills grad if non-empty.
  double objective(const std::vector<double>& z, std::vector<double>& grad);

 private:
  struct Eval {
    double J;
    Status status;
  };
  std::vector<Eval> evaluate(const std::vector<Gains>& members,
                             const std::vector<std::string>& kinds);
  // The restarted local search from z (scaled gains) on the current grid; false when the run
  // must stop (budget used up or a run failure).
  bool search(std::vector<double>& z, OptimizeOutcome& out);
  // ((stage, plant), bits of the gains)
  using CacheKey = std::pair<std::pair<int, int>, std::array<std::uint64_t, 4>>;
  CacheKey key_of(std::size_t plant, const Gains& g) const;
  EpisodeSpec grid_episode() const;  // the scenario's episode on the current grid, no members
  // The polish: the trust-region Newton search from z on the current grid, the trust radii of
  // an iterate evaluated as one batch; radius = the largest radius.
  bool trust_region(std::vector<double>& z, double radius);
  struct Model {
    double f = 0;  // objective + barrier at the point
    std::array<double, 4> g{};
    std::array<std::array<double, 4>, 4> H{};
  };
  // The point and its stencil in one batch: f, the gradient by central differences (step
  // fd_step) and the Hessian by central differences (step kHessStep).
  Model stencil_at(const std::vector<double>& z);
  Gains gains_of(const std::vector<double>& z) const;
  std::vector<double> coords_of(const Gains& g) const;  // the inverse of gains_of
  // Sets M from the Hessian at the best gains (the start); false if it keeps M = I.
  bool precondition();
  double barrier(const Gains& g) const;

  Scenario s_;
  EpisodeEvaluator& eval_;
  double nu3_;
  Gains scale_{};
  // The search coordinates y: z = M y (M = I without a preconditioner; precondition()).
  std::array<std::array<double, 4>, 4> pc_M_{
      {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
  std::array<double, 6> margin0_{};
  // The grid of the episodes: stage 0 the search (optimizer.h), stage 1 the polish (finish_h).
  int stage_ = 0;
  std::int64_t h_ns_ = 0;
  int nodes_ = 0;
  std::map<CacheKey, Eval> cache_;
  // The plants every candidate is run on: the scenario's member 0 (nominal), or the N sampled
  // plants of `uncertainty:` (robust objectives), aggregated by objective_kind_.
  std::vector<MemberSpec> plants_;
  ObjectiveKind objective_kind_;
  bool robust_ = false;
  std::string kind_prefix_;
  std::function<void(const OptimizeProgress&)> progress_;
  std::function<void(const HistoryRow&)> history_;
  OptimizeProgress prog_;
  double best_J_ = 0.0;
  Gains best_{};
  double penalty_ = 0.0;
  int cached_hits_ = 0;
  double t0_ = 0.0;
  // A run failure (peer lost, timeout, rejected: the evaluator could not run an episode on any
  // lane, or the run was interrupted) is not a property of the gains: the search stops with it.
  Status fatal_status_ = Status::ok;
  std::string fatal_reason_;
  std::array<std::pair<GainOptimizer*, std::size_t>, 6> constraint_ctx_{
      {{this, 0}, {this, 1}, {this, 2}, {this, 3}, {this, 4}, {this, 5}}};
};

// history.csv: evaluation,kind,l1,l2,l3,l4,J,status (17 significant digits).
const char* history_header();
std::string history_line(const HistoryRow& r);
// Reads a history file; throws InputError naming the file on a malformed line.
std::vector<HistoryRow> read_history(const std::string& path);

// NLopt algorithm names accepted in scenarios.
bool is_gradient_based(const std::string& algorithm);

}  // namespace fjr
