#include "fjr/optimizer/optimize_job.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "fjr/config/diff.hpp"
#include "fjr/config/objective.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/runtime/output.hpp"
#include "fjr/runtime/robust.hpp"

namespace fs = std::filesystem;

namespace fjr {

namespace {

std::string fmt_gains(const Gains& g) {
  char b[160];
  std::snprintf(b, sizeof b, "[%.9g, %.9g, %.9g, %.9g]", g[0], g[1], g[2], g[3]);
  return b;
}

// The progress line: iteration, J, best J, episodes, elapsed, ETA (bounded by the budget). On a
// terminal it rewrites itself (\r) every 0.25 s; elsewhere it is one line per second.
class ProgressPrinter {
 public:
  ProgressPrinter(std::ostream& os, bool tty, int max_evals)
      : os_(os), tty_(tty), max_evals_(max_evals) {}
  void update(const OptimizeProgress& p) {
    const double every = tty_ ? 0.25 : 1.0;
    if (p.elapsed_s >= last_ && p.elapsed_s - last_ < every && p.evaluation != max_evals_) return;
    last_ = p.elapsed_s;
    char line[256];
    std::snprintf(
        line, sizeof line,
        "[optimize] eval %4d  improved %3d  restart %d  J %-13.9g best %-13.9g  episodes %4d"
        "  %6.1f s  (ETA <= %.0f s)",
        p.evaluation, p.iteration, p.restart, p.J, p.best_J, p.episodes, p.elapsed_s,
        p.eta_s < 0 ? 0.0 : p.eta_s);
    if (tty_)
      os_ << "\r" << line << "   " << std::flush;
    else
      os_ << line << "\n" << std::flush;
    open_line_ = tty_;
  }
  // Ends the rewritten line (terminal) before other output.
  void finish() {
    if (open_line_) os_ << "\n";
    open_line_ = false;
    last_ = -1.0;
  }

