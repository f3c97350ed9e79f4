#pragma once
// Something that runs episodes: in this process, or on lanes of node processes over DDS. The
// optimiser only sees this interface, so both modes run the same optimisation code.
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

class EpisodeEvaluator {
 public:
  virtual ~EpisodeEvaluator() = default;
  // Runs every episode (each an ensemble: its members are the candidates) and returns their
  // outcomes in order. Independent episodes may run in parallel where several lanes are live.
  // A failed episode (peer lost, timeout) is retried elsewhere by the evaluator; what cannot be
  // run is returned with the failure status on every member.
  virtual std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& episodes) = 0;
  virtual std::string mode() const = 0;  // "in-process" | "distributed"
  virtual int lanes() const { return 1; }
};

class InProcessEvaluator final : public EpisodeEvaluator {
 public:
  std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& episodes) override {
    std::vector<EpisodeOutcome> out;
    for (const auto& e : episodes) out.push_back(run_in_process(e));
    return out;
  }
  std::string mode() const override { return "in-process"; }
};

}  // namespace fjr
