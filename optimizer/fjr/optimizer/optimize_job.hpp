#pragma once
// One `fjr optimize` job: prepares the output directory (or checks it for --resume), runs the
// GainOptimizer over an evaluator, and writes history.csv, summary.json, scenario.resolved.yaml,
// trace.csv (the best gains in continuous mode) and the plots. The in-process command and the
// fjr-optimizer node both call it, with different evaluators.
#include <ostream>
#include <string>

#include "fjr/optimizer/evaluator.hpp"
#include "fjr/optimizer/gain_optimizer.hpp"
#include "fjr/runtime/scenario.hpp"

namespace fjr {

struct OptimizeJob {
  std::string dir = "out-optimize";
  bool resume = false;  // continue the run in dir through its history cache
  bool plots = true;
};

// Returns the exit code (0 ok; see the README). Throws InputError for a bad directory.
int run_optimize_job(const Scenario& s, EpisodeEvaluator& evaluator, const OptimizeJob& job,
                     std::ostream& progress);

}  // namespace fjr