 private:
  std::ostream& os_;
  bool tty_;
  int max_evals_;
  double last_ = -1.0;
  bool open_line_ = false;
};

}  // namespace

void check_resume_dir(const Scenario& s, const std::string& dir) {
  const fs::path resolved = fs::path(dir) / "scenario.resolved.yaml";
  if (!fs::exists(resolved) || !fs::exists(fs::path(dir) / "history.csv"))
    throw InputError("command line", "--resume",
                     "a directory of an earlier `fjr optimize` (scenario.resolved.yaml and "
                     "history.csv)",
                     dir);
  std::ifstream rf(resolved);
  const std::string before((std::istreambuf_iterator<char>(rf)), std::istreambuf_iterator<char>());
  const std::string now = resolved_yaml(s);
  if (before == now) return;
  const auto d = first_yaml_difference(before, now, resolved.string());
  const std::string what =
      d ? "key '" + d->key + "': the run in " + dir + " has " + d->a + ", this scenario " + d->b
        : resolved.string() + " differs from this scenario";
  throw InputError("command line: --resume " + dir + ": " + what +
                   " (a resumed run needs the same scenario and flags)");
}

void refuse_realtime_pacing(const Scenario& s) {
  if (s.episode.pacing.mode == PacingMode::realtime)
    throw InputError(s.path.empty() ? "scenario" : s.path, "pacing.mode",
                     "lockstep for fjr optimize (its episodes run in lock step, as fast as they "
                     "go; real-time pacing is for fjr run --realtime)",
                     "realtime");
}

namespace {

// The result table on stdout: start, search (when polished) and best gains with their J.
void print_table(const Scenario& s, const std::string& mode, const OptimizeOutcome& r,
                 const std::string& robust_table) {
  std::printf("fjr optimize %s (%s, %s): %s in %.1f s, %d evaluations, %d episodes\n",
              s.name.c_str(), mode.c_str(), r.algorithm.c_str(), to_string(r.status), r.wall_s,
              r.evaluations, r.episodes);
  std::printf("  %-10s %-58s %-16s %s\n", "", "gains", "J (optimised)", "J (continuous)");
  std::printf("  %-10s %-58s %-16.10g %.10g\n", "start", fmt_gains(r.start).c_str(), r.start_J,
              r.start_J_continuous);
  if (r.polished)
    std::printf("  %-10s %-58s %-16.10g\n", "search", fmt_gains(r.search_gains).c_str(),
                r.search_J);
  std::printf("  %-10s %-58s %-16.10g %.10g\n", "best", fmt_gains(r.best_gains).c_str(), r.best_J,
              r.best_J_continuous);
  std::printf("  optimised J: %s\n", r.objective.c_str());
  if (!r.reason.empty()) std::printf("  stopped: %s\n", r.reason.c_str());
  std::fputs(robust_table.c_str(), stdout);
  std::fflush(stdout);
}

}  // namespace

int run_optimize_job(const Scenario& s, EpisodeEvaluator& evaluator, const OptimizeJob& job,
                     std::ostream& progress) {
  const std::string& dir = job.dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError("command line", job.resume ? "--resume" : "--out",
                     "a directory that can be created", dir);
  const fs::path hist = fs::path(dir) / "history.csv";
  std::vector<HistoryRow> previous;
  if (job.resume) {
    check_resume_dir(s, dir);
    previous = read_history(hist.string());
  }
  write_text_file((fs::path(dir) / "scenario.resolved.yaml").string(), resolved_yaml(s));
  std::ofstream hf(hist, job.resume ? std::ios::app : std::ios::trunc);
  if (!hf) throw InputError("command line", "--out", "a writable directory", dir);
  if (!job.resume) hf << history_header() << "\n";

  const int max_evals = s.optimizer.max_evals;
  const auto search = [&](const Scenario& sc, const std::string& prefix) {
    GainOptimizer opt(sc, evaluator);
    opt.set_kind_prefix(prefix);
    opt.preload(previous);
    opt.on_history([&](const HistoryRow& r) { hf << history_line(r) << "\n" << std::flush; });
    ProgressPrinter printer(progress, job.progress_tty, max_evals);
    opt.on_progress([&](const OptimizeProgress& p) { printer.update(p); });
    progress << "[optimize] " << sc.name << ": " << sc.optimizer.algorithm << ", objective "
             << sc.optimizer.objective << ", from gains " << fmt_gains(sc.episode.members[0].gains)
             << " (" << evaluator.mode() << ", " << evaluator.lanes() << " lane(s)"
             << (previous.empty() ? "" : ", resuming through the cache") << ")\n";
    OptimizeOutcome r = opt.run();
    printer.finish();
    return r;
  };
  // A robust objective: first the nominal optimum (history kinds "nominal-..."), then the robust
  // search from it; both are compared on the held-out plants below.
  const bool robust = s.optimizer.objective != "nominal";
  OptimizeOutcome nominal;
  Scenario sr = s;
  if (robust) {
    Scenario sn = s;
    sn.optimizer.objective = "nominal";
    nominal = search(sn, "nominal-");
    if (nominal.status == Status::ok) sr.episode.members[0].gains = nominal.best_gains;
  }
  OptimizeOutcome r = robust && nominal.status != Status::ok ? nominal : search(sr, "");
  if (robust) {
    r.start =
        nominal.start;  // the scenario's start; the robust search began at the nominal optimum
    r.start_J_continuous = nominal.start_J_continuous;
    r.evaluations += nominal.evaluations;
    r.episodes += nominal.episodes;
    r.cached += nominal.cached;
    r.wall_s += nominal.wall_s;
  }
  hf.close();

  // The answer, run in continuous mode for the trace and plots; sampled, in this process, when
  // the scenario has no continuous mode (modelled effects, an FMU plant).
  const bool sampled_only = !has_continuous_mode(s);
  EpisodeSpec best = s.episode;
  best.members = {best.members.at(0)};
  best.members[0].gains = r.best_gains;
  TraceCsvWriter tw((fs::path(dir) / "trace.csv").string());
  const TraceSink to_csv = [&](std::uint32_t, const TraceRow& row) { tw.write(row); };
  const EpisodeOutcome bo =
      sampled_only ? run_in_process(best, to_csv, {0}, s.trace_every, {}, job.plant_factory)
                   : run_continuous(best, s.continuous, to_csv, {0}, s.trace_every);
  tw.close();

  std::string robust_table;
  // The top level describes the members: the best gains in continuous mode, traced on the
  // scenario's grid. The grids that best_J and search_J were computed on are in "optimizer".
  SummaryInfo info;
  info.mode = sampled_only ? "in-process" : "continuous";
  info.h_s = s.episode.h();
  info.steps = s.episode.steps;
  info.hold = s.episode.hold;
  info.about =
      sampled_only
          ? "members: the best gains (optimizer.best_gains) run sampled in this process (the "
            "modelled effects and an FMU plant have no continuous mode); h_s and steps: the "
            "scenario's grid. The optimiser's sampled grids: optimizer.best_J_grid, "
            "optimizer.search_J_grid"
          : "members: the best gains (optimizer.best_gains) run in continuous mode, the law "
            "inside CVODE; h_s and steps: the trace's output grid. The optimiser's sampled "
            "grids: optimizer.best_J_grid, optimizer.search_J_grid";
  info.status = r.status;
  info.wall_s = r.wall_s;
  info.scenario = s.name;
  info.specs = best.members;
  info.results = bo.members;
  const auto grid_json = [&](std::int64_t h_ns, int nodes) {
    return nlohmann::json{{"h_s", static_cast<double>(h_ns) * 1e-9},
                          {"steps", s.episode.steps * s.episode.h_ns / h_ns},
                          {"hold", hold_word(s.optimizer.hold)},
                          {"nodes", nodes}};
  };
  nlohmann::json oj;
  oj["about"] =
      "the optimisation: J values are of the sampled loop on best_J_grid / search_J_grid "
      "(optimizer.h, optimizer.finish_h), _continuous ones of the law inside CVODE";
  oj["mode"] = evaluator.mode();
  oj["algorithm"] = r.algorithm;
  oj["objective"] = r.objective;
  oj["evaluations"] = r.evaluations;
  oj["episodes"] = r.episodes;
  oj["cached_evaluations"] = r.cached;
  oj["restarts"] = r.restarts;
  oj["lanes"] = evaluator.lanes();
  if (const auto ig = evaluator.ignored(); !ig.empty()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [what, n] : ig) j[what] = n;
    oj["ignored"] = j;
  }
  oj["start_gains"] = r.start;
  oj["start_J"] = r.start_J;
  oj["start_J_continuous"] = r.start_J_continuous;
  oj["best_gains"] = r.best_gains;
  oj["best_J"] = r.best_J;
  oj["best_J_which"] = r.objective;
  oj["best_J_continuous"] = r.best_J_continuous;
  oj["finish"] = s.optimizer.finish;
  oj["polished"] = r.polished;
  oj["precondition"] = s.optimizer.precondition;
  oj["preconditioned"] = r.preconditioned;
  oj["search_gains"] = r.search_gains;
  oj["search_J"] = r.search_J;
  oj["search_J_grid"] = grid_json(s.optimizer.h_ns, s.optimizer.nodes);
  oj["best_J_grid"] = r.polished ? grid_json(s.optimizer.finish_h_ns, s.optimizer.finish_nodes)
                                 : grid_json(s.optimizer.h_ns, s.optimizer.nodes);
  oj["wall_s"] = r.wall_s;
  if (!r.reason.empty()) oj["reason"] = r.reason;
  if (robust && nominal.status == Status::ok) {
    // The held-out comparison: both optima on fresh plants (uncertainty.holdout_seed), the
    // paper's J (continuous mode).
    const UncertaintySpec& u = s.uncertainty;
    EpisodeSpec h = sampled_episode(s, u.holdout_seed, u.holdout_samples);
    const auto run_on = [&](const Gains& g) {
      for (auto& m : h.members) m.gains = g;
      return sampled_only ? run_in_process(h).members : run_continuous(h, s.continuous).members;
    };
    const auto on_nominal = run_on(nominal.best_gains);
    const auto on_robust = run_on(r.best_gains);
    nlohmann::json rj;
    rj["objective"] = s.optimizer.objective;
    rj["samples"] = u.samples;
    rj["seed"] = u.seed;
    rj["holdout_seed"] = u.holdout_seed;
    rj["holdout_samples"] = u.holdout_samples;
    rj["nominal_gains"] = nominal.best_gains;
    rj["robust_gains"] = r.best_gains;
    rj["nominal_best_J"] = nominal.best_J;
    rj["holdout_nominal"] = sample_stats_json(on_nominal);
    rj["holdout_robust"] = sample_stats_json(on_robust);
    oj["robust"] = rj;
    std::ofstream rc((fs::path(dir) / "robust.csv").string());
    rc << "plant,k,Mgl,Jm,I,J_nominal_optimum,J_robust_optimum\n";
    for (std::size_t j = 0; j < h.members.size(); ++j) {
      const PlantParams p = h.plant_of(j);
      char line[320];
      std::snprintf(line, sizeof line, "%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", j, p.k, p.Mgl,
                    p.Jm, p.I, on_nominal[j].status == Status::ok ? on_nominal[j].J : NAN,
                    on_robust[j].status == Status::ok ? on_robust[j].J : NAN);
      rc << line;
    }
    std::ostringstream tab;
    tab << "held-out plants (uncertainty.holdout_seed " << u.holdout_seed << "), "
        << (sampled_only ? "sampled" : "continuous") << " J\n";
    print_sample_stats(tab, "  nominal optimum " + fmt_gains(nominal.best_gains), on_nominal);
    print_sample_stats(tab, "  " + s.optimizer.objective + " optimum " + fmt_gains(r.best_gains),
                       on_robust);
    robust_table = tab.str();
  }
  info.optimizer = oj;
  if (job.table) print_table(s, evaluator.mode(), r, robust_table);
  const bool plotted = plot_and_record(dir, job.plots, info);
  if (job.table)
    std::printf("wrote %s/summary.json, scenario.resolved.yaml, history.csv, trace.csv%s%s\n",
                dir.c_str(), robust_table.empty() ? "" : ", robust.csv",
                plotted ? (robust_table.empty()
                               ? ", states.png, errors.png, input.png, convergence.png"
                               : ", states.png, errors.png, input.png, convergence.png, robust.png")
                        : "");
  return exit_code::of(r.status);
}

}  // namespace fjr
