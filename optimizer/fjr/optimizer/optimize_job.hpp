#pragma once
// One `fjr optimize` job: prepares the output directory (or checks it for --resume), runs the
// GainOptimizer over an evaluator, and writes history.csv, summary.json, scenario.resolved.yaml,
// trace.csv (the best gains in continuous mode) and the plots. The in-process command and the
// fjr-optimizer node both call it, with different evaluators.
#include <ostream>
#include <string>

#include "fjr/config/scenario.hpp"
#include "fjr/optimizer/evaluator.hpp"
#include "fjr/optimizer/gain_optimizer.hpp"
#include "fjr/plant/plant_stepper.hpp"

namespace fjr {

struct OptimizeJob {
  std::string dir = "out/optimize";
  bool resume = false;  // continue the run in dir through its history cache
  bool plots = true;
  // Progress on a terminal: one line rewritten in place (carriage return); otherwise (a pipe, a
  // file, a CI log) one newline-terminated line per update, at most one a second.
  bool progress_tty = false;
  // The result table and the list of files written, on stdout (fjr sweep --optimize: off; the
  // same figures are in summary.json).
  bool table = true;
  // The plant of the answer's run (sampled, in process) when the scenario's is an FMU
  // (fmi::fmu_plant_factory); empty: the built-in plant.
  PlantFactory plant_factory;
};

// --resume DIR: DIR holds scenario.resolved.yaml and history.csv of an earlier run of the same
// resolved scenario; else InputError naming the first differing key and both values
// ("key 'cost.R': the run in DIR has 10, this scenario 0.1"). Called before anything starts.
void check_resume_dir(const Scenario& s, const std::string& dir);

// A scenario with `pacing: {mode: realtime}`: InputError naming pacing.mode (an optimisation
// runs its episodes in lock step, as fast as they go). Called before anything starts.
void refuse_realtime_pacing(const Scenario& s);

// Returns the exit code (fjr/core/exit_codes.hpp). Throws InputError for a bad directory.
int run_optimize_job(const Scenario& s, EpisodeEvaluator& evaluator, const OptimizeJob& job,
                     std::ostream& progress);

}  // namespace fjr
